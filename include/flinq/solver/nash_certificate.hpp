// SPDX-License-Identifier: BSD-3-Clause
// An a-posteriori check of a feedback Nash solution: each player's best unilateral deviation.
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <chrono>
#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "flinq/core/trajectory.hpp"
#include "flinq/costs/player_cost_model.hpp"
#include "flinq/models/discrete_dynamics.hpp"
#include "flinq/solver/game_problem.hpp"
#include "flinq/solver/ilq_results.hpp"

namespace flinq {

/// Stopping rules of each player's best-response iterative LQR and the pass threshold.
struct CertificateOptions {
  /// iLQR iterations per player; 0 only evaluates J_i and the gradient residual.
  int max_iterations{100};
  /// A best response is converged when the decrease a Newton step of its local quadratic
  /// model predicts, ½Σ_k q_uᵀ Q_uu⁻¹ q_u, is at most tolerance·max(|J_i|, ε); or when no step
  /// realizes a predicted decrease too small to move the verdict (J_i's rounding).
  double tolerance{1e-10};
  /// A player certifies when its relative Nash gap is at most this.
  double relative_gap_threshold{1e-3};
  double armijo_fraction{1e-4};  ///< c of the Armijo test J(α) ≤ J(0) + c·α·J'(0), in (0, ½)
  int max_backtracks{40};        ///< step halvings per line search before raising damping
  /// Damping μ added to the input Hessian when it is not positive definite or a line search
  /// fails: the first nonzero value, the growth factor, and the value past which to give up.
  double min_damping{1e-6};
  double damping_growth{10.0};
  double max_damping{1e12};
  /// Wall-clock budget of one Certify over all players, checked at every iteration and
  /// backtrack; a player whose best response is cut short by it is kInconclusive. None by
  /// default, so that verdicts do not depend on the machine's load: the counts above bound
  /// the work (max_iterations × the damping levels × (max_backtracks + 1) rollouts at most).
  double max_time_s{std::numeric_limits<double>::infinity()};

  /// Throws InvalidArgument naming the offending option.
  void Validate() const;
};

enum class BestResponseStatus {
  kConverged,         ///< stationary to `tolerance` with a positive-definite model: a local minimum
  /// Stationary, but the undamped model's input Hessian is not positive definite at some
  /// step and no step along its negative curvature lowered J_i: not shown to be a minimum.
  kIndefinite,
  kMaxIterations,     ///< still improving when max_iterations ran out
  kLineSearchFailed,  ///< no descent step even at max_damping
  kNumericalFailure,  ///< a non-finite cost or gradient along the way
  /// max_time_s ran out first: the gap found so far is a lower bound, nothing more.
  kInconclusive,
};

/// Snake-case name, e.g. "max_iterations".
const char* ToString(BestResponseStatus status);

/// The verdict on the whole profile.
enum class CertificateStatus {
  kCertified,  ///< every player certified
  /// Some player is not certified for a reason other than the time budget, or found a gap
  /// above the threshold before the budget ran out (a proof: that deviation pays).
  kNotCertified,
  /// Not certified only because the budget ran out before a verdict was reached.
  kInconclusive,
};

/// "certified", "not_certified" or "inconclusive".
const char* ToString(CertificateStatus status);

/// Player i's deviation problem with every other player's feedback strategy held fixed.
struct PlayerCertificate {
  double cost{0.0};                ///< J_i of the solution
  double best_response_cost{0.0};  ///< J_i after player i's best deviation
  double nash_gap{0.0};            ///< cost − best_response_cost ≥ 0
  double relative_nash_gap{0.0};   ///< nash_gap / max(|cost|, ε)
  /// ‖∇ J_i‖₂ with respect to player i's inputs u_i,0 … u_i,K−1 at the solution, through the
  /// closed-loop dynamics of the others' strategies (0 at a stationary point).
  double residual{0.0};
  Matrix gradient;  ///< that gradient, k_i × K
  int iterations{0};
  BestResponseStatus status{BestResponseStatus::kMaxIterations};
  std::string message;
  Trajectory best_response;  ///< joint (x, u) when player i deviates and the others respond
  bool certified{false};     ///< converged, finite, and relative_nash_gap ≤ the threshold
};

struct CertificateResults {
  std::vector<PlayerCertificate> players;
  CertificateStatus status{CertificateStatus::kNotCertified};
  bool certified{false};  ///< status == kCertified
  double max_relative_gap{0.0};
  double relative_gap_threshold{0.0};  ///< the options' threshold the players were held to
  double time_budget_s{0.0};           ///< the options' max_time_s
  double time_s{0.0};
};

/// What a progress callback sees: after each accepted best-response step of a player, and
/// once when that player's best response ends (`finished`).
struct CertificateProgress {
  int player{0};
  int num_players{0};
  int iterations{0};               ///< of this player's best response so far
  double cost{0.0};                ///< J_i of the solution
  double best_response_cost{0.0};  ///< J_i of the current best deviation
  double elapsed_s{0.0};           ///< since Certify started
  bool finished{false};
};

/// Buffers of one certification; sized once per problem.
struct CertificateWorkspace {
  explicit CertificateWorkspace(const GameProblem& problem);

  GameData problem_data;           // the problem's scratch (rollout, costs, derivatives)
  std::vector<Matrix> A, B;        // Jacobians of Φ per step
  std::vector<Matrix> closed_loop_A;                 // A − Σ_{j≠i} B_j P_j per step
  std::vector<StageQuadratic> stage;                 // player i's cost quadratic per step
  Matrix terminal_Q;
  Vector terminal_l;
  std::vector<Matrix> gain;   // iLQR feedback K_k, k_i × nx
  Matrix feedforward;         // iLQR d_k, k_i × K
  Trajectory nominal, trial;  // best-response iterate and line-search trial
  // Backward-pass scratch, sized once per player so that no stage allocates.
  Matrix V, V_transpose, Qxx, Qux, Quu, VA, VB, QuuG, RP;
  Vector v, qx, qu, adjoint, next_adjoint, dx;
  Eigen::LLT<Matrix> llt;
  int indefinite_stage{-1};  // the step whose input Hessian the last pass found indefinite
  Eigen::SelfAdjointEigenSolver<Matrix> eigen;  // of that Hessian, for its negative curvature
};

/// Tests the feedback-Nash condition of a strategy profile u_k = û_k − P_k (x_k − x̂_k): for
/// each player i the others keep their strategies, and an iterative LQR on the resulting
/// closed-loop single-player problem (its own backward pass, Armijo line search on the true
/// J_i, so every accepted step lowers it) searches for a cheaper deviation from the solution.
/// The gap it finds is local: iLQR reaches a local optimum.
class NashCertifier {
 public:
  /// Validates problem and options (throws InvalidArgument).
  NashCertifier(std::shared_ptr<const GameProblem> problem, CertificateOptions options);

  /// Certifies the trajectory (x̂, û) with the gains P_k, for the game posed from x̂_0 (the
  /// costs started there, as IlqSolver::Solve starts them). Throws InvalidArgument on wrong
  /// shapes, non-finite entries, or a trajectory that is not the rollout of its controls
  /// from its own initial state x̂_0.
  const CertificateResults& Certify(const Trajectory& solution,
                                    const std::vector<Matrix>& feedback);
  const CertificateResults& Certify(const IlqResults& results) {
    return Certify(results.trajectory, results.feedback);
  }

  /// Called from inside Certify (see CertificateProgress); it must not throw. Unset: none.
  using ProgressCallback = std::function<void(const CertificateProgress&)>;
  void SetProgressCallback(ProgressCallback callback) { progress_ = std::move(callback); }

  /// d²/ds² J_i(u_i + s·direction) at s = 0, the others on the strategies (`solution`,
  /// `feedback`), `direction` k_i × K: by the best response's model, Gauss–Newton
  /// (`exact` false: the cost models' Hessians, no second derivatives of the dynamics) or
  /// UseExactCurvature's. Throws InvalidArgument as Certify, or on a direction of wrong shape.
  double ModelCurvature(int player, const Trajectory& solution, const std::vector<Matrix>& feedback,
                        const Matrix& direction, bool exact);

  const GameProblem& problem() const { return *problem_; }
  const CertificateOptions& options() const { return options_; }

 private:
  void Validate(const Trajectory& solution, const std::vector<Matrix>& feedback);
  PlayerCertificate BestResponse(int player);
  /// Sizes the player-dependent scratch (k_i rows) before its best response.
  void SizeWorkspaceFor(int player);
  bool OutOfTime() const;
  void Report(int player, const PlayerCertificate& current, double cost, bool finished) const;
  /// Rolls out player i's inputs ū_i − K(x − x̄) − step·d about `nominal` (no K, d when
  /// `step` < 0) with the others on their strategies, into `out`; false if not finite.
  bool Rollout(int player, const Trajectory& nominal, double step, Trajectory& out);
  /// Linearizes and quadraticizes along `nominal`, with the others' gains folded in.
  void BuildClosedLoopModel(int player, const Trajectory& nominal);
  /// Exact ∇_{u_i} J_i of the model just built, by the adjoint recursion.
  void Gradient(int player, Matrix& gradient);
  enum class PassResult { kOk, kNotPositiveDefinite, kNotFinite };
  /// Riccati recursion of the model with damping μ on the input Hessian; writes the exact
  /// derivative of J_i along the line search's step at step size 0.
  PassResult BackwardPass(int player, double damping, double& slope);
  /// At a stationary point whose undamped input Hessian is indefinite at some step k: tries
  /// ±s·v at step k (v of its smallest eigenvalue; the undamped iLQR feedback after k),
  /// halving s, and keeps in ws.trial the first deviation that lowers J_i below `cost`.
  bool EscapeAlongNegativeCurvature(int player, double cost, double& trial_cost);
  /// Replaces the input and state Hessians of the model built along `nominal` (stages and
  /// terminal) by those of J_i itself: each stage's of ℓ_i + p_{k+1}ᵀΦ, p the model's adjoint
  /// (the DDP second-order terms), by central differences of its exact gradient in
  /// (x_k, u_i,k) with the others on their strategies. 2(n_x + k_i) gradients per stage.
  void UseExactCurvature(int player, const Trajectory& nominal);

  std::shared_ptr<const GameProblem> problem_;
  CertificateOptions options_;
  CertificateWorkspace workspace_;
  Trajectory solution_;
  std::vector<Matrix> feedback_;
  CertificateResults results_;
  ProgressCallback progress_;
  std::chrono::steady_clock::time_point start_, deadline_;
};

}  // namespace flinq
