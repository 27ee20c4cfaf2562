// SPDX-License-Identifier: BSD-3-Clause
// The HTML report of sweep directories: page structure, embedded data, escaping, and refusal
// of incomplete or malformed directories. The browser side is tests/report/report_browser_test.sh.
#include "flinq/report/html_report.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "flinq/core/check.hpp"
#include "flinq/report/paper.hpp"
#include "flinq/scenarios/bundled.hpp"
#include "report_test_support.hpp"
#include "support/expect_invalid.hpp"

namespace flinq {
namespace {

using namespace flinq::report_testing;
using flinq::testing::ExpectInvalid;
using flinq::testing::ThrownMessage;

/// "mean ± sd" as the table shows it.
std::string MeanSd(const PaperSolveTime& t) {
  char text[64];
  std::snprintf(text, sizeof text, "%.4f ± %.4f", t.mean_s, t.sd_s);
  return text;
}

TEST(HtmlReportTest, HasTheGameSectionAndItsPlots) {
  const std::string html = RenderHtmlReport({kToy});
  EXPECT_EQ(html.rfind("<!DOCTYPE html>", 0), 0u);
  EXPECT_TRUE(Contains(html, "<section class=\"game\" id=\"game-toy\""));
  EXPECT_EQ(Count(html, "<svg class=\"topdown\""), 1);
  EXPECT_EQ(Count(html, "<svg class=\"scatter\""), 2);
  EXPECT_EQ(Count(html, "<svg class=\"histogram\""), 2);
  EXPECT_TRUE(Contains(html, "<table class=\"summary\">"));
  EXPECT_TRUE(Contains(html, "<button class=\"play\""));
  EXPECT_TRUE(Contains(html, "<input type=\"range\" class=\"time-slider\" min=\"0\" max=\"10\""));
  EXPECT_TRUE(Contains(html, "class=\"time-label\">t = 0.0 s<"));
  // The explanation, axis labels and the hook the browser test uses.
  for (const char* text :
       {"initial step size η0", "trust region ε (m)", "x (m)", "y (m)", "q (m)",
        "q* = ", "setupSweep", "reference equilibrium", "<div class=\"row plots convergence\">"}) {
    EXPECT_TRUE(Contains(html, text)) << text;
  }
}

TEST(HtmlReportTest, EmbedsTheDataAsParsableJson) {
  const Json data = EmbeddedData(RenderHtmlReport({kToy}));
  ASSERT_EQ(data.at("games").size(), 1u);
  const Json& game = data["games"][0];
  EXPECT_EQ(game.at("name"), "toy");
  EXPECT_EQ(game.at("id"), "game-toy");
  EXPECT_DOUBLE_EQ(game.at("dt").get<double>(), 0.5);
  EXPECT_EQ(game.at("horizon"), 10);
  EXPECT_DOUBLE_EQ(game.at("q_star").get<double>(), 1.0);
  EXPECT_EQ(game.at("players").size(), 2u);
  EXPECT_EQ(game.at("polylines").size(), 2u);
  ASSERT_EQ(game.at("solvers").size(), 2u);
  const Json& baseline = game["solvers"][0];
  EXPECT_EQ(baseline.at("name"), "baseline");
  EXPECT_EQ(game["solvers"][1].at("name"), "flat");
  ASSERT_EQ(baseline.at("runs").size(), 6u);
  const Json& failed = baseline["runs"][4];
  EXPECT_EQ(failed.at("status"), "numerical_failure");
  EXPECT_TRUE(failed.at("q").is_null());
  EXPECT_FALSE(failed.at("success").get<bool>());
  EXPECT_DOUBLE_EQ(baseline["runs"][0].at("q").get<double>(), 0.12);
  const Json& paths = baseline.at("reference").at("paths");
  ASSERT_EQ(paths.size(), 2u);
  EXPECT_EQ(paths[0].size(), 11u);  // horizon + 1 states
  EXPECT_DOUBLE_EQ(paths[0][10][0].get<double>(), 10.0);
  EXPECT_EQ(baseline.at("trajectories").at("stride"), 2);
  EXPECT_EQ(baseline.at("trajectories").at("runs").size(), 5u);  // the failed run has none
  // A run's log, when the sweep stored one (flat run 0 here), as the reference's is drawn.
  const Json& run = game["solvers"][1]["trajectories"]["runs"][0];
  ASSERT_TRUE(run.contains("log"));
  EXPECT_EQ(run["log"]["iteration"], Json::array({0, 1, 2}));
  EXPECT_DOUBLE_EQ(run["log"]["costs"][1][2].get<double>(), 5.2);
  EXPECT_TRUE(run["log"]["change"][0].is_null());
  EXPECT_FALSE(baseline["trajectories"]["runs"][0].contains("log"));
  EXPECT_EQ(game["solvers"][1]["reference"]["log"]["iteration"].size(), 4u);
}

TEST(HtmlReportTest, IsSelfContained) {
  const std::string html = RenderHtmlReport({kToy, kSolo});
  // Not even the SVG namespace is spelled out: the script reads it from an inline <svg>.
  EXPECT_FALSE(Contains(html, "http"));
  EXPECT_FALSE(Contains(html, "src="));
  EXPECT_FALSE(Contains(html, "<link"));
  EXPECT_FALSE(Contains(html, "@import"));
  EXPECT_FALSE(Contains(html, "fetch("));
  EXPECT_FALSE(Contains(html, "XMLHttpRequest"));
  // Links and url() refer to this page only.
  EXPECT_EQ(Count(html, "href=\""), Count(html, "href=\"#"));
  EXPECT_EQ(Count(html, "url("), Count(html, "url(#"));
}

TEST(HtmlReportTest, SummarizesEachSolver) {
  const std::string html = RenderHtmlReport({kToy});
  EXPECT_TRUE(Contains(html, "50.0 %"));
  EXPECT_TRUE(Contains(html, "83.3 %"));
  EXPECT_TRUE(Contains(html, "0.6367 ± 0.3156"));
  EXPECT_TRUE(Contains(html, "0.1860 ± 0.0709"));
  EXPECT_TRUE(Contains(html, ">converged<"));
  EXPECT_TRUE(Contains(html, "<td>41</td>"));  // reference iterations
  EXPECT_TRUE(Contains(html, "<td>17</td>"));
  EXPECT_FALSE(Contains(html, "0.8744"));  // the paper has no numbers for this game
}

/// The toy fixture made to look like one of the paper's games: its name, players and time grid.
void DisguiseAs(const FixtureCopy& copy, const PaperGame& game) {
  copy.Edit("summary.json", "\"game\": \"toy\"", "\"game\": \"" + game.name + "\"");
  Json scene = Json::parse(ReadFile(copy.file("scene.json")));
  scene["dt"] = game.dt;
  scene["horizon"] = game.horizon;
  scene["players"] = Json::array();
  for (const std::string& name : game.players) scene["players"].push_back({{"name", name}});
  WriteFile(copy.file("scene.json"), scene.dump());
  for (const char* solver : {"baseline", "flat"}) {
    const fs::path file = copy.file(std::string("reference_") + solver + ".json");
    Json reference = Json::parse(ReadFile(file));
    while (reference["players"].size() < game.players.size()) {
      reference["players"].push_back(reference["players"][0]);
    }
    while (reference["players"].size() > game.players.size()) reference["players"].erase(0);
    for (Json& entry : reference["log"]) entry["costs"] = Json::array();
    for (std::size_t i = 0; i < game.players.size(); ++i) {
      for (Json& entry : reference["log"]) entry["costs"].push_back(1.0);
    }
    WriteFile(file, reference.dump());
    fs::remove(copy.file(std::string("trajectories_") + solver + ".json"));  // of 2 players
  }
}

TEST(HtmlReportTest, ShowsThePapersTimesOnlyOnThePapersGames) {
  ASSERT_EQ(PaperGames().size(), 3u);
  for (const PaperGame& game : PaperGames()) {
    SCOPED_TRACE(game.name);
    const std::string baseline = MeanSd(game.solve_time.at("baseline"));
    const std::string flat = MeanSd(game.solve_time.at("flat"));
    {
      FixtureCopy copy(kToy);
      DisguiseAs(copy, game);
      const std::string html = RenderHtmlReport({copy.dir()});
      EXPECT_TRUE(Contains(html, "id=\"game-" + game.name + "\""));
      EXPECT_TRUE(Contains(html, baseline));
      EXPECT_TRUE(Contains(html, flat));
    }
    {  // The name alone is not enough: a user's game called "intersection" is not the paper's.
      FixtureCopy copy(kToy);
      copy.Edit("summary.json", "\"game\": \"toy\"", "\"game\": \"" + game.name + "\"");
      const std::string html = RenderHtmlReport({copy.dir()});
      EXPECT_FALSE(Contains(html, baseline));
      EXPECT_FALSE(Contains(html, flat));
    }
    {  // Nor the players and time grid under another name (today's substring match took it).
      FixtureCopy copy(kToy);
      DisguiseAs(copy, game);
      copy.Edit("summary.json", "\"game\": \"" + game.name + "\"",
                "\"game\": \"my_" + game.name + "\"");
      EXPECT_FALSE(Contains(RenderHtmlReport({copy.dir()}), baseline));
    }
  }
}

TEST(HtmlReportTest, ThePapersGamesAreTheBundledOnes) {
  for (const PaperGame& game : PaperGames()) {
    const Scenario scenario = LoadScenario(game.name);
    std::vector<std::string> players;
    for (const ScenarioPlayer& p : scenario.players) players.push_back(p.name);
    EXPECT_EQ(
        FindPaperGame(scenario.name, scenario.baseline->dt(), scenario.baseline->horizon, players),
        &game)
        << game.name;
  }
  EXPECT_EQ(FindPaperGame("intersection", 0.1, 99, PaperGames()[0].players), nullptr);
}

TEST(HtmlReportTest, EscapesTextFromTheFiles) {
  const std::string html = RenderHtmlReport({kSolo});
  EXPECT_TRUE(Contains(html, "&lt;b&gt;car&lt;/b&gt;"));
  EXPECT_TRUE(Contains(html, "walker &amp; co"));
  EXPECT_FALSE(Contains(html, "<b>car</b>"));
  EXPECT_FALSE(Contains(html, "walker & co"));
  // In the data blob the name is intact once parsed, and cannot end the <script> early.
  const Json data = EmbeddedData(html);
  EXPECT_EQ(data["games"][0]["players"][0]["name"], "<b>car</b>");
  FixtureCopy copy(kSolo);
  copy.Edit("scene.json", "walker & co", "</script><script>alert(1)</script>");
  const std::string hostile = RenderHtmlReport({copy.dir()});
  EXPECT_EQ(Count(hostile, "</script>"), 2);  // the data blob's and the script's own
  EXPECT_FALSE(Contains(hostile, "alert(1)</"));
  EXPECT_EQ(EmbeddedData(hostile)["games"][0]["players"][1]["name"],
            "</script><script>alert(1)</script>");
}

TEST(HtmlReportTest, HandlesOneSolverWithoutSuccessesOrTrajectories) {
  const std::string html = RenderHtmlReport({kSolo});
  EXPECT_TRUE(Contains(html, "id=\"game-toy-solo\""));
  EXPECT_EQ(Count(html, "<svg class=\"scatter\""), 1);
  EXPECT_EQ(Count(html, "<svg class=\"histogram\""), 1);
  EXPECT_TRUE(Contains(html, "<td>4 of 5</td>"));  // interrupted: 4 of 5 pairs ran
  EXPECT_TRUE(Contains(html, "<td>0.0 %</td>"));
  const std::size_t body = html.find("<tbody>");
  const std::string rows = html.substr(body, html.find("</tbody>") - body);
  EXPECT_FALSE(Contains(rows, "±")) << "no successes, no times: " << rows;
  EXPECT_TRUE(Contains(html, "interrupted"));
  EXPECT_TRUE(Contains(html, ">max_iterations<"));
  const Json data = EmbeddedData(html);
  ASSERT_EQ(data["games"][0]["solvers"].size(), 1u);
  EXPECT_TRUE(data["games"][0]["solvers"][0]["trajectories"].is_null());
  EXPECT_EQ(data["games"][0]["solvers"][0]["reference"]["paths"].size(), 2u);
}

TEST(HtmlReportTest, MissingTrajectoriesFilesAreOptional) {
  FixtureCopy copy(kToy);
  fs::remove(copy.file("trajectories_baseline.json"));
  fs::remove(copy.file("trajectories_flat.json"));
  const Json data = EmbeddedData(RenderHtmlReport({copy.dir()}));
  for (const Json& solver : data["games"][0]["solvers"]) {
    EXPECT_TRUE(solver["trajectories"].is_null());
    EXPECT_EQ(solver["reference"]["paths"][1].size(), 11u);
  }
}

TEST(HtmlReportTest, OneSectionPerDirectoryWithUniqueIds) {
  const std::string html = RenderHtmlReport({kToy, kSolo, kToy});
  EXPECT_EQ(Count(html, "<section class=\"game\""), 3);
  const std::size_t toy = html.find("id=\"game-toy\""), solo = html.find("id=\"game-toy-solo\"");
  const std::size_t again = html.find("id=\"game-toy-2\"");
  ASSERT_NE(again, std::string::npos);
  EXPECT_LT(toy, solo);
  EXPECT_LT(solo, again);
  EXPECT_TRUE(Contains(html, "<a href=\"#game-toy-solo\">"));
  EXPECT_EQ(EmbeddedData(html)["games"].size(), 3u);
}

TEST(HtmlReportTest, WritesTheRenderedPage) {
  FixtureCopy copy(kToy);
  const fs::path out = copy.root() / "report.html";
  WriteHtmlReport({kToy}, out.string());
  EXPECT_EQ(ReadFile(out), RenderHtmlReport({kToy}));
  ExpectInvalid([&] { WriteHtmlReport({kToy}, (copy.root() / "no" / "r.html").string()); },
                std::vector<std::string>{"no/r.html", "cannot write"});
}

TEST(HtmlReportTest, RefusesAMissingDirectoryNamingTheFile) {
  FixtureCopy copy(kToy);
  const std::string missing = (copy.root() / "no_such_sweep").string();
  const fs::path out = copy.root() / "report.html";
  ExpectInvalid(
      [&] {
        WriteHtmlReport({kToy, missing}, out.string());
      },
      std::vector<std::string>{missing + ": no such file or directory", "flinq solve -o"});
  fs::create_directories(missing);  // a directory, but not a sweep's
  ExpectInvalid([&] { RenderHtmlReport({missing}); },
                std::vector<std::string>{missing + "/summary.json", "no such file"});
  EXPECT_FALSE(fs::exists(out)) << "no partial report";
  ExpectInvalid([] { RenderHtmlReport({}); }, "no sweep directories");
}

TEST(HtmlReportTest, RefusesIncompleteDirectoriesNamingTheFile) {
  for (const char* file : {"summary.json", "sweep.csv", "scene.json", "reference_baseline.json",
                           "reference_flat.json"}) {
    FixtureCopy copy(kToy);
    fs::remove(copy.file(file));
    ExpectInvalid([&] { RenderHtmlReport({copy.dir()}); },
                  std::vector<std::string>{copy.file(file).string(), "no such file"});
  }
}

/// A fixture file edited by replacing `from` with `to`, and what the refusal must mention.
struct MalformedCase {
  const char* file;
  const char* from;
  const char* to;
  std::vector<std::string> needles;
};

/// Each case applied to its own copy of `fixture` must be refused with its needles.
void ExpectEachRefused(const std::string& fixture, const std::vector<MalformedCase>& cases) {
  for (const MalformedCase& c : cases) {
    SCOPED_TRACE(std::string(c.file) + ": " + c.to);
    FixtureCopy copy(fixture);
    copy.Edit(c.file, c.from, c.to);
    ExpectInvalid([&] { RenderHtmlReport({copy.dir()}); }, c.needles);
  }
}

TEST(HtmlReportTest, RefusesMalformedFilesNamingTheFileAndProblem) {
  const std::vector<MalformedCase> cases = {
      {"summary.json",
       "\"game\": \"toy\",",
       "\"game\": \"toy\"",
       {"summary.json", "not valid JSON"}},
      {"summary.json", "\"q_star\": 1.0", "\"q_star\": \"one\"", {"summary.json", "q_star"}},
      {"summary.json",
       "\"completed\": 6",
       "\"completed\": 7",
       {"sweep.csv", "6 baseline runs", "7 completed"}},
      {"summary.json",
       "\"iterations\": 41",
       "\"iters\": 41",
       {"summary.json", "solvers.baseline.reference", "iterations"}},
      {"sweep.csv",
       "toy,baseline,1,0.18,",
       "toy,baseline,1,fast,",
       {"sweep.csv:3", "eta0", "fast"}},
      {"sweep.csv", "toy,baseline,1,0.18,8.7,", "toy,baseline,1,0.18,", {"sweep.csv:3", "fields"}},
      {"sweep.csv", "toy,flat,0,", "toy,fast,0,", {"sweep.csv:8", "solver \"fast\""}},
      {"sweep.csv", "0.43,1", "0.43,yes", {"sweep.csv:3", "success"}},
      {"sweep.csv", "solve_time_s,q,", "solve_time_s,quality,", {"sweep.csv:1", "\"q\""}},
      {"scene.json", "\"dt\": 0.5", "\"dt\": -0.5", {"scene.json", "dt", "positive"}},
      {"scene.json", "\"name\": \"walker\",", "", {"scene.json", "players[1]", "name"}},
      {"reference_flat.json",
       "\"states\"",
       "\"xs\"",
       {"reference_flat.json", "players[0]", "states"}},
      {"trajectories_flat.json",
       "\"stride\": 2",
       "\"stride\": 0",
       {"trajectories_flat.json", "stride"}},
      {"trajectories_baseline.json",
       "[[[0.0, 0.0], [10.0, -2.5]],",
       "[[[0.0, 0.0]],",
       {"trajectories_baseline.json", "runs[0].positions[0]", "2 players"}},
  };
  ExpectEachRefused(kToy, cases);
}

TEST(HtmlReportTest, ReferencesMustHaveThePlayersOfTheScene) {
  FixtureCopy copy(kToy);
  Json reference = Json::parse(ReadFile(copy.file("reference_flat.json")));
  reference["players"].erase(1);
  WriteFile(copy.file("reference_flat.json"), reference.dump());
  const std::string message = ThrownMessage([&] { RenderHtmlReport({copy.dir()}); });
  EXPECT_NE(message.find("reference_flat.json"), std::string::npos) << message;
  EXPECT_NE(message.find("2 players"), std::string::npos) << message;
}

TEST(HtmlReportTest, ShowsMonteCarloRunsAlone) {
  const std::string html = RenderHtmlReport({kMonteCarlo});
  EXPECT_TRUE(Contains(html, "<section class=\"game\" id=\"game-toy\""));
  EXPECT_TRUE(Contains(html, "<table class=\"summary monte-carlo\">"));
  EXPECT_EQ(Count(html, "<svg class=\"time-histogram\""), 2);
  EXPECT_EQ(Count(html, "<svg class=\"topdown\""), 0);  // no (η0, ε) sweep to show
  EXPECT_EQ(Count(html, "<svg class=\"scatter\""), 0);
  for (const char* text :
       {"Robustness over initial states", "80.0 %", "100.0 %",
        "<td>0.250</td><td>0.370</td><td>0.397</td>", "<td>0.070</td><td>0.086</td><td>0.090</td>",
        "1 max_iterations", "sd 0.5 m", "sd 0.025 rad", "sd 0.25 m/s", "at least 0.02, 0.02 m/s",
        "<td>13</td>", "<td>3.25</td>", "5 initial states, seed 3"}) {
    EXPECT_TRUE(Contains(html, text)) << text;
  }
  const Json data = EmbeddedData(html);
  const Json& game = data["games"][0];
  EXPECT_FALSE(game.contains("solvers"));
  const Json& solvers = game.at("monte_carlo").at("solvers");
  ASSERT_EQ(solvers.size(), 2u);
  EXPECT_EQ(solvers[0].at("name"), "baseline");
  ASSERT_EQ(solvers[0].at("runs").size(), 5u);
  EXPECT_DOUBLE_EQ(solvers[0]["runs"][2].at("time").get<double>(), 2.0);
  EXPECT_FALSE(solvers[0]["runs"][2].at("success").get<bool>());
  EXPECT_DOUBLE_EQ(solvers[1].at("p90").get<double>(), 0.086);
}

TEST(HtmlReportTest, ShowsMonteCarloRunsBesideTheSweep) {
  FixtureCopy copy(kToy);
  for (const char* file : {"monte_carlo.json", "monte_carlo.csv"}) {
    fs::copy_file(fs::path(kMonteCarlo) / file, copy.file(file));
  }
  const std::string html = RenderHtmlReport({copy.dir()});
  EXPECT_EQ(Count(html, "<section class=\"game\""), 1);
  EXPECT_EQ(Count(html, "<svg class=\"topdown\""), 1);
  EXPECT_EQ(Count(html, "<svg class=\"histogram\""), 2);
  EXPECT_EQ(Count(html, "<svg class=\"time-histogram\""), 2);
  EXPECT_TRUE(Contains(html, "0.6367 ± 0.3156"));
  EXPECT_TRUE(Contains(html, "<td>0.250</td><td>0.370</td><td>0.397</td>"));
  const Json data = EmbeddedData(html);
  EXPECT_EQ(data["games"][0].at("solvers").size(), 2u);
  EXPECT_EQ(data["games"][0].at("monte_carlo").at("solvers").size(), 2u);
}

TEST(HtmlReportTest, RefusesMalformedMonteCarloFiles) {
  const std::vector<MalformedCase> cases = {
      {"monte_carlo.json",
       "\"successes\": 4",
       "\"successes\": 3",
       {"monte_carlo.csv", "4 successes", "3 successes"}},
      {"monte_carlo.json", "\"sigma\": 0.5", "\"sigma\": \"wide\"", {"monte_carlo.json", "sigma"}},
      {"monte_carlo.json",
       "\"time_p50_s\": 0.25,",
       "",
       {"monte_carlo.json", "solvers.baseline", "time_p50_s"}},
      {"monte_carlo.csv", "converged,12,0.1,", "converged,12,slow,", {"monte_carlo.csv:2", "slow"}},
      {"monte_carlo.csv", "toy,flat,0,", "toy,fast,0,", {"monte_carlo.csv:3", "solver \"fast\""}},
      {"monte_carlo.csv", "3.5,1\n", "3.5,yes\n", {"monte_carlo.csv:2", "success"}},
      // The percentiles must be those of the successful rows (to 1e-5 of the longest time).
      {"monte_carlo.json",
       "\"time_p90_s\": 0.37,",
       "\"time_p90_s\": 0.3704,",
       {"monte_carlo.json: solvers.baseline.time_p90_s: 0.3704", "monte_carlo.csv give 0.37"}},
      {"monte_carlo.json",
       "\"time_p50_s\": 0.07,",
       "\"time_p50_s\": 0.0701,",
       {"solvers.flat.time_p50_s: 0.0701", "give 0.07"}},
      {"monte_carlo.json",
       "\"time_p99_s\": 0.0896,",
       "\"time_p99_s\": 0.0897,",
       {"solvers.flat.time_p99_s: 0.0897", "give 0.0896"}},
      {"monte_carlo.csv",
       "converged,25,0.4,",
       "converged,25,0.5,",
       {"solvers.baseline.time_p90_s: 0.37", "give 0.44"}},
  };
  ExpectEachRefused(kMonteCarlo, cases);
  FixtureCopy copy(kMonteCarlo);
  fs::remove(copy.file("monte_carlo.json"));
  ExpectInvalid([&] { RenderHtmlReport({copy.dir()}); },
                std::vector<std::string>{"summary.json", "no such file", "monte_carlo.json"});
}

}  // namespace
}  // namespace flinq
