// SPDX-License-Identifier: BSD-3-Clause
// A finite-horizon discrete-time LQ game as plain data.
#pragma once

#include <vector>

#include "flinq/core/game_dims.hpp"
#include "flinq/core/jacobian_sparsity.hpp"
#include "flinq/costs/player_cost_model.hpp"

namespace flinq {

/// One stage k: δx_{k+1} = A δx_k + B δu_k with B = [B_1 … B_N], and each player's stage
/// quadratic (StageQuadratic: Q_i, l_i, R_ij, r_ij, H_ij).
struct LqStage {
  Matrix A;  ///< nx × nx
  Matrix B;  ///< nx × nu
  std::vector<StageQuadratic> costs;
};

/// Player i's terminal cost ½δxᵀQδx + lᵀδx at step K.
struct LqTerminal {
  Matrix Q;
  Vector l;
};

/// The LQ game of K stages. `reads_input[i][j]` says whether player i's cost depends on
/// u_j; the solver skips the R_ij, r_ij, H_ij of pairs that do not, and the blocks of every
/// stage's A and B that `sparsity` declares zero.
struct LqGame {
  GameDims dims;
  std::vector<LqStage> stages;
  std::vector<LqTerminal> terminal;
  std::vector<std::vector<char>> reads_input;
  JacobianSparsity sparsity;

  LqGame() = default;
  /// Zero-initialized game with dense A and B; player i reads only its own input.
  LqGame(const GameDims& dims, int horizon);
  int horizon() const { return static_cast<int>(stages.size()); }
};

}  // namespace flinq
