// SPDX-License-Identifier: BSD-3-Clause
#include "flinq/experiments/solve.hpp"

#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>
#include <utility>

#include "flinq/costs/player_cost.hpp"
#include "flinq/experiments/road.hpp"
#include "flinq/flat/flat_game.hpp"
#include "flinq/solver/ilq_solver.hpp"

namespace flinq {

const char* ToString(SolverKind kind) {
  return kind == SolverKind::kBaseline ? "baseline" : "flat";
}

SolverKind ParseSolverKind(const std::string& name) {
  if (name == "baseline") return SolverKind::kBaseline;
  if (name == "flat") return SolverKind::kFlat;
  FLINQ_THROW_UNLESS(false, "solver must be \"baseline\" or \"flat\", got \"" << name << "\"");
  return SolverKind::kBaseline;
}

IlqOptions ResolveOptions(const Scenario& scenario, SolverKind kind,
                          const OptionOverrides& overrides) {
  IlqOptions options =
      kind == SolverKind::kBaseline ? scenario.baseline_options : scenario.flat_options;
  if (overrides.eta0) options.initial_step = *overrides.eta0;
  if (overrides.epsilon) options.trust_region = *overrides.epsilon;
  if (overrides.paper_protocol) options.UsePaperProtocol();
  if (overrides.tolerance) options.convergence_tolerance = *overrides.tolerance;
  if (overrides.stationarity_tolerance) {
    options.stationarity_tolerance = *overrides.stationarity_tolerance;
  }
  if (overrides.max_iterations) options.max_iterations = *overrides.max_iterations;
  if (overrides.max_time_s) options.max_time_s = *overrides.max_time_s;
  options.Validate(scenario.baseline->dims().nx());
  return options;
}

ScenarioSolver::ScenarioSolver(const Scenario& scenario, SolverKind kind,
                               const IlqOptions& options)
    : scenario_(scenario),
      kind_(kind),
      options_(options),
      game_data_(scenario.baseline->CreateData()) {
  if (kind == SolverKind::kBaseline) {
    baseline_ = std::make_unique<IlqSolver>(scenario.baseline, options);
  } else {
    FLINQ_THROW_UNLESS(scenario.flat.problem != nullptr, scenario.name
                                                             << ": the flat solver is unavailable: "
                                                             << scenario.flat_unavailable);
    flat_ = std::make_unique<FlatIlqSolver>(scenario.flat, options);
  }
}

ScenarioSolver::~ScenarioSolver() = default;

void CheckInitialState(const Scenario& scenario, const VectorCRef& x0) {
  const GameDims& dims = scenario.baseline->dims();
  FLINQ_THROW_UNLESS(x0.size() == dims.nx(),
                     "initial state: expected " << dims.nx() << " entries, got " << x0.size());
  for (int i = 0; i < dims.num_players(); ++i) {
    const ScenarioPlayer& player = scenario.players[i];
    for (int s = 0; s < dims.state_dim(i); ++s) {
      const double value = x0(dims.state_offset(i) + s);
      FLINQ_THROW_UNLESS(std::isfinite(value), "players[" << i << "].initial_state."
                                                          << player.state_names[s]
                                                          << ": must be finite, got " << value);
    }
  }
}

SolveOutcome ScenarioSolver::Solve(const VectorCRef& x0, const SolveOutcome* warm_start) {
  CheckInitialState(scenario_, x0);
  FLINQ_THROW_UNLESS(warm_start == nullptr || warm_start->solver == kind_,
                     "a warm start must come from the same solver");
  SolveOutcome outcome;
  outcome.solver = kind_;
  outcome.options = options_;
  outcome.initial_state = x0;
  if (baseline_) {
    outcome.results = warm_start ? baseline_->Solve(x0, warm_start->results.trajectory,
                                                    warm_start->results.feedback)
                                 : baseline_->Solve(x0);
    outcome.nonlinear = outcome.results.trajectory;
  } else {
    const FlatResults& flat = warm_start ? flat_->Solve(x0, warm_start->results.trajectory,
                                                        warm_start->results.feedback)
                                         : flat_->Solve(x0);
    outcome.results = flat.flat;
    outcome.nonlinear = flat.nonlinear;
  }
  const GameProblem& game = *scenario_.baseline;
  outcome.game_costs.resize(game.dims().num_players());
  game.Start(x0, game_data_);
  game.Costs(outcome.nonlinear, outcome.game_costs, game_data_);
  outcome.minimum_distance = MinimumDistance(scenario_, outcome.nonlinear.states);
  const int players = static_cast<int>(scenario_.players.size());
  outcome.max_lane_deviation.resize(players);
  for (int i = 0; i < players; ++i) {
    outcome.max_lane_deviation(i) = MaxLaneDeviation(scenario_, i, outcome.nonlinear.states);
  }
  return outcome;
}

SolveOutcome SolveScenario(const Scenario& scenario, SolverKind kind, const IlqOptions& options,
                           const SolveOutcome* warm_start) {
  return ScenarioSolver(scenario, kind, options).Solve(scenario.baseline->initial_state, warm_start);
}

CertificateResults CertifyOutcome(const Scenario& scenario, const SolveOutcome& outcome,
                                  const CertificateOptions& options,
                                  NashCertifier::ProgressCallback progress) {
  const std::shared_ptr<const GameProblem>& problem =
      outcome.solver == SolverKind::kBaseline ? scenario.baseline : scenario.flat.problem;
  FLINQ_THROW_UNLESS(problem != nullptr, scenario.name << ": the flat game is unavailable: "
                                                       << scenario.flat_unavailable);
  NashCertifier certifier(problem, options);
  certifier.SetProgressCallback(std::move(progress));
  return certifier.Certify(outcome.results);
}

double MinimumDistance(const Scenario& scenario, const Matrix& states) {
  const std::vector<PositionDims> positions = PlayerPositions(*scenario.baseline->dynamics);
  double closest = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < positions.size(); ++i) {
    for (std::size_t j = i + 1; j < positions.size(); ++j) {
      const PositionDims& p = positions[i];
      const PositionDims& q = positions[j];
      for (int k = 0; k < states.cols(); ++k) {
        closest = std::min(
            closest, std::hypot(states(p.x, k) - states(q.x, k), states(p.y, k) - states(q.y, k)));
      }
    }
  }
  return closest;
}

double MaxLaneDeviation(const Scenario& scenario, int player, const Matrix& states) {
  const std::string& lane = scenario.players.at(player).lane;
  if (lane.empty()) return std::numeric_limits<double>::quiet_NaN();
  const Polyline2& line = *scenario.polylines.at(lane);
  // A lane_center term needs the player's position, so its model declares one.
  const PositionDims p = scenario.baseline->dynamics->position(player).value();
  double farthest = 0.0;
  for (int k = 0; k < states.cols(); ++k) {
    const double distance = line.Project(Point2(states(p.x, k), states(p.y, k))).distance;
    if (std::isnan(distance)) return distance;  // std::max would skip it
    farthest = std::max(farthest, distance);
  }
  return farthest;
}

Vector TrajectoryCosts(const GameProblem& problem, const Trajectory& trajectory,
                       const VectorCRef& x0) {
  Vector costs(problem.dims().num_players());
  GameData data = problem.CreateData();
  problem.Start(x0, data);
  problem.Costs(trajectory, costs, data);
  return costs;
}

std::vector<TermCost> CostByTerm(const Scenario& scenario, int player, const Trajectory& nonlinear,
                                 const VectorCRef& x0) {
  const GameProblem& game = *scenario.baseline;
  const auto* cost = dynamic_cast<const PlayerCost*>(game.costs.at(player).get());
  if (cost == nullptr) return {};
  const GameDims& d = game.dims();
  const int K = game.horizon;
  std::vector<TermCost> terms;
  // State terms count at every stage and at t_K, control terms at the stages (PlayerCost).
  for (const PlayerCost::StateEntry& entry : cost->state_terms()) {
    TermCost term{entry.term->name(), -1, 0.0};
    const double start = entry.term->StartParameter(x0);
    for (int k = 0; k <= K; ++k) {
      term.value += entry.term->EvaluateAtStart(start, game.time(k), nonlinear.states.col(k));
    }
    terms.push_back(std::move(term));
  }
  for (const PlayerCost::ControlEntry& entry : cost->control_terms()) {
    TermCost term{entry.term->name(), entry.player, 0.0};
    const int o = d.input_offset(entry.player), m = d.input_dim(entry.player);
    for (int k = 0; k < K; ++k) {
      term.value += entry.term->Evaluate(game.time(k), nonlinear.controls.col(k).segment(o, m));
    }
    terms.push_back(std::move(term));
  }
  return terms;
}

namespace {

nlohmann::json Rows(const Matrix& block) {
  nlohmann::json rows = nlohmann::json::array();
  for (int k = 0; k < block.cols(); ++k) {
    nlohmann::json row = nlohmann::json::array();
    for (int r = 0; r < block.rows(); ++r) row.push_back(block(r, k));
    rows.push_back(std::move(row));
  }
  return rows;
}

/// JSON has no NaN or ∞: such numbers are written as null.
nlohmann::json Number(double value) {
  return std::isfinite(value) ? nlohmann::json(value) : nlohmann::json(nullptr);
}

/// Player i's strategy in absolute coordinates, u_i,k = −P_i,k s_k − α_i,k on the solver's
/// joint state s: the IlqResults form û − P (s − ŝ) with α_i,k = −(û_i,k + P_i,k ŝ_k).
nlohmann::json StrategyJson(const GameDims& d, int player, const IlqResults& r) {
  const int c = d.input_offset(player), m = d.input_dim(player);
  nlohmann::json gains = nlohmann::json::array();
  Matrix alpha(m, r.trajectory.horizon());
  for (int k = 0; k < r.trajectory.horizon(); ++k) {
    const auto P = r.feedback[k].middleRows(c, m);
    gains.push_back(Rows(P.transpose()));  // row-major: k_i rows of nx gains
    alpha.col(k) = -(r.trajectory.controls.col(k).segment(c, m) + P * r.trajectory.states.col(k));
  }
  return {{"P", std::move(gains)}, {"alpha", Rows(alpha)}};
}

// The columns of player i's own state rows that hold its (p_x, p_y), or null.
nlohmann::json PositionJson(const DiscreteDynamics& dynamics, int player) {
  const std::optional<PositionDims> position = dynamics.position(player);
  if (!position) return nullptr;
  const int offset = dynamics.dims().state_offset(player);
  return {position->x - offset, position->y - offset};
}

nlohmann::json CostTermsJson(const Scenario& scenario, int player, const SolveOutcome& outcome) {
  nlohmann::json terms = nlohmann::json::array();
  for (const TermCost& term :
       CostByTerm(scenario, player, outcome.nonlinear, outcome.initial_state)) {
    terms.push_back(
        {{"name", term.name},
         {"input_of", term.input_of < 0 ? nlohmann::json(nullptr)
                                        : nlohmann::json(scenario.players[term.input_of].name)},
         {"value", Number(term.value)}});
  }
  return terms;
}

nlohmann::json CertificateJson(const Scenario& scenario, const CertificateResults& certificate) {
  nlohmann::json players = nlohmann::json::array();
  for (std::size_t i = 0; i < certificate.players.size(); ++i) {
    const PlayerCertificate& p = certificate.players[i];
    players.push_back({{"name", scenario.players[i].name},
                       {"cost", Number(p.cost)},
                       {"best_response_cost", Number(p.best_response_cost)},
                       {"nash_gap", Number(p.nash_gap)},
                       {"relative_nash_gap", Number(p.relative_nash_gap)},
                       {"residual", Number(p.residual)},
                       {"iterations", p.iterations},
                       {"status", ToString(p.status)},
                       {"message", p.message},
                       {"certified", p.certified}});
  }
  return {{"status", ToString(certificate.status)},
          {"certified", certificate.certified},
          {"relative_gap_threshold", certificate.relative_gap_threshold},
          {"time_budget_s", Number(certificate.time_budget_s)},
          {"max_relative_gap", Number(certificate.max_relative_gap)},
          {"time_s", certificate.time_s},
          {"players", std::move(players)}};
}

}  // namespace

std::string ResultJson(const Scenario& scenario, const SolveOutcome& outcome) {
  const IlqResults& r = outcome.results;
  const GameDims& d = scenario.baseline->dims();
  const bool flat = outcome.solver == SolverKind::kFlat;
  nlohmann::json out;
  out["format"] = "flinq-result";
  out["format_version"] = 1;
  out["scenario"] = scenario.name;
  out["source"] = scenario.source;
  out["description"] = scenario.description;
  // The road travels with the result, so that a report drawn elsewhere shows the lanes.
  out["polylines"] = PolylinesJson(scenario);
  out["solver"] = ToString(outcome.solver);
  out["coordinates"] = flat ? "xi_z" : "x_u";
  out["status"] = ToString(r.status);
  out["message"] = r.message;
  out["iterations"] = r.iterations;
  out["returned_iteration"] = r.returned_iteration;
  out["saddle_escapes"] = r.saddle_escapes;
  if (r.failed_iteration >= 0) out["failed_iteration"] = r.failed_iteration;
  out["solve_time_s"] = r.solve_time_s;
  out["phase_times_s"] = {{"linearize", r.phase_times.linearize_s},
                          {"quadraticize", r.phase_times.quadraticize_s},
                          {"lq_solve", r.phase_times.lq_solve_s},
                          {"line_search", r.phase_times.line_search_s},
                          {"costs", r.phase_times.costs_s}};
  out["dt"] = scenario.baseline->dt();
  out["initial_time"] = scenario.baseline->initial_time;
  out["horizon"] = scenario.baseline->horizon;
  out["minimum_distance"] = Number(outcome.minimum_distance);
  double lane_deviation = std::numeric_limits<double>::quiet_NaN();  // players with a lane
  for (const double deviation : outcome.max_lane_deviation) {
    if (!std::isnan(deviation)) lane_deviation = std::fmax(lane_deviation, deviation);
  }
  out["max_lane_deviation"] = Number(lane_deviation);
  const IlqOptions& options = outcome.options;
  out["options"] = {{"eta0", options.initial_step},
                    {"epsilon", options.trust_region},
                    {"tolerance", options.convergence_tolerance},
                    {"convergence_test", ToString(options.convergence_test)},
                    {"stationarity_tolerance", options.stationarity_tolerance},
                    {"step_growth", options.step_growth},
                    {"stall_window", options.stall_window},
                    {"stall_damping", options.stall_damping},
                    {"saddle_escapes", options.saddle_escapes},
                    {"control_regularization", options.control_regularization},
                    {"adaptive_damping", options.adaptive_damping},
                    {"convexify_steps", options.convexify_steps},
                    {"damp_overlong_steps", options.damp_overlong_steps},
                    {"max_iterations", options.max_iterations},
                    {"max_time_s", Number(options.max_time_s)}};
  nlohmann::json log = nlohmann::json::array();
  for (std::size_t p = 0; p < r.log.size(); ++p) {
    const IterationRecord& record = r.log[p];
    nlohmann::json costs = nlohmann::json::array(), stationarity = nlohmann::json::array();
    for (int i = 0; i < d.num_players(); ++i) {
      costs.push_back(Number(r.cost_log(i, p)));
      stationarity.push_back(Number(r.stationarity_log(i, p)));
    }
    log.push_back({{"iteration", record.iteration},
                   {"costs", costs},
                   {"stationarity", stationarity},
                   {"step", record.step_size},
                   {"backtracks", record.backtracks},
                   {"damping", record.damping},
                   {"change", Number(record.trajectory_change)},
                   {"time_s", record.time_s}});
  }
  out["log"] = std::move(log);
  nlohmann::json players = nlohmann::json::array();
  for (int i = 0; i < d.num_players(); ++i) {
    const ScenarioPlayer& player = scenario.players[i];
    const int o = d.state_offset(i), n = d.state_dim(i);
    const int c = d.input_offset(i), m = d.input_dim(i);
    nlohmann::json entry = {
        {"name", player.name},
        {"model", player.model},
        {"cost", Number(outcome.game_costs(i))},
        {"cost_terms", CostTermsJson(scenario, i, outcome)},
        {"lane", player.lane.empty() ? nlohmann::json(nullptr) : nlohmann::json(player.lane)},
        {"max_lane_deviation", Number(outcome.max_lane_deviation(i))},
        {"stationarity", Number(r.stationarity(i))},
        {"gradient_norm", Number(r.gradient_norms(i))},
        {"state_names", player.state_names},
        {"input_names", player.input_names},
        {"position", PositionJson(*scenario.baseline->dynamics, i)},
        {"states", Rows(outcome.nonlinear.states.middleRows(o, n))},
        {"controls", Rows(outcome.nonlinear.controls.middleRows(c, m))}};
    if (flat) {
      entry["flat_game_cost"] = Number(r.player_costs(i));
      entry["flat_state_names"] = player.flat_state_names;
      entry["flat_input_names"] = player.flat_input_names;
      entry["flat_states"] = Rows(r.trajectory.states.middleRows(o, n));
      entry["flat_controls"] = Rows(r.trajectory.controls.middleRows(c, m));
    }
    if (static_cast<int>(r.feedback.size()) == r.trajectory.horizon()) {
      entry["strategy"] = StrategyJson(d, i, r);
    }
    players.push_back(std::move(entry));
  }
  out["players"] = std::move(players);
  if (outcome.certificate) out["certificate"] = CertificateJson(scenario, *outcome.certificate);
  return out.dump(1) + "\n";
}

}  // namespace flinq
