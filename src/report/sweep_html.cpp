// SPDX-License-Identifier: BSD-3-Clause
#include "flinq/core/check.hpp"
#include "html_text.hpp"
#include "sweep_reader.hpp"

namespace flinq::report_detail {
namespace {

/// The runs completed, "of" the samples when fewer (an interrupted run or a shard).
std::string SamplesText(int samples, int completed) {
  std::string text = std::to_string(completed);
  if (samples > completed) text += " of " + std::to_string(samples);
  return text;
}

std::string SuccessRateText(int successes, int completed) {
  return completed > 0 ? Fixed(100.0 * successes / completed, 1) + " %" : kDash;
}

std::string SummaryTable(const Game& game) {
  const PaperGame* paper = game.paper;
  std::string html =
      "<table class=\"summary\">\n<thead>\n"
      "<tr><th rowspan=\"2\" class=\"left\">solver</th>"
      "<th colspan=\"4\" class=\"group\">this sweep</th>"
      "<th colspan=\"2\" class=\"group\">paper (§VI)</th>"
      "<th colspan=\"4\" class=\"group\">reference equilibrium</th></tr>\n"
      "<tr><th>samples</th><th>successes</th><th>success<br>rate</th>"
      "<th>solve time of<br>successes (s)<br>mean ± sd</th>"
      "<th>success<br>rate</th><th>solve time of<br>successes (s)<br>mean ± sd</th>"
      "<th>status</th><th>iterations</th><th>time (s)</th><th>settings</th></tr>\n"
      "</thead>\n<tbody>\n";
  for (const SolverStats& s : game.solvers) {
    const std::string samples = SamplesText(s.samples, s.completed);
    const std::string rate = SuccessRateText(s.successes, s.completed);
    std::string paper_time = kDash;
    if (paper && paper->solve_time.count(s.name)) {
      const PaperSolveTime& t = paper->solve_time.at(s.name);
      paper_time = MeanSd(t.mean_s, t.sd_s);
    }
    const std::string settings =
        SettingsText(s.reference.eta0, s.reference.epsilon, s.reference.tolerance, "<br>");
    const std::string status_class = s.reference.status == "converged" ? "status-ok" : "status-bad";
    html += "<tr class=\"" + SolverClass(s.name) + "\"><th class=\"left\"><span class=\"swatch\">" +
            "</span>" + SolverTitle(s.name) + "</th><td>" + samples + "</td><td>" +
            std::to_string(s.successes) + "</td><td>" + rate + "</td><td>" +
            MeanSd(s.time_mean, s.time_std, s.successes) + "</td><td>" + kDash + "</td><td>" +
            paper_time + "</td><td class=\"" + status_class + "\">" + Escape(s.reference.status) +
            "</td><td>" + std::to_string(s.reference.iterations) + "</td><td>" +
            FixedOrDash(s.reference.time, 3) + "</td><td class=\"settings\">" +
            (settings.empty() ? std::string(kDash) : settings) + "</td></tr>\n";
  }
  html += "</tbody>\n</table>\n";
  html += "<p class=\"note\">A run succeeds when it converged and q ≤ q* = " + Short(game.q_star) +
          " m; success rates are over the completed runs. Times are wall-clock solve times of "
          "the successful runs (sample standard deviation). The paper gives no success rates, "
          "only histograms" +
          std::string(paper ? "." : ", and no numbers at all for this game.") + "</p>\n";
  return html;
}

std::string MetricText(const std::string& metric) {
  if (metric == "time_aligned") {
    return "time-aligned: q = max<sub>t</sub> ‖p(t) − p̃(t)‖ over all players' positions stacked "
           "(the paper's definition)";
  }
  if (metric == "path") {
    return "path: q = max<sub>i,k</sub> min<sub>j</sub> ‖p<sub>i</sub>(j) − p̃<sub>i</sub>(k)‖, "
           "the directed Hausdorff distance from the reference path to the run's path (the "
           "authors' scripts)";
  }
  return metric.empty() ? std::string(kDash) : Escape(metric);
}

std::string ShardText(const std::optional<std::pair<int, int>>& shard) {
  if (!shard || shard->second <= 1) return "";
  return ", shard " + std::to_string(shard->first) + " of " + std::to_string(shard->second) +
         " (`flinq merge` joins the shards)";
}

std::string PairSweepSection(const Game& game);
std::string MonteCarloSection(const Game& game);

}  // namespace

std::string GameSection(const Game& game, int index) {
  std::string html = "<section class=\"game\" id=\"" + game.id + "\" data-index=\"" +
                     std::to_string(index) + "\">\n<h2>" + Escape(game.title) + "</h2>\n";
  if (!game.description.empty()) {
    html += "<p class=\"description\">" + Escape(game.description) + "</p>\n";
  }
  html += "<ul class=\"meta\">\n<li><b>directory</b> " + Escape(game.directory) + "</li>\n";
  html += "<li><b>players</b> ";
  for (std::size_t i = 0; i < game.players.size(); ++i) {
    const PlayerInfo& p = game.players[i];
    std::string details = p.model;
    if (!p.lane.empty()) details += (details.empty() ? "" : ", ") + std::string("lane ") + p.lane;
    html += (i ? ", " : "") + std::string("<span class=\"player\">") + Escape(p.name) + "</span>" +
            (details.empty() ? "" : " (" + Escape(details) + ")");
  }
  html += "</li>\n<li><b>time grid</b> " + std::to_string(game.horizon) + " steps of " +
          Short(game.dt) + " s (" + Short(game.horizon * game.dt) + " s)</li>\n";
  if (game.has_pairs) {
    html += "<li><b>sweep</b> " + std::to_string(game.samples) + " (η0, ε) pairs";
    if (game.seed) html += ", seed " + std::to_string(*game.seed);
    html += ShardText(game.shard);
    html += ", q* = " + Short(game.q_star) + " m</li>\n";
    html += "<li><b>metric</b> " + MetricText(game.metric) + "</li>\n";
  }
  if (game.monte_carlo) {
    const MonteCarloInfo& mc = *game.monte_carlo;
    html += "<li><b>Monte Carlo</b> " + std::to_string(mc.samples) + " initial states";
    if (mc.seed) html += ", seed " + std::to_string(*mc.seed);
    html += ShardText(mc.shard) + ", σ = " + Short(mc.sigma) + "</li>\n";
  }
  html += "</ul>\n";
  if (game.has_pairs) html += PairSweepSection(game);
  if (game.monte_carlo) html += MonteCarloSection(game);
  return html + "</section>\n";
}

namespace {

std::string PairSweepSection(const Game& game) {
  std::string html;
  if (game.interrupted) {
    html += "<p class=\"warning\">This sweep was interrupted: not every pair was run.</p>\n";
  }
  html += SummaryTable(game);

  html +=
      "<h3>Reference equilibria, top-down</h3>\n<div class=\"row\">\n<figure class=\"td\">\n"
      "<svg class=\"topdown\" role=\"img\" aria-label=\"top-down view\"></svg>\n"
      "<div class=\"controls\"><button class=\"play\" type=\"button\">▶ play</button>"
      "<input type=\"range\" class=\"time-slider\" min=\"0\" max=\"" +
      std::to_string(game.horizon) +
      "\" step=\"1\" value=\"0\" aria-label=\"time step\">"
      "<span class=\"time-label\">t = 0.0 s</span></div>\n</figure>\n"
      "<div class=\"side\">\n<p>Each player's reference equilibrium for each solver: "
      "<b>flat solid, baseline dashed</b>; circles mark the positions at time t (filled: flat, "
      "hollow: baseline). Drag the slider or press play.</p>\n"
      "<p class=\"run-info\">Click a point in a scatter plot below to overlay that run's "
      "trajectory (dotted) and its positions (squares).</p>\n"
      "<button class=\"clear-run\" type=\"button\" hidden>clear run</button>\n</div>\n</div>\n";

  // One empty SVG per solver, which the page's script draws into.
  const auto plot_per_solver = [&](const char* svg_class, const char* label) {
    for (const SolverStats& s : game.solvers) {
      html += std::string("<svg class=\"") + svg_class + "\" data-solver=\"" + Escape(s.name) +
              "\" role=\"img\" aria-label=\"" + label + "\"></svg>\n";
    }
  };
  html +=
      "<h3>Sampled (η0, ε) pairs coloured by q <small>(paper Fig. 2)</small></h3>\n"
      "<div class=\"row plots\">\n";
  plot_per_solver("scatter", "scatter of eta0 and epsilon");
  html +=
      "</div>\n<h3>Histograms of q <small>(paper Figs. 3–5: baseline left, ours right)"
      "</small></h3>\n<div class=\"row plots\">\n";
  plot_per_solver("histogram", "histogram of q");
  html +=
      "</div>\n<p class=\"note\">Logarithmic q axis, 4 bins per decade with an edge at q*; "
      "runs beyond the axis are counted in its first or last bin, runs without a finite "
      "trajectory in the n/a bar. Both histograms share their axes.</p>\n"
      "<h3>Convergence of the reference solves</h3>\n<div class=\"row plots convergence\">"
      "</div>\n<p class=\"note\">The references' per-iteration logs (reference_&lt;solver&gt;"
      ".json), and a clicked run's (dotted) when the sweep stored its log in "
      "trajectories_&lt;solver&gt;.json; otherwise solve that run alone (<code>flinq solve GAME "
      "--eta0 … --epsilon … -o r.json</code>) and report r.json.</p>\n";
  return html;
}

std::string MonteCarloTable(const MonteCarloInfo& mc) {
  std::string html =
      "<table class=\"summary monte-carlo\">\n<thead>\n"
      "<tr><th rowspan=\"2\" class=\"left\">solver</th>"
      "<th colspan=\"7\" class=\"group\">perturbed initial states</th>"
      "<th colspan=\"4\" class=\"group\">nominal initial state</th></tr>\n"
      "<tr><th>samples</th><th>successes</th><th>success<br>rate</th>"
      "<th>p50 (s)</th><th>p90 (s)</th><th>p99 (s)</th><th class=\"left\">failures</th>"
      "<th>status</th><th>iterations</th><th>time (s)</th><th>closest<br>approach (m)</th>"
      "</tr>\n"
      "</thead>\n<tbody>\n";
  for (const MonteCarloSolver& s : mc.solvers) {
    const std::string samples = SamplesText(s.samples, s.completed);
    const std::string rate = SuccessRateText(s.successes, s.completed);
    std::string failures;
    for (const auto& [status, count] : s.statuses) {
      if (status == "converged") continue;
      failures += (failures.empty() ? "" : "<br>") + std::to_string(count) + " " + Escape(status);
    }
    // The settings every run used, under the solver's name: the table is wide enough.
    std::string settings = SettingsText(s.nominal.eta0, s.nominal.epsilon, std::nullopt, "");
    if (!settings.empty()) settings = "<br><small class=\"settings\">" + settings + "</small>";
    const std::string status_class = s.nominal.status == "converged" ? "status-ok" : "status-bad";
    html += "<tr class=\"" + SolverClass(s.name) + "\"><th class=\"left\"><span class=\"swatch\">" +
            "</span>" + SolverTitle(s.name) + settings + "</th><td>" + samples + "</td><td>" +
            std::to_string(s.successes) + "</td><td>" + rate + "</td><td>" + FixedOrDash(s.p50, 3) +
            "</td><td>" + FixedOrDash(s.p90, 3) + "</td><td>" + FixedOrDash(s.p99, 3) +
            "</td><td class=\"failures\">" + (failures.empty() ? "none" : failures) +
            "</td><td class=\"" + status_class + "\">" +
            (s.nominal.status.empty() ? std::string(kDash) : Escape(s.nominal.status)) +
            "</td><td>" + std::to_string(s.nominal.iterations) + "</td><td>" +
            FixedOrDash(s.nominal.time, 3) + "</td><td>" + FixedOrDash(s.nominal.min_distance, 2) +
            "</td></tr>\n";
  }
  return html + "</tbody>\n</table>\n";
}

std::string MonteCarloSection(const Game& game) {
  const MonteCarloInfo& mc = *game.monte_carlo;
  std::string html =
      "<h3 class=\"monte-carlo\">Robustness over initial states <small>(Monte Carlo, "
      "σ = " +
      Short(mc.sigma) + ")</small></h3>\n";
  std::string floors;
  for (std::size_t i = 0; i < mc.speed_floors.size(); ++i) {
    floors += (i ? ", " : "") + Short(mc.speed_floors[i]);
  }
  html += "<p class=\"note\">" + std::to_string(mc.samples) +
          " random initial states around the game's own: every player's position is moved by "
          "a normal offset of sd " +
          Short(mc.position_m) + " m in x and in y, its heading by sd " + Short(mc.heading_rad) +
          " rad and its speed by sd " + Short(mc.speed_mps) + " m/s" +
          (floors.empty() ? std::string() : " (at least " + floors + " m/s)") +
          ". Each is solved by each solver at the game's own settings. A run succeeds when it "
          "converged with a finite trajectory and costs; p50, p90 and p99 are percentiles of "
          "the successful runs' wall-clock solve times.</p>\n";
  if (mc.interrupted) {
    html +=
        "<p class=\"warning\">This Monte Carlo run was interrupted: not every initial "
        "state was solved.</p>\n";
  }
  html += MonteCarloTable(mc);
  html += "<h3>Solve times from perturbed initial states</h3>\n<div class=\"row plots\">\n";
  for (const MonteCarloSolver& s : mc.solvers) {
    html += "<svg class=\"time-histogram\" data-solver=\"" + Escape(s.name) +
            "\" role=\"img\" aria-label=\"histogram of solve times\"></svg>\n";
  }
  html +=
      "</div>\n<p class=\"note\">Logarithmic time axis, 8 bins per decade, shared by both "
      "histograms; failed runs are stacked in the pale part of each bar. Dashed lines: p50, p90 "
      "and p99 of the successes.</p>\n";
  return html;
}

}  // namespace

}  // namespace flinq::report_detail
