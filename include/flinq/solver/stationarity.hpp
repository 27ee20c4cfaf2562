// SPDX-License-Identifier: BSD-3-Clause
// The first-order Nash residual of an iterate, read off the LQ game built at it.
#pragma once

#include <vector>

#include "flinq/core/types.hpp"
#include "flinq/lq/lq_game.hpp"

namespace flinq {

/// For each player i, g_i = ∇_{u_i} J_i along the horizon when the others keep their feedback
/// strategies δu_j = −P_j δx (the residual NashCertifier reports), by the adjoint recursion
///   λ_K = l_i^K,   g_{i,k} = r_ii + B_iᵀ λ_{k+1},
///   λ_k = l_i − Σ_{j≠i} P_jᵀ (r_ij + B_jᵀ λ_{k+1}) + Aᵀ λ_{k+1},
/// on the LQ game's A, B, l, r (which are exact first derivatives at the iterate).
/// The scale-free stationarity measure is σ_i = ½ Σ_k g_{i,k}ᵀ R_ii,k⁻¹ g_{i,k} / max(|J_i|, ε):
/// the relative decrease of J_i that a Newton step on player i's stage-wise input curvature
/// predicts. ε (machine epsilon) keeps a player whose cost is at rounding level, with nothing
/// left to gain, from counting as non-stationary: for a quadratic with its minimum at 0 the
/// ratio to |J_i| alone is 1 however close to the minimum (the certifier's stopping test uses
/// the same floor). When player i's cost-to-go is convex, its true input Hessian is
/// R_ii + B_iᵀ V B_i ⪰ R_ii, so σ_i bounds the relative gain of the local quadratic model from
/// above.
/// The recursion runs for up to four players at once, one per lane of a 4-vector (A, B and
/// the feedback are read once for them), and reads only the blocks of A and B that the game's
/// sparsity declares. Sized once; Evaluate allocates nothing.
class StationarityEvaluator {
 public:
  explicit StationarityEvaluator(const GameDims& dims);

  /// `feedback` holds the strategy that produced the iterate the game was built at; `costs`
  /// its J_i. Writes ‖g_i‖₂ and σ_i per player.
  void Evaluate(const LqGame& game, const std::vector<Matrix>& feedback, const VectorCRef& costs,
                VectorRef gradient_norms, VectorRef measures);

 private:
  static constexpr int kLanes = 4;
  using Lanes = Eigen::Matrix<double, kLanes, Eigen::Dynamic>;
  // Players first, ..., first + count − 1 (count ≤ kLanes), one per lane.
  void EvaluateLanes(const LqGame& game, const std::vector<Matrix>& feedback, int first, int count,
                     double* squared_norms, double* newton);

  GameDims dims_;
  Lanes adjoint_, next_adjoint_;   // kLanes × nx: λ_{k+1} and λ_k, one row per player
  Lanes input_adjoint_, weights_;  // kLanes × nu: Bᵀλ_{k+1}, and what multiplies P_jᵀ
  Vector g_;                       // g_{i,k}, then L⁻¹g (max input dimension)
  Vector factor_;                  // R_ii's Cholesky factor, column-major (max input dim²)
};

}  // namespace flinq
