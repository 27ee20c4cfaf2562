// SPDX-License-Identifier: BSD-3-Clause
// The report of result files (`flinq solve -o`): one section per game with the results
// overlaid, the lanes from the geometry lookup, the page's data checked against the files, and
// refusal of malformed results. The browser side is tests/report/report_browser_test.sh.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "flinq/report/html_report.hpp"
#include "report_test_support.hpp"
#include "support/expect_invalid.hpp"

namespace flinq {
namespace {

using namespace flinq::report_testing;
using flinq::testing::ExpectInvalid;

/// The toy game's road, and every (scenario, source) asked for.
struct ToyGeometry {
  std::vector<std::pair<std::string, std::string>> asked;
  GeometryLookup lookup() {
    return [this](const std::string& scenario, const std::string& source) {
      asked.emplace_back(scenario, source);
      SceneGeometry geometry;
      geometry.polylines = {{"road", {{-50.0, 0.0}, {50.0, 0.0}}},
                            {"crossing", {{10.0, -50.0}, {10.0, 50.0}}}};
      geometry.lanes = {"road", "crossing"};
      geometry.description = "the toy road";
      return geometry;
    };
  }
};

TEST(SolveReportTest, OverlaysTheResultsOfOneGameInOneSection) {
  ToyGeometry geometry;
  const std::string html = RenderHtmlReport({kSolveFlat, kSolveBaseline}, geometry.lookup());
  EXPECT_EQ(Count(html, "<section class=\"game solve\""), 1);
  EXPECT_EQ(Count(html, "<svg class=\"topdown\""), 1);
  EXPECT_TRUE(Contains(html, "<svg class=\"speed\""));
  EXPECT_TRUE(Contains(html, "<svg class=\"distance\""));
  EXPECT_TRUE(Contains(html, "<input type=\"range\" class=\"time-slider\" min=\"0\" max=\"10\""));
  EXPECT_TRUE(Contains(html, "the toy road"));
  EXPECT_TRUE(Contains(html, "(lane crossing)"));
  EXPECT_FALSE(Contains(html, "Lanes not shown"));
  ASSERT_EQ(geometry.asked.size(), 1u) << "one lookup per game";
  EXPECT_EQ(geometry.asked[0].first, "toy");
  EXPECT_EQ(geometry.asked[0].second, "toy_scenario.json");

  const Json data = EmbeddedData(html);
  EXPECT_EQ(data.at("games").size(), 0u);
  ASSERT_EQ(data.at("solves").size(), 1u);
  const Json& group = data["solves"][0];
  EXPECT_EQ(group.at("name"), "toy");
  EXPECT_EQ(group.at("horizon"), 10);
  EXPECT_EQ(group.at("polylines").size(), 2u);
  ASSERT_EQ(group.at("results").size(), 2u);
  EXPECT_EQ(group["results"][0].at("label"), "flat");
  EXPECT_EQ(group["results"][1].at("label"), "baseline");

  // Every drawn series against the file it came from.
  for (const auto& [index, file] :
       {std::pair<int, std::string>{0, kSolveFlat}, {1, kSolveBaseline}}) {
    SCOPED_TRACE(file);
    const Json result = Json::parse(ReadFile(file));
    const Json& drawn = group["results"][index];
    for (int p = 0; p < 2; ++p) {
      const Json& states = result["players"][p]["states"];
      const Json& controls = result["players"][p]["controls"];
      ASSERT_EQ(drawn["positions"][p].size(), states.size());
      ASSERT_EQ(drawn["speeds"][p].size(), states.size());
      for (std::size_t k = 0; k < states.size(); ++k) {
        EXPECT_NEAR(drawn["positions"][p][k][0].get<double>(), states[k][0].get<double>(), 5e-4);
        EXPECT_NEAR(drawn["positions"][p][k][1].get<double>(), states[k][1].get<double>(), 5e-4);
        EXPECT_NEAR(drawn["speeds"][p][k].get<double>(), states[k][3].get<double>(), 1e-5);
      }
      EXPECT_EQ(drawn["inputs"][p]["names"], result["players"][p]["input_names"]);
      for (std::size_t k = 0; k < controls.size(); ++k) {
        EXPECT_NEAR(drawn["inputs"][p]["values"][1][k].get<double>(), controls[k][1].get<double>(),
                    1e-5);
      }
    }
    const Json& log = result["log"];
    const Json& drawn_log = drawn["log"];
    ASSERT_EQ(drawn_log["iteration"].size(), log.size());
    for (std::size_t n = 0; n < log.size(); ++n) {
      EXPECT_NEAR(drawn_log["costs"][1][n].get<double>(), log[n]["costs"][1].get<double>(), 1e-4);
      EXPECT_DOUBLE_EQ(drawn_log["step"][n].get<double>(), log[n]["step"].get<double>());
      EXPECT_EQ(drawn_log["change"][n].is_null(), log[n]["change"].is_null());
    }
    // Stationarity when the solver recorded it (flat here), one series per player.
    EXPECT_EQ(drawn_log["stationarity"].is_null(), !log[0].contains("stationarity"));
    if (log[0].contains("stationarity")) {
      ASSERT_EQ(drawn_log["stationarity"].size(), 2u);
      EXPECT_DOUBLE_EQ(drawn_log["stationarity"][0][2].get<double>(),
                       log[2]["stationarity"][0].get<double>());
    }
  }
  // The table: one row per result, its status, iterations and costs.
  EXPECT_TRUE(Contains(html, "toy_solve/flat.json"));
  EXPECT_TRUE(Contains(html, "<td>8</td>"));
  EXPECT_TRUE(Contains(html, "<td>12.500</td>"));
}

TEST(SolveReportTest, LabelsTwoResultsOfOneSolverByFile) {
  FixtureCopy copy((kFixtures / "toy_solve").string());
  fs::copy_file(copy.file("flat.json"), copy.file("flat2.json"));
  const Json data = EmbeddedData(
      RenderHtmlReport({copy.file("flat.json").string(), copy.file("flat2.json").string()}));
  const Json& results = data["solves"][0]["results"];
  ASSERT_EQ(results.size(), 2u);
  EXPECT_EQ(results[1]["label"], "flat (" + copy.file("flat2.json").string() + ")");
}

// A converged solve whose certificate failed (flinq solve --certify -o) must not look good.
TEST(SolveReportTest, ShowsTheCertificateBesideTheStatus) {
  FixtureCopy copy((kFixtures / "toy_solve").string());
  copy.Edit("flat.json", "\"status\": \"converged\",",
            "\"status\": \"converged\", \"certificate\": {\"status\": \"not_certified\"},");
  const std::string html =
      RenderHtmlReport({copy.file("flat.json").string(), copy.file("baseline.json").string()});
  EXPECT_TRUE(Contains(html,
                       "<td class=\"status-bad\">converged<br><small>certificate: "
                       "not_certified</small></td>"));
  EXPECT_EQ(Count(html, "certificate: "), 1) << "the baseline's file has no certificate";
  copy.Edit("flat.json", "not_certified", "certified");
  EXPECT_TRUE(Contains(RenderHtmlReport({copy.file("flat.json").string()}),
                       "<td class=\"status-ok\">converged<br><small>certificate: "
                       "certified</small></td>"));
}

TEST(SolveReportTest, SaysWhyLanesAreMissing) {
  const GeometryLookup missing = [](const std::string&, const std::string& source) {
    SceneGeometry geometry;
    geometry.unavailable = "the scenario file \"" + source + "\" is not found";
    return geometry;
  };
  const std::string html = RenderHtmlReport({kSolveFlat}, missing);
  EXPECT_TRUE(Contains(html, "Lanes not shown: the scenario file &quot;toy_scenario.json&quot;"));
  EXPECT_EQ(EmbeddedData(html)["solves"][0]["polylines"].size(), 0u);
  EXPECT_TRUE(Contains(RenderHtmlReport({kSolveFlat}), "Lanes not shown"));  // no lookup at all
}

// A result carries its road (since session 10): the report draws it without a lookup, even
// where the scenario file it names is not found, and refuses a lane that is not in it.
TEST(SolveReportTest, DrawsTheRoadTheResultCarries) {
  FixtureCopy copy((kFixtures / "toy_solve").string());
  copy.Edit("flat.json", "\"source\": \"toy_scenario.json\",",
            "\"source\": \"toy_scenario.json\", \"description\": \"the carried road\", "
            "\"polylines\": {\"road\": [[-50, 0], [50, 0]], \"crossing\": [[10, -50], [10, 50]]},");
  copy.Edit("flat.json", "\"name\": \"walker\",", "\"name\": \"walker\", \"lane\": \"crossing\",");
  ToyGeometry geometry;
  const std::string html = RenderHtmlReport({copy.file("flat.json").string()}, geometry.lookup());
  EXPECT_TRUE(geometry.asked.empty());
  EXPECT_FALSE(Contains(html, "Lanes not shown"));
  EXPECT_TRUE(Contains(html, "the carried road"));
  EXPECT_TRUE(Contains(html, "walker</span> (lane crossing)"));
  const Json data = EmbeddedData(html);
  const Json& group = data["solves"][0];
  ASSERT_EQ(group.at("polylines").size(), 2u);
  EXPECT_EQ(group["players"][0].at("lane"), "");
  EXPECT_EQ(group["players"][1].at("lane"), "crossing");

  copy.Edit("flat.json", "\"lane\": \"crossing\"", "\"lane\": \"sidewalk\"");
  ExpectInvalid([&] { RenderHtmlReport({copy.file("flat.json").string()}); },
                {"players[1].lane", "sidewalk", "not one of the file's polylines"});
}

TEST(SolveReportTest, SeparatesGamesAndSitsBesideSweeps) {
  FixtureCopy copy((kFixtures / "toy_solve").string());
  copy.Edit("baseline.json", "\"scenario\": \"toy\"", "\"scenario\": \"other\"");
  const std::string html = RenderHtmlReport(
      {kToy, copy.file("flat.json").string(), copy.file("baseline.json").string()});
  EXPECT_EQ(Count(html, "<section class=\"game\""), 1);
  EXPECT_EQ(Count(html, "<section class=\"game solve\""), 2);
  // The sweep is "toy" and so is the first solve: the ids stay unique.
  EXPECT_TRUE(Contains(html, "id=\"game-toy\""));
  EXPECT_TRUE(Contains(html, "id=\"game-toy-2\""));
  EXPECT_TRUE(Contains(html, "id=\"game-other\""));
  const Json data = EmbeddedData(html);
  EXPECT_EQ(data["games"].size(), 1u);
  EXPECT_EQ(data["solves"].size(), 2u);
}

TEST(SolveReportTest, RefusesResultsOfOneGameThatDisagree) {
  FixtureCopy copy((kFixtures / "toy_solve").string());
  copy.Edit("baseline.json", "\"horizon\": 10", "\"horizon\": 12");
  ExpectInvalid(
      [&] {
        RenderHtmlReport({copy.file("flat.json").string(), copy.file("baseline.json").string()});
      },
      std::vector<std::string>{"baseline.json", "another game than", "flat.json"});
}

TEST(SolveReportTest, DrawsThePositionColumnsAResultNames) {
  FixtureCopy copy((kFixtures / "toy_solve").string());
  // The car's "position" says its (p_x, p_y) are its states 2 and 3; the walker has none
  // written, so its states px and py are drawn.
  copy.Edit("flat.json", "\"cost\": 12.5,", "\"cost\": 12.5,\n   \"position\": [2, 3],");
  const Json result = Json::parse(ReadFile(copy.file("flat.json")));
  const Json drawn =
      EmbeddedData(RenderHtmlReport({copy.file("flat.json").string()}))["solves"][0]["results"][0];
  for (int p = 0; p < 2; ++p) {
    const std::size_t x = p == 0 ? 2 : 0;
    const Json& states = result["players"][p]["states"];
    for (std::size_t k = 0; k < states.size(); ++k) {
      EXPECT_NEAR(drawn["positions"][p][k][0].get<double>(), states[k][x].get<double>(), 5e-4);
      EXPECT_NEAR(drawn["positions"][p][k][1].get<double>(), states[k][x + 1].get<double>(),
                  5e-4);
    }
  }
  copy.Edit("flat.json", "\"position\": [2, 3]", "\"position\": null");
  ExpectInvalid([&] { RenderHtmlReport({copy.file("flat.json").string()}); },
                std::vector<std::string>{"players[0].position", "no position"});
}

TEST(SolveReportTest, RefusesMalformedResultsNamingTheField) {
  struct Case {
    const char* from;
    const char* to;
    std::vector<std::string> needles;
  };
  const std::vector<Case> cases = {
      {"\"scenario\": \"toy\",", "", {"flat.json", "missing \"scenario\""}},
      {"\"dt\": 0.5", "\"dt\": 0", {"flat.json", "dt", "positive"}},
      {"\"costs\": [\n    112.0", "\"costs\": [\n    \"lots\"", {"flat.json", "log[0].costs[0]"}},
      {"\"stationarity\": [\n    0.2,\n",
       "\"stationarity\": [\n",
       {"log[1].stationarity", "2 numbers"}},
      {"\"states\"", "\"xs\"", {"flat.json", "players[0]", "states"}},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.to);
    FixtureCopy copy((kFixtures / "toy_solve").string());
    copy.Edit("flat.json", c.from, c.to);
    ExpectInvalid([&] { RenderHtmlReport({copy.file("flat.json").string()}); }, c.needles);
  }
}

}  // namespace
}  // namespace flinq
