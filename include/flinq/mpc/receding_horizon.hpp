// SPDX-License-Identifier: BSD-3-Clause
// Receding-horizon game planning: the equilibrium of the next horizon, replanned from measured
// states, warm-started from the previous plan, under a wall-clock budget (docs/mpc.md).
#pragma once

#include <chrono>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "flinq/experiments/solve.hpp"
#include "flinq/mpc/rollout.hpp"
#include "flinq/scenarios/scenario.hpp"
#include "flinq/solver/ilq_solver.hpp"

namespace flinq::mpc {

enum class HorizonMode {
  /// Every plan covers K steps from the plan's time; the warm start is extended at the end.
  kReceding,
  /// Every plan ends at the scenario's final time t0 + K·dt: K − s steps after s elapsed.
  kShrinking,
};

/// How the cost terms that read time (a goal's start_time, a route's t0) see a receding plan.
enum class TimeReference {
  kAbsolute,  ///< at the absolute time of each step: the goal stays where the clock puts it
  kHorizon,   ///< at the time since the plan's start: the goal moves with the horizon
};

enum class PlanStatus {
  kConverged,     ///< the solver converged within the budget
  kBestIterate,   ///< the budget ran out: the iterate closest to stationarity (time_limit)
  kNotConverged,  ///< the solver stopped otherwise (max_iterations, stalled, saddle_point,
                  ///< line_search_failed) with a finite iterate, which is used
  kFallback,      ///< the solve failed: the previous plan, shifted and extended, is used
  kFailed,        ///< the first solve failed: there is no plan to fall back to
};

/// Snake-case name used in JSON, e.g. "best_iterate".
const char* ToString(PlanStatus status);
const char* ToString(HorizonMode mode);
const char* ToString(TimeReference reference);
/// "receding" / "shrinking"; throws InvalidArgument otherwise.
HorizonMode ParseHorizonMode(const std::string& name);

struct PlannerOptions {
  SolverKind solver{SolverKind::kFlat};
  HorizonMode horizon_mode{HorizonMode::kReceding};
  TimeReference time_reference{TimeReference::kAbsolute};
  /// Wall-clock budget of each replan after the first (s); the solver's max_time_s.
  double budget_s{std::numeric_limits<double>::infinity()};
  /// Budget of the first, cold plan (s); it is usually computed before the loop starts.
  double first_budget_s{std::numeric_limits<double>::infinity()};

  /// Throws InvalidArgument naming the option.
  void Validate() const;
};

/// One plan: the equilibrium of the horizon starting at step `start_step`. Strategies are
/// in the solver's coordinates: u_k = û_k − P_k (x_k − x̂_k) for the baseline,
/// z_k = ẑ_k − P_k (ξ(x_k) − ξ̂_k) for the flat solver, whose u_k over the step is
/// FlatInputHold's.
struct Plan {
  int start_step{0};     ///< s: steps since the planner's first plan
  double start_time{0};  ///< absolute time of step 0 of the plan
  PlanStatus status{PlanStatus::kFailed};
  SolveStatus solve_status{SolveStatus::kMaxIterations};
  int iterations{0};  ///< of the solve whose result is used (the retry's, if any)
  /// That solve started from zero inputs: the first plan, or a replan whose warm start's
  /// rollout from the measured state was not admissible, which then solved cold within what
  /// was left of its budget (docs/mpc.md, "The warm start").
  bool cold_start{true};
  double latency_s{0.0};  ///< wall time of Replan(), shift and mapping included
  bool deadline_met{true};
  /// The calling thread's CPU time in Replan(): latency_s less the time other processes held
  /// its core. A missed deadline whose CPU time is within the budget is the machine's.
  double cpu_time_s{0.0};
  bool cpu_deadline_met{true};
  /// The solver's message of the solve whose result is used or failed: for a time limit, the
  /// piece of work that had no room left (docs/mpc.md, "The budget").
  std::string message;
  /// That solve's longest piece of work on its clock (IlqResults::longest_piece_s): a miss
  /// whose piece is far longer than budget_margin_s() was held up by the machine.
  double longest_piece_s{0.0};
  Vector stationarity;           ///< σ_i of the solve's returned iterate (NaN if not evaluated)
  Trajectory nominal;            ///< (x, u) or (ξ, z), the plan's horizon steps
  std::vector<Matrix> feedback;  ///< P_k, one per step
  Matrix states;                 ///< the nominal trajectory in x (λ(ξ̂_k) for the flat solver)
};

/// Plans for one scenario. Receding plans reuse one solver and preallocated buffers: after the
/// first replan, Replan() allocates nothing beyond what IlqSolver::Solve does (its messages
/// and log copies). Shrinking plans build a game of K − s steps per replan (they allocate).
/// Not thread-safe; one planner per thread.
class RecedingHorizonPlanner {
 public:
  /// Throws InvalidArgument for invalid options or an unavailable flat game.
  RecedingHorizonPlanner(const Scenario& scenario, PlannerOptions options,
                         const IlqOptions& solver_options);
  ~RecedingHorizonPlanner();

  /// The plan for the horizon from absolute time t (on the scenario's grid, not before the
  /// previous plan) and the measured state. The first call is a cold solve; later calls are
  /// warm-started from the previous plan shifted by the elapsed steps.
  const Plan& Replan(double t, const VectorCRef& x_measured);
  /// Every player's input at absolute time t (within the current plan) and state x, from the
  /// current plan's feedback strategies (flat: FlatInputHold's input for the step from x).
  /// Does not allocate.
  void Control(double t, const VectorCRef& x, VectorRef u);

  const Plan& plan() const { return plan_; }
  /// The warm start of the last replan, in the solver's coordinates (tests compare with it).
  const Trajectory& warm_start() const { return warm_.nominal; }
  const std::vector<Matrix>& warm_feedback() const { return warm_.feedback; }
  /// The receding game the warm solver solves (costs on the planner's clock, started at the
  /// scenario's start).
  std::shared_ptr<const GameProblem> receding_problem() const { return receding_problem_; }
  /// The replans' solver options: max_time_s is budget_s less budget_margin_s().
  const IlqOptions& warm_options() const { return warm_options_; }
  /// The step size the next replan's solve starts its first line search at: 1 after a solve
  /// that converged with full steps, else the game's η0.
  double warm_first_step() const { return warm_first_step_; }
  /// The first solve's longest piece of work (s; IlqResults::longest_piece_s), at most half
  /// the budget, kept free in every replan's budget for the solver's overrun and the replan's
  /// work outside the solve.
  double budget_margin_s() const { return budget_margin_s_; }
  /// The solver's state ξ = ξ(x) (flat) or x itself.
  void ToSolverState(const VectorCRef& x, VectorRef state) const;

 private:
  int StepOf(double t) const;
  /// Writes the previous plan shifted by `elapsed` steps into warm_, extended to `horizon`.
  void ShiftPlan(int elapsed, int horizon);
  /// Copies a solve's result into plan_, or falls back to warm_ (null: no solve, the
  /// measured state is singular).
  void Accept(const IlqResults* results, bool first, bool cold_start);
  /// Solves cold from the measured state with what is left of the replan's solve budget
  /// (null: nothing is left).
  const IlqResults* ColdRetry(IlqSolver& solver, std::chrono::steady_clock::time_point start);
  void MapStates(Plan& plan);
  void ReserveBudgetMargin(const IlqResults& cold);
  /// The first step of the next warm solve after `results` (docs/mpc.md, "The warm start").
  double NextWarmFirstStep(const IlqResults& results) const;

  const Scenario& scenario_;
  PlannerOptions options_;
  IlqOptions warm_options_, first_options_;
  std::shared_ptr<const GameProblem> game_;  ///< the solver's game (baseline or flat)
  /// Absolute time of step 0 of the receding game, read by its costs (docs/mpc.md).
  std::shared_ptr<double> window_start_;
  std::shared_ptr<const GameProblem> receding_problem_;
  std::unique_ptr<IlqSolver> first_solver_, warm_solver_;
  std::unique_ptr<DiscreteDynamicsData> dynamics_data_;
  std::unique_ptr<FlatInputHold> flat_hold_;  ///< the flat solver's input over a step
  bool started_{false};
  double initial_time_{0.0};
  double budget_margin_s_{0.0};
  double warm_first_step_;  ///< η of the next warm solve's first line search
  Plan plan_, warm_;
  Vector state_, scratch_, dz_;
};

}  // namespace flinq::mpc
