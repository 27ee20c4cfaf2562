// SPDX-License-Identifier: BSD-3-Clause
// Feedback Nash equilibrium of a discrete-time LQ game by coupled Riccati recursion.
#pragma once

#include <vector>

#include <Eigen/Cholesky>

#include "flinq/core/trajectory.hpp"
#include "flinq/lq/column_pattern.hpp"
#include "flinq/lq/lq_game.hpp"

namespace flinq {

enum class LqSolveStatus {
  kSuccess,
  kSingular,   ///< the coupled matrix S_k is singular at some stage
  kNotFinite,  ///< a strategy or value entry is NaN or infinite
};

/// Quadratic value function V_i,k(δx) = ½δxᵀZδx + ζᵀδx of every player at every step.
struct LqValues {
  LqValues() = default;
  /// Zero values of every player at every stage k = 0 … horizon.
  LqValues(const GameDims& dims, int horizon);

  std::vector<std::vector<Matrix>> Z;  ///< Z[k][i], k = 0 … K
  std::vector<std::vector<Vector>> zeta;
};

namespace detail {
/// The settings and the report of one solve, for the compile-time-sized path
/// (src/lq/fixed_size_lq_solve.hpp).
struct LqRunOptions {
  bool check_convexity;
  double singular_tolerance;
};
struct LqRunReport {
  int failed_stage{-1};
  int nonconvex_player{-1}, nonconvex_stage{-1};
};
using FixedSizeLqRun = LqSolveStatus (*)(const LqGame&, FeedbackStrategy&, LqValues*,
                                         const LqRunOptions&, LqRunReport&);
}  // namespace detail

/// Solves the LQ game for feedback Nash strategies δu_k = −P_k δx_k − α_k
/// (Başar & Olsder, Dynamic Noncooperative Game Theory, Cor. 6.1, extended by the linear
/// terms r_ij and the cross terms H_ij). At each stage all players' first-order conditions
/// form one linear system S·[P α] = Y, S being generally asymmetric, solved by LU.
/// Each player's value update is written as Z_i ← Q_i + X + Xᵀ with
/// X = ½AᵀZ_iA + Pᵀ(½W_iP − G_i), W_i = BᵀZ_iB + diag_j R_ij, G_i = BᵀZ_iA + H_i, which
/// is FᵀZ_iF + Σ_j(P_jᵀR_ijP_j − P_jᵀH_ij − H_ijᵀP_j) exactly symmetric, and every product
/// with A or B visits only the entries inside the blocks the game's sparsity declares that
/// are nonzero at some stage (found once per solve, docs/PERFORMANCE.md). A few small sizes
/// (the point mass's) run the same recursion at compile-time sizes instead.
/// The workspace is sized at construction; Solve allocates nothing.
class LqGameSolver {
 public:
  LqGameSolver(const GameDims& dims, int horizon);

  /// Writes strategies (P, α per stage) and, if requested, value functions. Returns
  /// kSingular when a pivot of S_k falls below `singular_tolerance` times its largest entry
  /// (`failed_stage()` tells which k).
  LqSolveStatus Solve(const LqGame& game, FeedbackStrategy& strategy);
  LqSolveStatus Solve(const LqGame& game, FeedbackStrategy& strategy, LqValues& values);

  int failed_stage() const { return failed_stage_; }
  /// When set, Solve also tests each player's second-order condition: its own input Hessian
  /// R_ii + B_iᵀZ_iB_i must be positive definite at every stage, or the player's stage
  /// problem has no minimum (a saddle) and the strategies are not a feedback Nash equilibrium.
  bool check_convexity{false};
  /// After a solve with check_convexity: the first player and stage failing that test, or −1.
  int nonconvex_player() const { return nonconvex_player_; }
  int nonconvex_stage() const { return nonconvex_stage_; }
  /// Relative pivot size below which S_k counts as singular.
  double singular_tolerance{1e-12};

  /// Value storage sized for this solver's game, for the second Solve overload.
  LqValues MakeValues() const;

 private:
  LqSolveStatus Run(const LqGame& game, FeedbackStrategy& strategy, LqValues* values);
  /// The union over the game's stages of the nonzero entries inside the declared blocks,
  /// and which cost cross terms H_ij are nonzero at some stage.
  void FindPatterns(const LqGame& game);
  /// Fills ZB_i, W_i, G_i of every player and the system S·[P α] = Y of stage k.
  void BuildStageSystem(const LqGame& game, int k);
  /// Z_i, ζ_i one stage back, given the stage's strategies P_k, α_k; false if not all finite.
  bool UpdateValues(const LqGame& game, int k, const FeedbackStrategy& strategy);
  /// Records the first player whose own input Hessian in W_i is not positive definite.
  void CheckConvexity(int k);

  GameDims dims_;
  int horizon_;
  detail::FixedSizeLqRun fixed_size_run_{nullptr};  // set when dims_ is on the fixed list
  std::vector<Matrix> Z_, Z_next_;  // per player, nx × nx
  std::vector<Vector> zeta_, zeta_next_;
  std::vector<Matrix> ZB_;         // Z_i B, nx × nu
  std::vector<Matrix> Nt_;         // (Z_i A)ᵀ = AᵀZ_i, nx × nx
  std::vector<Matrix> W_;          // BᵀZ_iB + diag_j R_ij, nu × nu
  std::vector<Matrix> Gt_;         // (BᵀZ_iA + H_i)ᵀ, nx × nu
  ColumnPattern a_pattern_;        // A's nonzeros inside its declared blocks, over all stages
  ColumnPattern b_pattern_;        // B's nonzeros inside its declared rows, over all stages
  Vector a_values_, b_values_;     // the stage's entries of A and B in their patterns' order
  std::vector<char> cross_terms_;  // [i·N + j]: some stage's H_ij is nonzero
  Matrix S_, lu_;                  // S and its LU factors, nu × nu
  Matrix Xt_;                      // [P α]ᵀ, (nx+1) × nu; holds Yᵀ until solved
  Matrix Dt_;                      // (½W_iP − G_i)ᵀ, nx × nu
  Matrix ZA_;                      // Z_i A, nx × nx
  Matrix half_update_;             // Xᵀ of the class comment, nx × nx
  Vector v_;                       // ζ_i − Z_iBα, nx
  Vector input_tmp_;               // nu
  Eigen::VectorXi pivots_;
  std::vector<Matrix> own_hessian_;  // R_ii + B_iᵀZ_iB_i per player, for its Cholesky test
  std::vector<Eigen::LLT<Matrix>> own_hessian_llt_;
  int failed_stage_{-1};
  int nonconvex_player_{-1}, nonconvex_stage_{-1};
};

}  // namespace flinq
