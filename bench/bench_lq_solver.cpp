// SPDX-License-Identifier: BSD-3-Clause
// The feedback-Nash LQ solve alone, for the reference's point mass and the paper's game sizes.
#include <benchmark/benchmark.h>

#include <cmath>

#include "flinq/lq/dense_lq_game_solver.hpp"
#include "flinq/lq/lq_game_solver.hpp"

namespace flinq {
namespace {

/// A well-posed LQ game with the given per-player sizes, every stage coupled through the
/// costs. Players that own states get separate dynamics (A block diagonal, B_j in their own
/// rows, as JointDynamics declares); a player without states drives the shared state.
LqGame SyntheticGame(const GameDims& dims, int horizon) {
  LqGame game(dims, horizon);
  bool per_player = true;
  for (int j = 0; j < dims.num_players(); ++j) per_player &= dims.state_dim(j) > 0;
  if (per_player) game.sparsity = JacobianSparsity::PerPlayer(dims);
  const int nx = dims.nx();
  for (LqStage& stage : game.stages) {
    stage.A = Matrix::Identity(nx, nx);
    for (int r = 0; r + 1 < nx; ++r) {
      bool crosses = false;  // a superdiagonal entry linking two players' blocks
      for (int j = 1; per_player && j < dims.num_players(); ++j) {
        crosses |= r + 1 == dims.state_offset(j);
      }
      if (!crosses) stage.A(r, r + 1) = 0.1;
    }
    for (int j = 0; j < dims.num_players(); ++j) {
      for (int c = 0; c < dims.input_dim(j); ++c) {
        const int row = per_player ? dims.state_offset(j) + c % dims.state_dim(j)
                                   : (dims.state_offset(j) + c) % nx;
        stage.B(row, dims.input_offset(j) + c) = 0.1;
      }
    }
    for (int i = 0; i < dims.num_players(); ++i) {
      stage.costs[i].Q.setIdentity();
      stage.costs[i].Q.array() += 0.01;  // couples every pair of players
      stage.costs[i].R[i].setIdentity();
    }
  }
  for (LqTerminal& terminal : game.terminal) terminal.Q.setIdentity();
  return game;
}

/// The flat game's structure: each player's flat state is two integrator chains of its
/// relative degree (interleaved as FlatJointDynamics orders them), discretized exactly with
/// dt = 0.1, so that A has the chains' upper triangles and B_j's column per axis the chain's
/// r nonzeros; costs as SyntheticGame's.
LqGame IntegratorChainGame(const GameDims& dims, const std::vector<int>& relative_degree,
                           int horizon) {
  LqGame game = SyntheticGame(dims, horizon);
  const double dt = 0.1;
  const auto factorial = [](int n) { return std::tgamma(n + 1.0); };
  for (LqStage& stage : game.stages) {
    stage.A.setZero();
    stage.B.setZero();
    for (int i = 0; i < dims.num_players(); ++i) {
      const int r = relative_degree[i], o = dims.state_offset(i), c0 = dims.input_offset(i);
      for (int axis = 0; axis < 2; ++axis) {
        for (int row = 0; row < r; ++row) {
          for (int col = row; col < r; ++col) {
            stage.A(o + 2 * row + axis, o + 2 * col + axis) =
                std::pow(dt, col - row) / factorial(col - row);
          }
          stage.B(o + 2 * row + axis, c0 + axis) = std::pow(dt, r - row) / factorial(r - row);
        }
      }
    }
  }
  return game;
}

template <class Solver>
void SolveGame(benchmark::State& state, const LqGame& game) {
  const GameDims& dims = game.dims;
  const int horizon = game.horizon();
  Solver solver(dims, horizon);
  FeedbackStrategy strategy(dims.nx(), dims.nu(), horizon);
  for (auto _ : state) {
    benchmark::DoNotOptimize(solver.Solve(game, strategy));
    benchmark::ClobberMemory();
  }
}

void Solve(benchmark::State& state, const GameDims& dims) {
  SolveGame<LqGameSolver>(state, SyntheticGame(dims, static_cast<int>(state.range(0))));
}

// The reference's unit test: a 2-state point mass shared by two players with one input each.
void BM_LqSolve_PointMass2Players(benchmark::State& state) {
  Solve(state, GameDims({2, 0}, {1, 1}));
}
BENCHMARK(BM_LqSolve_PointMass2Players)->Arg(100)->Unit(benchmark::kMicrosecond);

// The intersection's sizes: two cars (6 states) and a pedestrian (4), two inputs each.
void BM_LqSolve_IntersectionDims(benchmark::State& state) {
  Solve(state, GameDims({6, 6, 4}, {2, 2, 2}));
}
BENCHMARK(BM_LqSolve_IntersectionDims)->Arg(50)->Arg(100)->Arg(200)->Unit(benchmark::kMicrosecond);

// The roundabout's sizes: four cars.
void BM_LqSolve_RoundaboutDims(benchmark::State& state) {
  Solve(state, GameDims({6, 6, 6, 6}, {2, 2, 2, 2}));
}
BENCHMARK(BM_LqSolve_RoundaboutDims)->Arg(100)->Unit(benchmark::kMicrosecond);

// The flat intersection's structure (two cars of relative degree 3, a pedestrian of 2).
const GameDims kIntersectionDims({6, 6, 4}, {2, 2, 2});
void BM_LqSolve_FlatIntersection(benchmark::State& state) {
  SolveGame<LqGameSolver>(
      state, IntegratorChainGame(kIntersectionDims, {3, 3, 2}, static_cast<int>(state.range(0))));
}
BENCHMARK(BM_LqSolve_FlatIntersection)->Arg(100)->Unit(benchmark::kMicrosecond);

// The textbook dense solver on the same games, so that the fast solver's gain is a ratio
// measured in the same run, independent of the machine's load.
void BM_DenseLqSolve_PointMass2Players(benchmark::State& state) {
  SolveGame<DenseLqGameSolver>(state, SyntheticGame(GameDims({2, 0}, {1, 1}), 100));
}
BENCHMARK(BM_DenseLqSolve_PointMass2Players)->Unit(benchmark::kMicrosecond);
void BM_DenseLqSolve_IntersectionDims(benchmark::State& state) {
  SolveGame<DenseLqGameSolver>(state, SyntheticGame(kIntersectionDims, 100));
}
BENCHMARK(BM_DenseLqSolve_IntersectionDims)->Unit(benchmark::kMicrosecond);
void BM_DenseLqSolve_FlatIntersection(benchmark::State& state) {
  SolveGame<DenseLqGameSolver>(state, IntegratorChainGame(kIntersectionDims, {3, 3, 2}, 100));
}
BENCHMARK(BM_DenseLqSolve_FlatIntersection)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace flinq
