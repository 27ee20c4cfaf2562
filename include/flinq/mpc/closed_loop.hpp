// SPDX-License-Identifier: BSD-3-Clause
// Closed-loop simulation of receding-horizon game planning on the true nonlinear dynamics,
// one run or a Monte Carlo study over perturbed initial states (docs/mpc.md).
#pragma once

#include <limits>
#include <string>
#include <vector>

#include "flinq/experiments/monte_carlo.hpp"
#include "flinq/mpc/receding_horizon.hpp"
#include "flinq/mpc/rollout.hpp"

namespace flinq::mpc {

struct ClosedLoopOptions {
  double duration_s{-1.0};  ///< simulated time; < 0 means the scenario's horizon K·dt
  int replan_every{1};      ///< steps between replans, 1 … K − 1
  /// Initial-state spread and per-step process noise, both in the units of
  /// PerturbationScale (p_x, p_y, θ, v); the noise's sd per step is disturbance·scale.
  double perturb_sigma{0.0};
  double disturbance_sigma{0.0};
  unsigned seed{0};
  int runs{1};
  int jobs{1};          ///< worker threads for runs; 0 means one per core
  int record_plans{1};  ///< the first runs whose every plan's path is kept (for the report)

  /// Throws InvalidArgument naming the option (horizon K bounds replan_every).
  void Validate(int horizon) const;
};

struct ReplanRecord {
  int step{0};
  double time_s{0.0};
  double latency_s{0.0};
  int iterations{0};
  bool cold_start{true};  ///< Plan::cold_start
  PlanStatus status{PlanStatus::kFailed};
  SolveStatus solve_status{SolveStatus::kMaxIterations};
  double stationarity{0.0};  ///< max_i σ_i (NaN for a fallback)
  bool deadline_met{true};
  double cpu_time_s{0.0};  ///< Plan::cpu_time_s
  bool cpu_deadline_met{true};
  std::string message;          ///< Plan::message
  double longest_piece_s{0.0};  ///< Plan::longest_piece_s
  Matrix planned_states;  ///< the plan's nominal x, when its run records plans (else empty)
};

struct ClosedLoopRun {
  int index{0};
  Vector initial_state;
  Trajectory realized;      ///< x_0 … x_M and the inputs applied, on the true dynamics
  Matrix open_loop_states;  ///< the first plan's nominal x: what the loop would do without replans
  std::vector<ReplanRecord> replans;  ///< replans[0] is the first, cold plan
  /// What every replan after the first keeps free of its budget (the planner's
  /// budget_margin_s()).
  double budget_margin_s{0.0};
  /// Σ_{k<M} ℓ_i(t_k, x_k, u_k) + ℓ_i^K(t_M, x_M) of the (x, u) game at absolute times.
  Vector realized_costs;
  double minimum_distance{std::numeric_limits<double>::infinity()};
  /// max_k ‖p_k − p̂_k‖ of any player between the realized and the open-loop positions
  /// over the steps both have, m.
  double open_loop_deviation{0.0};
  bool aborted{false};  ///< the first plan failed, or a state left the model's domain
  std::string abort_reason;
};

/// One closed-loop run from x0: plan at t0, then for every step k apply each player's
/// feedback strategy of the current plan at x_k, step the true dynamics (the scenario's
/// (x, u) game's discretization), add process noise, and replan every `replan_every` steps
/// from the measured (noisy) state.
ClosedLoopRun RunClosedLoop(const Scenario& scenario, const PlannerOptions& planner,
                            const IlqOptions& solver_options, const ClosedLoopOptions& loop,
                            const Vector& x0, int index = 0);

struct MpcStudy {
  std::vector<ClosedLoopRun> runs;
};

/// `loop.runs` runs from initial states sampled as the Monte Carlo study samples them
/// (SampleInitialStates with perturb_sigma and seed; σ = 0 gives the nominal state), each
/// with its own noise generator seeded from (seed, run index), on `loop.jobs` threads.
MpcStudy RunMpcStudy(const ScenarioSource& game, const PlannerOptions& planner,
                     const IlqOptions& solver_options, const ClosedLoopOptions& loop);

/// The file of `flinq mpc -o` (docs/mpc.md): options, per run every replan and the realized
/// trajectory, and the summary (latency percentiles, deadline misses, minimum distance,
/// realized costs).
std::string MpcJson(const Scenario& scenario, const PlannerOptions& planner,
                    const ClosedLoopOptions& loop, const MpcStudy& study);

/// Latency percentiles over every replan after the first of all runs, and the other
/// summary numbers of MpcJson, for printing.
struct MpcSummary {
  int replans{0}, deadline_misses{0}, fallbacks{0}, aborted_runs{0};
  /// Missed deadlines whose replan's CPU time was within the budget: the thread was
  /// descheduled (other processes) for longer than the replan's slack.
  int preempted_misses{0};
  /// Of the others, those whose solve had a piece of work longer than twice the run's
  /// budget_margin_s: the margin is room for a piece twice the longest of the cold solve's
  /// (docs/mpc.md, "The budget"), so these were held up by the machine, not by the planner.
  int held_up_misses{0};
  /// Replans after the first that solved cold: their warm start's rollout was not admissible.
  int cold_starts{0};
  double latency_p50_s{0}, latency_p90_s{0}, latency_p99_s{0}, latency_max_s{0};
  double minimum_distance{std::numeric_limits<double>::infinity()};
  double max_open_loop_deviation{0.0};
  Vector mean_realized_costs;
};
MpcSummary Summarize(const MpcStudy& study);

}  // namespace flinq::mpc
