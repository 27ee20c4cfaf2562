// SPDX-License-Identifier: BSD-3-Clause
// Closed-loop files of `flinq mpc -o` in the report: their section, the page's data taken from
// the file (positions by the players' state names, each replan's plan, the latencies after the
// first), and refusal of malformed files naming the JSON path. The browser side is
// tests/report/closed_loop_browser_test.sh.
#include <gtest/gtest.h>

#include "flinq/report/html_report.hpp"
#include "report_test_support.hpp"
#include "support/expect_invalid.hpp"

namespace flinq {
namespace {

using namespace flinq::report_testing;
using flinq::testing::ExpectInvalid;

const std::string kLoop = (kFixtures / "toy_closed_loop").string();

TEST(ClosedLoopReportTest, DrawsTheRunsPlansAndLatenciesOfTheFile) {
  const std::string html = RenderHtmlReport({kLoop + "/loop.json"});
  EXPECT_EQ(Count(html, "<section class=\"game closed-loop\""), 1);
  EXPECT_TRUE(Contains(html, "Receding-horizon game planning in closed loop"));
  EXPECT_TRUE(Contains(html, "12.50 / 12.50 / 12.50 / 12.50"));
  const Json data = EmbeddedData(html);
  ASSERT_EQ(data.at("loops").size(), 1u);
  const Json& loop = data.at("loops")[0];
  EXPECT_EQ(loop.at("steps"), 2);
  EXPECT_EQ(loop.at("budget_ms"), 10.0);
  // The walker's px, py are its 2nd and 3rd states: the 6th and 7th of the joint state.
  const Json& run = loop.at("runs")[0];
  EXPECT_EQ(run.at("positions")[1][2], Json::array({10.0, 3.0}));
  EXPECT_EQ(run.at("positions")[0][2], Json::array({2.0, 0.5}));
  EXPECT_EQ(run.at("replans")[1].at("plan")[0][2], Json::array({4.0, 1.5}));
  EXPECT_EQ(run.at("replans")[1].at("deadline_met"), false);
  EXPECT_EQ(loop.at("latencies"), Json::array({12.5}));  // the cold plan's 40 ms is not one
}

// A closed-loop file carries its road (since session 10): drawn without a lookup.
TEST(ClosedLoopReportTest, DrawsTheRoadTheFileCarries) {
  FixtureCopy copy(kLoop);
  copy.Edit("loop.json", "\"source\": \"toy.json\",",
            "\"source\": \"toy.json\", \"polylines\": {\"road\": [[-5, 0], [5, 0]]},");
  copy.Edit("loop.json", "{\"name\": \"car\",", "{\"name\": \"car\", \"lane\": \"road\",");
  int lookups = 0;
  const GeometryLookup lookup = [&lookups](const std::string&, const std::string&) {
    ++lookups;
    return SceneGeometry{};
  };
  const Json data = EmbeddedData(RenderHtmlReport({copy.file("loop.json").string()}, lookup));
  EXPECT_EQ(lookups, 0);
  const Json& loop = data.at("loops")[0];
  ASSERT_EQ(loop.at("polylines").size(), 1u);
  EXPECT_EQ(loop["polylines"][0].at("points"), Json::parse("[[-5.0, 0.0], [5.0, 0.0]]"));
  EXPECT_EQ(loop.at("players")[0].at("lane"), "road");
}

TEST(ClosedLoopReportTest, RefusesMalformedFilesNamingThePath) {
  const auto refused = [](const std::string& from, const std::string& to,
                          const std::string& needle) {
    FixtureCopy copy(kLoop);
    copy.Edit("loop.json", from, to);
    const std::string file = copy.file("loop.json").string();
    ExpectInvalid([&] { RenderHtmlReport({file}); }, {file, needle});
  };
  refused("[2, 0.5, 0, 1, 0.1, 10, 3, 1]", "[2, 0.5]", "runs[0].states[2]: expected a joint state");
  refused("\"theta\", \"px\", \"py\", \"v\"", "\"theta\", \"v\"",
          "players[1].states: expected the states px and py");
  refused("[[2, 0.5], [10, 3]], [[3, 1]", "[[2, 0.5]], [[3, 1]",
          "runs[0].replans[1].planned_positions[0]: expected one position per each");
  refused("\"iterations\": 2", "\"iterations\": \"two\"", "runs[0].replans[1].iterations");
}

}  // namespace
}  // namespace flinq
