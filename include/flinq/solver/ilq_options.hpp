// SPDX-License-Identifier: BSD-3-Clause
// Options of the iterative LQ game solver.
#pragma once

#include <limits>
#include <vector>

namespace flinq {

/// The ladder of relative Levenberg–Marquardt damping d (R_ii's diagonal + d·|diag R_ii|)
/// shared by singular steps and stalls: d = 0.1, 1, 10, … up to 1e6.
struct DampingLadder {
  static constexpr double kFirst = 0.1;
  static constexpr double kFactor = 10.0;
  static constexpr double kLast = 1e6;
  /// Rungs from kFirst to kLast.
  static constexpr int Rungs() {
    int rungs = 1;
    for (double d = kFirst; d * kFactor <= kLast * (1.0 + 1e-12); d *= kFactor) ++rungs;
    return rungs;
  }
  /// The rung'th d, rung ≥ 1.
  static double At(int rung) {
    double d = kFirst;
    for (int r = 1; r < rung; ++r) d *= kFactor;
    return d;
  }
};

/// The damping of overlong LQ steps (IlqOptions::damp_overlong_steps), Levenberg–Marquardt
/// style on the DampingLadder: one rung up after a step whose line search had to cut it for
/// leaving the trust region (or for an inadmissible or non-finite rollout) at least
/// kOverlongTrials times and whose iterate set no new best max_i σ_i; one rung down after a
/// step taken without backtracking; kept otherwise (docs/algorithm.md).
struct OverlongStepDamping {
  static constexpr int kOverlongTrials = 2;
  /// The damping after a step: `overlong` of its trials left the trust region, it took
  /// `backtracks` halvings in all, and `progress` says whether its iterate set a new best.
  static double Next(double damping, int overlong, int backtracks, bool progress);
};

/// What `converged` is checked against.
enum class ConvergenceTest {
  /// The step changed the trajectory by less than convergence_tolerance and every player's
  /// stationarity measure σ_i (StationarityEvaluator) is at most stationarity_tolerance.
  kStationarity,
  /// The paper's test alone: an un-backtracked step that changed the trajectory by less than
  /// convergence_tolerance. It can fire far from an equilibrium (docs/algorithm.md).
  kTrajectoryChange,
};

/// Line search and stopping rules. Defaults follow the reference executables (η0 = 0.75,
/// ε = 10, halving) except the convergence test and the globalization (docs/algorithm.md);
/// Paper() gives the paper's protocol.
struct IlqOptions {
  int max_iterations{500};
  ConvergenceTest convergence_test{ConvergenceTest::kStationarity};
  /// Bound on max_k ‖x_k − x̂_k‖∞ between consecutive iterates (m, m/s, rad).
  double convergence_tolerance{0.1};
  /// Bound on every σ_i under kStationarity: a relative first-order gain of J_i.
  double stationarity_tolerance{1e-4};
  double initial_step{0.75};  ///< η0 ∈ (0, 1]
  double step_decay{0.5};     ///< backtracking factor ∈ (0, 1)
  /// > 1: after an accepted un-backtracked step η the next iteration tries
  /// min(1, η·step_growth), after a backtracked one max(η0, the accepted η).
  /// 1: every iteration starts at η0 (the paper).
  double step_growth{2.0};
  /// > 0: a trial inside the trust region is accepted only if max_i σ_i there is below
  /// (1 − 1e-4·η) times the largest of the last 5 iterates' (a non-monotone test); after this
  /// many rejections (each halving η) the last trial is taken anyway. 0 accepts every trial
  /// inside the trust region (the paper).
  int stationarity_backtracks{4};
  /// kStalled when max_i σ_i has not fallen below stall_decrease × its best value of
  /// stall_window iterations earlier; 0 never stops early.
  int stall_window{60};
  double stall_decrease{0.5};
  /// The first this many stalls do not end the solve: each raises a persistent damping of
  /// every LQ step, R_ii's diagonal + d·|diag R_ii| with d = 0.1, 1, 10, …, and restarts the
  /// stall window. It shortens the players' responses, which breaks cycles between them; a
  /// damped convergence is then polished with undamped steps (docs/algorithm.md). 0: a stall
  /// ends the solve.
  int stall_damping{3};
  /// Under kStationarity, a solve that stops at a saddle (kSaddlePoint) is restarted up to
  /// this many times from the unilateral deviations the certificate finds there (the player
  /// the second-order test flags first, then by gain; each with convexified, then plain
  /// steps): a proof that the point is no equilibrium, and a start past it
  /// (docs/algorithm.md, "Escaping a saddle"). A first run that ends kStalled is certified and
  /// restarted the same way (no player flagged); if no restart converges to a point the
  /// certificate passes, the stall is returned as it was (docs/algorithm.md, "Escaping a
  /// stall"). 0: a saddle or a stall ends it.
  int saddle_escapes{4};
  static constexpr int kMaxSaddleEscapes = 10;
  static constexpr int kMaxStallDamping = DampingLadder::Rungs();
  int max_backtracks{30};     ///< η0·0.5^30 ≈ 1e-9: past that the step is no step
  double trust_region{10.0};  ///< ε: trial accepted iff ‖x_k − x̂_k‖∞ < ε ∀k
  /// State dims the trust region measures; empty means all.
  std::vector<int> trust_region_dims;
  /// Measure the trust region with the problem's GameProblem::state_distance instead of the
  /// difference of the solver's states: the flat game's measures the nonlinear state
  /// x = λ(ξ), headings modulo 2π, as the reference code did; the paper, and the default,
  /// measure ξ. Problems without a distance measure their states either way.
  bool trust_region_in_nonlinear_state{false};
  /// Added to the diagonal of each R_ii in the LQ step (a fixed Levenberg–Marquardt damping)
  /// until the solve first converges, then dropped (polishing); the stationarity and
  /// second-order tests see the undamped game.
  double control_regularization{0.0};
  /// A singular or non-finite LQ step is retried with R_ii's diagonal raised by d·|diag R_ii|,
  /// d = 0.1, 1, 10, … up to 1e6 (Levenberg–Marquardt); d then falls tenfold per iteration.
  /// Off: such a step ends the solve.
  bool adaptive_damping{true};
  /// An LQ step in which some player's own input Hessian R_ii + B_iᵀZ_iB_i is not positive
  /// definite at some stage (its stage problem has no minimum: the LQ "equilibrium" is a
  /// saddle strategy, often with huge gains) is retried up the same ladder until every
  /// player's stage problem is convex; d then falls tenfold per iteration. Not while
  /// polishing, whose steps are undamped, nor after the first stall, which hands over to plain
  /// steps (docs/algorithm.md). Off (the default, for now): such steps are taken.
  bool convexify_steps{false};
  /// Damp the LQ steps after overlong ones that made no progress: relative damping of R_ii
  /// (as for singular steps) raised a rung of DampingLadder whenever the line search cut a
  /// step at least twice for leaving the trust region and its iterate set no new best
  /// max_i σ_i, lowered a rung after every un-backtracked step (OverlongStepDamping). The
  /// local LQ model is then too poor for its full step; damping shortens the step toward a
  /// gradient step as iLQR's Levenberg–Marquardt schedule does. Off: such steps are taken.
  bool damp_overlong_steps{true};
  /// Wall-clock budget (on IlqSolver's clock): the solve stops with kTimeLimit before any
  /// piece of work that, as long as the longest of its kind so far in the solve, would end past
  /// it. The pieces: evaluating an iterate (its LQ game and σ_i), one LQ solve (each rung of the
  /// damping ladder, and the second-order test's), one line-search trial with the record of the
  /// iterate it may become (its costs and the iteration callback). An overrun is what one piece
  /// takes beyond the longest of its kind before it (docs/mpc.md, "The budget").
  double max_time_s{std::numeric_limits<double>::infinity()};

  /// Switches to the paper's protocol: fixed η0, the trajectory-change test, no stall
  /// detection (every other option kept).
  IlqOptions& UsePaperProtocol();
  /// The defaults under the paper's protocol.
  static IlqOptions Paper() { return IlqOptions{}.UsePaperProtocol(); }

  /// Throws InvalidArgument naming the offending option; nx bounds trust_region_dims.
  void Validate(int nx) const;
};

/// "stationarity" or "trajectory_change".
const char* ToString(ConvergenceTest test);

}  // namespace flinq
