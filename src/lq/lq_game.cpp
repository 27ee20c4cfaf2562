// SPDX-License-Identifier: BSD-3-Clause
#include "flinq/lq/lq_game.hpp"

#include "flinq/core/check.hpp"

namespace flinq {

LqGame::LqGame(const GameDims& game_dims, int horizon)
    : dims(game_dims), sparsity(JacobianSparsity::Dense(game_dims)) {
  FLINQ_THROW_UNLESS(horizon >= 1, "horizon must be at least 1 step, got " << horizon);
  const int n = dims.num_players();
  stages.resize(horizon);
  for (LqStage& stage : stages) {
    stage.A = Matrix::Zero(dims.nx(), dims.nx());
    stage.B = Matrix::Zero(dims.nx(), dims.nu());
    stage.costs.assign(n, StageQuadratic(dims));
  }
  terminal.assign(n, LqTerminal{Matrix::Zero(dims.nx(), dims.nx()), Vector::Zero(dims.nx())});
  reads_input.assign(n, std::vector<char>(n, 0));
  for (int i = 0; i < n; ++i) reads_input[i][i] = 1;
}

}  // namespace flinq
