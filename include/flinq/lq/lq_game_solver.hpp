// SPDX-License-Identifier: BSD-3-Clause
// Feedback Nash equilibrium of a discrete-time LQ game by coupled Riccati recursion.
#pragma once

#include <Eigen/LU>
#include <vector>

#include "flinq/core/trajectory.hpp"
#include "flinq/lq/lq_game.hpp"

namespace flinq {

enum class LqSolveStatus {
  kSuccess,
  kSingular,   ///< the coupled matrix S_k is singular at some stage
  kNotFinite,  ///< a strategy or value entry is NaN or infinite
};

/// Quadratic value function V_i,k(δx) = ½δxᵀZδx + ζᵀδx of every player at every step.
struct LqValues {
  std::vector<std::vector<Matrix>> Z;  ///< Z[k][i], k = 0 … K
  std::vector<std::vector<Vector>> zeta;
};

/// Solves the LQ game for feedback Nash strategies δu_k = −P_k δx_k − α_k
/// (Başar & Olsder, Dynamic Noncooperative Game Theory, Cor. 6.1, extended by the linear
/// terms r_ij and the cross terms H_ij). At each stage all players' first-order conditions
/// form one linear system S·[P α] = Y, S being generally asymmetric, solved by LU.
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
  /// Relative pivot size below which S_k counts as singular.
  double singular_tolerance{1e-12};

  /// Value storage sized for this solver's game, for the second Solve overload.
  LqValues MakeValues() const;

 private:
  LqSolveStatus Run(const LqGame& game, FeedbackStrategy& strategy, LqValues* values);

  GameDims dims_;
  int horizon_;
  std::vector<Matrix> Z_, Z_next_;  // per player
  std::vector<Vector> zeta_, zeta_next_;
  Matrix S_, Y_, X_;  // nu × nu, nu × (nx+1), nu × (nx+1)
  Matrix F_;          // A − B P
  Vector beta_;       // −B α
  Matrix ZB_;         // Z_i B, nx × nu
  Matrix ZF_;         // Z_i F, nx × nx
  Vector tmp_x_;
  Matrix tmp_ux_;  // k_j × nx
  Vector tmp_u_;
  Eigen::PartialPivLU<Matrix> lu_;
  int failed_stage_{-1};
};

}  // namespace flinq
