// SPDX-License-Identifier: BSD-3-Clause
// The page: sections from the inputs (sweep_reader, solve_report), the data blob, and the
// style sheet and scripts of assets/report/ (compiled in, see assets.hpp).
#include "flinq/report/html_report.hpp"

#include <filesystem>
#include <fstream>
#include <set>

#include "assets.hpp"
#include "closed_loop_report.hpp"
#include "flinq/core/check.hpp"
#include "html_text.hpp"
#include "solve_report.hpp"
#include "sweep_reader.hpp"

namespace flinq {
namespace {

using namespace report_detail;

/// The page's scripts, in order, run as one function so that they share their helpers
/// without leaving globals behind.
constexpr const char* kScripts[] = {"common.js", "plots.js",       "road.js", "sweep.js",
                                    "solve.js",  "closed_loop.js", "main.js"};

std::string Script() {
  std::string script = "(function () {\n'use strict';\n";
  for (const char* name : kScripts) script += ReportAsset(name);
  return script + "})();\n";
}

constexpr const char* kSweepIntro =
    "<p class=\"intro\">Each game was solved for many sampled pairs of the <b>initial step "
    "size η0</b> (the first step size tried by the backtracking line search) and the <b>trust "
    "region ε</b> (m; the largest change of the state trajectory allowed in one iteration), "
    "once by the <b style=\"color:var(--baseline)\">baseline</b> (ILQ games on the nonlinear "
    "dynamics) and once by <b style=\"color:var(--flat)\">flat</b> (ILQ games on the "
    "feedback-linearized dynamics, the paper's method), with the same pairs for both. A run's "
    "<b>q</b> (m) is the largest distance, over time, between the players' positions in that "
    "run and in the <b>reference equilibrium</b> of the same solver (computed with small "
    "steps and a tight tolerance). A run <b>succeeds</b> when it converged and q ≤ <b>q*</b>, "
    "the success threshold. The figures follow §VI of the paper: Fig. 2 (pairs coloured by "
    "q) and Figs. 3–5 (histograms of q, baseline left, ours right).</p>\n";

constexpr const char* kMonteCarloIntro =
    "<p class=\"intro\">A <b>Monte Carlo</b> section shows how robust each solver is to "
    "the starting situation: the game solved from random initial states around its own, "
    "at the game's own η0 and ε, with success rates and solve-time percentiles.</p>\n";

constexpr const char* kSolveIntro =
    "<p class=\"intro\">A <b>single-solve</b> section shows result files of <code>flinq solve "
    "-o</code>: each player's trajectory on the road with a time slider, speeds, inputs and "
    "distances between players over time, and how the solve converged over its iterations. "
    "Results of one game are overlaid.</p>\n";

constexpr const char* kClosedLoopIntro =
    "<p class=\"intro\">A <b>closed-loop</b> section shows a run of <code>flinq mpc -o</code>: "
    "the players replan the equilibrium from the measured state every few steps and apply "
    "their feedback strategies in between, on the true dynamics. At each time the horizon "
    "planned at the latest replan is drawn beside the path executed so far; the replans' "
    "latencies are shown against the budget.</p>\n";

}  // namespace

std::string RenderHtmlReport(const std::vector<std::string>& inputs,
                             const GeometryLookup& geometry) {
  FLINQ_THROW_UNLESS(!inputs.empty(), "report: no sweep directories or result files given");
  std::set<std::string> used_ids;
  std::vector<Game> games;
  std::vector<ResultFile> results;
  std::vector<ClosedLoopGroup> loops;
  for (const std::string& input : inputs) {
    std::error_code error;
    FLINQ_THROW_UNLESS(std::filesystem::exists(input, error),
                       input << ": no such file or directory (expected a sweep directory of "
                                "`flinq sweep -o` or a result file of `flinq solve -o`)");
    if (std::filesystem::is_regular_file(input, error)) {
      const Json loop = ReadIfClosedLoop(input);
      if (!loop.is_null()) {
        loops.push_back(ReadClosedLoop(input, loop, geometry, used_ids));
        continue;
      }
      results.push_back(ReadResult(input));
    } else {
      games.push_back(ReadGame(input, used_ids));
    }
  }
  const std::vector<SolveGroup> solves = GroupResults(std::move(results), geometry, used_ids);

  Json data = {{"games", Json::array()}, {"solves", Json::array()}, {"loops", Json::array()}};
  std::vector<std::pair<std::string, std::string>> nav;  // id, name
  for (const Game& game : games) {
    data["games"].push_back(game.data);
    nav.emplace_back(game.id, game.title);
  }
  for (const SolveGroup& group : solves) {
    data["solves"].push_back(group.data);
    nav.emplace_back(group.id, group.name);
  }
  for (const ClosedLoopGroup& loop : loops) {
    data["loops"].push_back(loop.data);
    nav.emplace_back(loop.id, loop.name + " (closed loop)");
  }
  const bool sweeps = !games.empty();
  const bool only_loops = !sweeps && solves.empty();
  std::string html =
      "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
      "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n<title>flinq " +
      std::string(sweeps       ? "sweep report"
                  : only_loops ? "closed-loop report"
                               : "solve report");
  if (nav.size() == 1) html += ": " + Escape(nav.front().second);
  html += "</title>\n<style>" + ReportAsset("report.css") + "</style>\n</head>\n<body>\n<main>\n";
  html += sweeps ? "<h1>Sensitivity of ILQ game solvers to their line-search parameters</h1>\n"
          : only_loops ? "<h1>Receding-horizon game planning in closed loop</h1>\n"
                       : "<h1>ILQ game solves: trajectories and convergence</h1>\n";
  if (sweeps) html += kSweepIntro;
  for (const Game& game : games) {
    if (!game.monte_carlo) continue;
    html += kMonteCarloIntro;
    break;
  }
  if (!solves.empty()) html += kSolveIntro;
  if (!loops.empty()) html += kClosedLoopIntro;
  if (nav.size() > 1) {
    html += "<nav>";
    for (const auto& [id, name] : nav) html += "<a href=\"#" + id + "\">" + Escape(name) + "</a>";
    html += "</nav>\n";
  }
  for (std::size_t i = 0; i < games.size(); ++i) html += GameSection(games[i], int(i));
  for (std::size_t i = 0; i < solves.size(); ++i) html += SolveSection(solves[i], int(i));
  for (std::size_t i = 0; i < loops.size(); ++i) html += ClosedLoopSection(loops[i], int(i));
  html += "</main>\n<script type=\"application/json\" id=\"flinq-data\">" + ScriptSafeJson(data) +
          "</script>\n<script>" + Script() + "</script>\n</body>\n</html>\n";
  return html;
}

void WriteHtmlReport(const std::vector<std::string>& inputs, const std::string& output_path,
                     const GeometryLookup& geometry) {
  // Render first: a malformed input must not leave a truncated page behind.
  const std::string html = RenderHtmlReport(inputs, geometry);
  std::ofstream file(output_path, std::ios::binary | std::ios::trunc);
  FLINQ_THROW_UNLESS(file.good(), output_path << ": cannot write the report");
  file << html;
  file.close();
  FLINQ_THROW_UNLESS(!file.fail(), output_path << ": writing the report failed");
}

}  // namespace flinq
