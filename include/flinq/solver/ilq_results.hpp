// SPDX-License-Identifier: BSD-3-Clause
// What an iterative LQ game solve returns.
#pragma once

#include <string>
#include <vector>

#include "flinq/core/trajectory.hpp"

namespace flinq {

enum class SolveStatus {
  kConverged,         ///< passed the options' convergence test (IlqOptions::convergence_test)
  kMaxIterations,     ///< max_iterations reached first
  kLineSearchFailed,  ///< no step within max_backtracks satisfied the trust region
  kNumericalFailure,  ///< a non-finite rollout, cost or LQ step, or a singular LQ game
  kSingular,          ///< every trial step crossed a state where the dynamics are undefined
  kTimeLimit,         ///< max_time_s reached (see returned_iteration)
  kStalled,           ///< the stationarity measure stopped decreasing (stall_window)
  kSaddlePoint,       ///< stationary, but some player's stage problem has no minimum there
};

/// Snake-case name used in JSON and on the command line, e.g. "line_search_failed".
const char* ToString(SolveStatus status);

/// One iteration p: the step taken and its cost. Entry 0 describes the initial rollout.
struct IterationRecord {
  int iteration{0};
  double step_size{0.0};          ///< accepted η (0 for the initial rollout)
  int backtracks{0};              ///< halvings before acceptance
  double trajectory_change{0.0};  ///< max_k ‖x_k − x̂_k‖∞ of the accepted step
  double time_s{0.0};             ///< wall time since the solve started
  /// max_i σ_i at this iterate (StationarityEvaluator); NaN if the solve ended before it
  /// was evaluated (a failure right after the step).
  double stationarity{0.0};
  /// The relative damping d of the LQ step taken from this iterate (IlqOptions::adaptive_damping).
  double damping{0.0};
};

/// Wall time of each phase of a solve, summed over its iterations (seconds).
struct PhaseTimes {
  double linearize_s{0.0};     ///< A_k, B_k of the dynamics (once for linear dynamics)
  double quadraticize_s{0.0};  ///< every player's Q, l, R, r, H
  double lq_solve_s{0.0};      ///< the coupled Riccati recursion
  double line_search_s{0.0};   ///< trial rollouts with their trust-region and admissibility tests
  double costs_s{0.0};         ///< the players' costs J_i of each accepted iterate

  PhaseTimes& operator+=(const PhaseTimes& other) {
    linearize_s += other.linearize_s;
    quadraticize_s += other.quadraticize_s;
    lq_solve_s += other.lq_solve_s;
    line_search_s += other.line_search_s;
    costs_s += other.costs_s;
    return *this;
  }
};

struct IlqResults {
  SolveStatus status{SolveStatus::kMaxIterations};
  std::string message;       ///< why the solve ended, in words
  int iterations{0};         ///< LQ steps taken
  int failed_iteration{-1};  ///< iteration at which a failure status arose
  /// Iterate returned in `trajectory`: the last one, except on kTimeLimit, kMaxIterations,
  /// kStalled and kLineSearchFailed, which return the iterate with the smallest max_i σ_i (the
  /// closest to stationarity; not under the trajectory-change test without a budget).
  int returned_iteration{0};
  /// Restarts from a saddle or a stall (IlqOptions::saddle_escapes); `iterations`, `log` and
  /// `returned_iteration` are the last run's (the stall's if no restart from it converged),
  /// `solve_time_s` and `phase_times` cover all.
  int saddle_escapes{0};
  double solve_time_s{0.0};
  PhaseTimes phase_times;
  /// The longest piece of work the budget's checks time (an iterate's evaluation, one LQ
  /// solve, a line-search trial with the record of the iterate it became), over the solve.
  double longest_piece_s{0.0};
  /// Final trajectory; with `feedback` it defines the equilibrium strategies
  /// u_k = û_k − P_k (x_k − x̂_k) about it (α = 0 at the returned point).
  Trajectory trajectory;
  std::vector<Matrix> feedback;  ///< P_k, nu × nx, k = 0 … K−1
  Vector player_costs;           ///< J_i of `trajectory`
  /// σ_i and ‖∇_{u_i} J_i‖₂ of `trajectory` per player (NaN if not evaluated).
  Vector stationarity;
  Vector gradient_norms;
  std::vector<IterationRecord> log;
  Matrix cost_log;  ///< N × log.size(): column p holds every J_i after iteration p
  Matrix stationarity_log;  ///< N × log.size(): σ_i after iteration p
  Matrix gradient_norm_log;  ///< N × log.size(): ‖∇_{u_i} J_i‖₂ after iteration p

  bool converged() const { return status == SolveStatus::kConverged; }
};

}  // namespace flinq
