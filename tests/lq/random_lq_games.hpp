// SPDX-License-Identifier: BSD-3-Clause
// Seeded random LQ games for the LQ solver tests.
#pragma once

#include <cmath>
#include <random>
#include <vector>

#include "flinq/lq/lq_game.hpp"
#include "support/random.hpp"

namespace flinq::testing {

inline Matrix RandomPsd(std::mt19937& rng, int n, double min_eig) {
  const Matrix M = UniformMatrix(rng, n, n, -1.0, 1.0);
  return M * M.transpose() + min_eig * Matrix::Identity(n, n);
}

/// A game with random stage data: stable-ish A, random B, PSD Q_i, PD R_ii, linear terms;
/// cross terms H_ij and the costs of other players' inputs on request.
inline LqGame RandomGame(std::mt19937& rng, const GameDims& dims, int horizon, bool cross_terms,
                         bool other_input_costs) {
  LqGame game(dims, horizon);
  const int nx = dims.nx(), n = dims.num_players();
  for (LqStage& stage : game.stages) {
    stage.A = Matrix::Identity(nx, nx) + UniformMatrix(rng, nx, nx, -0.1, 0.1);
    stage.B = UniformMatrix(rng, nx, dims.nu(), -0.5, 0.5);
    for (int i = 0; i < n; ++i) {
      StageQuadratic& c = stage.costs[i];
      c.Q = RandomPsd(rng, nx, 0.1);
      c.l = UniformVector(rng, nx, -1.0, 1.0);
      for (int j = 0; j < n; ++j) {
        if (j != i && !other_input_costs) continue;
        const int mj = dims.input_dim(j);
        c.R[j] = RandomPsd(rng, mj, j == i ? 0.5 : 0.05);
        c.r[j] = UniformVector(rng, mj, -1.0, 1.0);
        if (cross_terms) c.H[j] = UniformMatrix(rng, mj, nx, -0.1, 0.1);
      }
    }
  }
  for (int i = 0; i < n; ++i) {
    game.terminal[i].Q = RandomPsd(rng, nx, 0.1);
    game.terminal[i].l = UniformVector(rng, nx, -1.0, 1.0);
    for (int j = 0; j < n; ++j) game.reads_input[i][j] = other_input_costs || j == i;
  }
  return game;
}

/// 3–6 players of 1–4 states and 1–3 inputs, every stage drawn anew, cross terms H_ij on
/// every read pair, and each player reading each other player's input with probability ½
/// (R_ij indefinite for some). With `separate_dynamics` the players' states evolve under
/// their own inputs only and the game declares that sparsity.
inline LqGame RandomMixedGame(std::mt19937& rng, bool separate_dynamics) {
  std::uniform_int_distribution<int> players(3, 6), states(1, 4), inputs(1, 3), steps(8, 20);
  const int n = players(rng);
  std::vector<int> state_dims(n), input_dims(n);
  for (int i = 0; i < n; ++i) {
    state_dims[i] = states(rng);
    input_dims[i] = inputs(rng);
  }
  const GameDims dims(state_dims, input_dims);
  LqGame game(dims, steps(rng));
  const int nx = dims.nx(), nu = dims.nu();
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) game.reads_input[i][j] = i == j || UniformScalar(rng, 0, 1) < 0.5;
  }
  const double a_scale = 0.5 / std::sqrt(nx), b_scale = 1.0 / std::sqrt(nx);
  for (LqStage& stage : game.stages) {
    stage.A = Matrix::Identity(nx, nx) + UniformMatrix(rng, nx, nx, -a_scale, a_scale);
    stage.B = UniformMatrix(rng, nx, nu, -b_scale, b_scale);
    for (int i = 0; i < n; ++i) {
      StageQuadratic& c = stage.costs[i];
      c.Q = RandomPsd(rng, nx, 0.1) / nx;
      c.l = UniformVector(rng, nx, -1.0, 1.0);
      for (int j = 0; j < n; ++j) {
        if (!game.reads_input[i][j]) continue;
        const int mj = dims.input_dim(j);
        c.R[j] = j == i ? RandomPsd(rng, mj, 0.5)
                        : RandomPsd(rng, mj, 0.0) / mj - 0.05 * Matrix::Identity(mj, mj);
        c.r[j] = UniformVector(rng, mj, -1.0, 1.0);
        c.H[j] = UniformMatrix(rng, mj, nx, -0.2, 0.2);
      }
    }
  }
  for (int i = 0; i < n; ++i) {
    game.terminal[i].Q = RandomPsd(rng, nx, 0.1) / nx;
    game.terminal[i].l = UniformVector(rng, nx, -1.0, 1.0);
  }
  if (separate_dynamics) {
    for (LqStage& stage : game.stages) {
      for (int i = 0; i < n; ++i) {
        for (int j = 0; j < n; ++j) {
          if (i == j) continue;
          const int oi = dims.state_offset(i), ni = dims.state_dim(i);
          stage.A.block(oi, dims.state_offset(j), ni, dims.state_dim(j)).setZero();
          stage.B.block(oi, dims.input_offset(j), ni, dims.input_dim(j)).setZero();
        }
      }
    }
    game.sparsity = JacobianSparsity::PerPlayer(dims);
  }
  return game;
}

}  // namespace flinq::testing
