// SPDX-License-Identifier: BSD-3-Clause
// The file of `flinq simulate -o`; docs/mpc.md explains it, schemas/simulation.schema.json
// checks it.
#include <cmath>
#include <nlohmann/json.hpp>

#include "flinq/mpc/simulate.hpp"

namespace flinq::mpc {
namespace {

using Json = nlohmann::ordered_json;

Json NumberOrNull(double value) { return std::isfinite(value) ? Json(value) : Json(); }

Json PerPlayer(const SavedSolve& saved, const Vector& values) {
  Json out = Json::object();
  for (std::size_t i = 0; i < saved.players.size(); ++i) {
    out[saved.players[i]] = NumberOrNull(values(static_cast<int>(i)));
  }
  return out;
}

Json Columns(const Matrix& m) {
  Json out = Json::array();
  for (Eigen::Index k = 0; k < m.cols(); ++k) {
    Json column = Json::array();
    for (Eigen::Index r = 0; r < m.rows(); ++r) column.push_back(NumberOrNull(m(r, k)));
    out.push_back(std::move(column));
  }
  return out;
}

Json PolicyJson(const SavedSolve& saved, const ExecutedPolicy& p) {
  return {{"aborted", p.aborted},
          {"abort_reason", p.abort_reason},
          {"costs", PerPlayer(saved, p.costs)},
          {"max_deviation_m", NumberOrNull(p.max_deviation)},
          {"minimum_distance_m", NumberOrNull(p.minimum_distance)},
          {"states", Columns(p.realized.states)},
          {"controls", Columns(p.realized.controls)}};
}

Json SummaryJson(const SavedSolve& saved, const PolicySummary& s) {
  return {{"aborted_runs", s.aborted_runs},
          {"mean_costs", PerPlayer(saved, s.mean_costs)},
          {"mean_max_deviation_m", NumberOrNull(s.mean_max_deviation)},
          {"max_deviation_m", NumberOrNull(s.max_deviation)},
          {"mean_minimum_distance_m", NumberOrNull(s.mean_minimum_distance)},
          {"minimum_distance_m", NumberOrNull(s.minimum_distance)}};
}

}  // namespace

std::string SimulationJson(const Scenario& scenario, const SavedSolve& saved,
                           const SimulationOptions& options, const Simulation& simulation) {
  Json players = Json::array();
  for (const ScenarioPlayer& p : scenario.players) {
    players.push_back({{"name", p.name}, {"states", p.state_names}, {"inputs", p.input_names}});
  }
  Json runs = Json::array();
  for (const SimulationRun& run : simulation.runs) {
    runs.push_back({{"index", run.index},
                    {"initial_state", Columns(run.initial_state).at(0)},
                    {"feedback", PolicyJson(saved, run.feedback)},
                    {"open_loop", PolicyJson(saved, run.open_loop)}});
  }
  const Json root = {
      {"format", "flinq-simulation"},
      {"format_version", 1},
      {"result", saved.path},
      {"scenario", saved.scenario},
      {"source", scenario.source},
      {"solver", ToString(saved.solver)},
      {"dt", saved.dt},
      {"initial_time", saved.initial_time},
      {"horizon", saved.horizon},
      {"perturb", options.perturb_sigma},
      {"disturbance", options.disturbance_sigma},
      {"seed", options.seed},
      {"players", std::move(players)},
      {"reexecution_error", NumberOrNull(simulation.reexecution_error)},
      {"summary",
       {{"runs", simulation.runs.size()},
        {"feedback", SummaryJson(saved, Summarize(simulation, true))},
        {"open_loop", SummaryJson(saved, Summarize(simulation, false))}}},
      {"runs", std::move(runs)}};
  return root.dump(1) + "\n";
}

}  // namespace flinq::mpc
