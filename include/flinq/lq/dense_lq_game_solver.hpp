// SPDX-License-Identifier: BSD-3-Clause
// The feedback Nash recursion of an LQ game written as in docs/notation.md: dense matrices,
// the closed loop F, β, no sparsity and no kernels. The readable statement of what
// LqGameSolver computes fast, and the test oracle it is checked against.
#pragma once

#include <Eigen/LU>
#include <vector>

#include "flinq/core/trajectory.hpp"
#include "flinq/lq/lq_game.hpp"
#include "flinq/lq/lq_game_solver.hpp"

namespace flinq {

/// Same interface and results as LqGameSolver (strategies δu_k = −P_k δx_k − α_k, optional
/// values, kSingular / kNotFinite with failed_stage()), by the textbook recursion: per stage,
/// with Z_i, ζ_i the values of step k+1,
///   S [P; α] = Y, block row i: (R_ii + B_iᵀZ_iB_i) P_i + B_iᵀZ_i Σ_{j≠i} B_j P_j = B_iᵀZ_iA + H_ii
///                              and the same with α_j, B_iᵀζ_i + r_ii on the right;
///   F = A − Σ_j B_j P_j,  β = −Σ_j B_j α_j;
///   Z_i ← Q_i + Σ_j (P_jᵀR_ijP_j − P_jᵀH_ij − H_ijᵀP_j) + FᵀZ_iF,
///   ζ_i ← l_i + Σ_j (P_jᵀ(R_ijα_j − r_ij) − H_ijᵀα_j) + Fᵀ(ζ_i + Z_iβ),
/// the sums over the j that player i's cost reads. A and B are used whole: the game's sparsity
/// is validated, not exploited. Buffers are sized at construction.
class DenseLqGameSolver {
 public:
  DenseLqGameSolver(const GameDims& dims, int horizon);

  LqSolveStatus Solve(const LqGame& game, FeedbackStrategy& strategy);
  LqSolveStatus Solve(const LqGame& game, FeedbackStrategy& strategy, LqValues& values);

  int failed_stage() const { return failed_stage_; }
  /// Relative pivot size below which S_k counts as singular (as LqGameSolver's).
  double singular_tolerance{1e-12};

  LqValues MakeValues() const;

 private:
  LqSolveStatus Run(const LqGame& game, FeedbackStrategy& strategy, LqValues* values);

  GameDims dims_;
  int horizon_;
  std::vector<Matrix> Z_, Z_next_;  // per player, nx × nx
  std::vector<Vector> zeta_, zeta_next_;
  Matrix S_;  // nu × nu
  Matrix Y_;  // nu × (nx + 1): [B_iᵀZ_iA + H_ii, B_iᵀζ_i + r_ii] per row block
  Matrix X_;  // [P α], the solution of S X = Y
  Eigen::PartialPivLU<Matrix> lu_;  // of S
  Matrix F_;                        // closed loop A − BP, nx × nx
  Vector beta_;                     // −Bα, nx
  Matrix ZA_, ZB_, ZF_;             // Z_iA, Z_iB, Z_iF
  Matrix RP_;                       // R_ijP_j in rows j, nu × nx
  Vector v_;                        // ζ_i + Z_iβ, nx
  Vector w_;                        // R_ijα_j − r_ij in rows j, nu
  int failed_stage_{-1};
};

}  // namespace flinq
