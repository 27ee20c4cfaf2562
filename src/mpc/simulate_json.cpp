// SPDX-License-Identifier: BSD-3-Clause
// The file of `flinq simulate -o`; docs/mpc.md explains it, schemas/simulation.schema.json
// checks it.
#include <cmath>

#include "flinq/mpc/simulate.hpp"
#include "json_values.hpp"

namespace flinq::mpc {
namespace {

using namespace json_values;

Json PolicyJson(const Scenario& scenario, const ExecutedPolicy& p) {
  return {{"aborted", p.aborted},
          {"abort_reason", p.abort_reason},
          {"costs", PerPlayer(scenario, p.costs)},
          {"max_deviation_m", NumberOrNull(p.max_deviation)},
          {"minimum_distance_m", NumberOrNull(p.minimum_distance)},
          {"states", Columns(p.realized.states)},
          {"controls", Columns(p.realized.controls)}};
}

Json SummaryJson(const Scenario& scenario, const PolicySummary& s) {
  return {{"aborted_runs", s.aborted_runs},
          {"mean_costs", PerPlayer(scenario, s.mean_costs)},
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
                    {"feedback", PolicyJson(scenario, run.feedback)},
                    {"open_loop", PolicyJson(scenario, run.open_loop)}});
  }
  const Json root = {{"format", "flinq-simulation"},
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
                       {"feedback", SummaryJson(scenario, Summarize(simulation, true))},
                       {"open_loop", SummaryJson(scenario, Summarize(simulation, false))}}},
                     {"runs", std::move(runs)}};
  return root.dump(1) + "\n";
}

}  // namespace flinq::mpc
