// SPDX-License-Identifier: BSD-3-Clause
// The result file of `flinq mpc -o`; its fields are documented in docs/mpc.md.
#include <cmath>

#include "flinq/experiments/road.hpp"
#include "flinq/mpc/closed_loop.hpp"
#include "json_values.hpp"

namespace flinq::mpc {
namespace {

using namespace json_values;

Json Milliseconds(double seconds) { return NumberOrNull(1e3 * seconds); }

/// Per step of the plan, each player's [p_x, p_y] (where its model says), to the millimetre:
/// the report draws them. A player whose model has no position is [null, null].
Json PlannedPositions(const Scenario& scenario, const Matrix& states) {
  const DiscreteDynamics& dynamics = *scenario.baseline->dynamics;
  Json steps = Json::array();
  for (Eigen::Index k = 0; k < states.cols(); ++k) {
    Json players = Json::array();
    for (int i = 0; i < dynamics.dims().num_players(); ++i) {
      const std::optional<PositionDims> p = dynamics.position(i);
      const auto millimetres = [&](int row) {
        return p ? NumberOrNull(std::round(1e3 * states(row, k)) / 1e3) : Json(nullptr);
      };
      players.push_back(Json::array({millimetres(p ? p->x : 0), millimetres(p ? p->y : 0)}));
    }
    steps.push_back(std::move(players));
  }
  return steps;
}

Json RunJson(const Scenario& scenario, const ClosedLoopRun& run) {
  Json replans = Json::array();
  for (const ReplanRecord& r : run.replans) {
    replans.push_back({{"step", r.step},
                       {"t", r.time_s},
                       {"latency_ms", Milliseconds(r.latency_s)},
                       {"cpu_ms", Milliseconds(r.cpu_time_s)},
                       {"iterations", r.iterations},
                       {"cold_start", r.cold_start},
                       {"status", ToString(r.status)},
                       {"solve_status", ToString(r.solve_status)},
                       {"stationarity", NumberOrNull(r.stationarity)},
                       {"deadline_met", r.deadline_met},
                       {"longest_piece_ms", Milliseconds(r.longest_piece_s)},
                       {"message", r.message}});
    if (r.planned_states.size()) {
      replans.back()["planned_positions"] = PlannedPositions(scenario, r.planned_states);
    }
  }
  return {{"index", run.index},
          {"initial_state", Columns(run.initial_state).at(0)},
          {"aborted", run.aborted},
          {"abort_reason", run.abort_reason},
          {"minimum_distance_m", NumberOrNull(run.minimum_distance)},
          {"open_loop_deviation_m", NumberOrNull(run.open_loop_deviation)},
          {"budget_margin_ms", Milliseconds(run.budget_margin_s)},
          {"realized_costs", PerPlayer(scenario, run.realized_costs)},
          {"replans", std::move(replans)},
          {"states", Columns(run.realized.states)},
          {"controls", Columns(run.realized.controls)}};
}

}  // namespace

std::string MpcJson(const Scenario& scenario, const PlannerOptions& planner,
                    const ClosedLoopOptions& loop, const MpcStudy& study) {
  const MpcSummary s = Summarize(study);
  const GameProblem& game = *scenario.baseline;
  Json players = Json::array();
  for (const ScenarioPlayer& p : scenario.players) {
    players.push_back({{"name", p.name},
                       {"lane", p.lane.empty() ? Json(nullptr) : Json(p.lane)},
                       {"states", p.state_names},
                       {"inputs", p.input_names}});
  }
  Json runs = Json::array();
  for (const ClosedLoopRun& run : study.runs) runs.push_back(RunJson(scenario, run));
  Json root = {{"format", "flinq-mpc-1"},
               {"scenario", scenario.name},
               {"source", scenario.source},
               {"description", scenario.description},
               {"polylines", PolylinesJson(scenario)},
               {"solver", ToString(planner.solver)},
               {"horizon_mode", ToString(planner.horizon_mode)},
               {"time_reference", ToString(planner.time_reference)},
               {"dt", game.dt()},
               {"horizon", game.horizon},
               {"budget_ms", Milliseconds(planner.budget_s)},
               {"first_budget_ms", Milliseconds(planner.first_budget_s)},
               {"duration_s", loop.duration_s < 0.0 ? game.horizon * game.dt() : loop.duration_s},
               {"replan_every", loop.replan_every},
               {"perturb", loop.perturb_sigma},
               {"disturbance", loop.disturbance_sigma},
               {"seed", loop.seed},
               {"record_plans", loop.record_plans},
               {"players", std::move(players)},
               {"summary",
                {{"runs", study.runs.size()},
                 {"aborted_runs", s.aborted_runs},
                 {"replans", s.replans},
                 {"deadline_misses", s.deadline_misses},
                 {"preempted_misses", s.preempted_misses},
                 {"held_up_misses", s.held_up_misses},
                 {"fallbacks", s.fallbacks},
                 {"cold_starts", s.cold_starts},
                 {"latency_ms",
                  {{"p50", Milliseconds(s.latency_p50_s)},
                   {"p90", Milliseconds(s.latency_p90_s)},
                   {"p99", Milliseconds(s.latency_p99_s)},
                   {"max", Milliseconds(s.latency_max_s)}}},
                 {"minimum_distance_m", NumberOrNull(s.minimum_distance)},
                 {"max_open_loop_deviation_m", NumberOrNull(s.max_open_loop_deviation)},
                 {"mean_realized_costs", PerPlayer(scenario, s.mean_realized_costs)}}},
               {"runs", std::move(runs)}};
  return root.dump(1) + "\n";
}

}  // namespace flinq::mpc
