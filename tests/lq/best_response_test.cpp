// SPDX-License-Identifier: BSD-3-Clause
// The exact feedback-Nash oracle for N-player LQ games: with the other players' strategies
// fixed, each player's problem is a single-player time-varying LQR with affine terms, whose
// Riccati recursion (written here, dense and independent of both solvers) must give back the
// player's own P_i and α_i. And the fast solver against the textbook one on the same games.
#include <gtest/gtest.h>

#include <Eigen/LU>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "flinq/lq/dense_lq_game_solver.hpp"
#include "flinq/lq/lq_game_solver.hpp"
#include "lq/random_lq_games.hpp"

namespace flinq {
namespace {

constexpr int kGames = 16;
constexpr double kTol = 1e-9;  // relative to max(1, the largest entry compared)

/// Player i's optimal affine feedback u_i = −K_k x − κ_k and value ½xᵀV_kx + v_kᵀx (up to
/// a constant) when every other player j plays u_j = −P_j x − α_j from `others`.
struct BestResponse {
  std::vector<Matrix> K, V;
  std::vector<Vector> kappa, v;
};

BestResponse BestResponseOf(const LqGame& game, const FeedbackStrategy& others, int i) {
  const GameDims& d = game.dims;
  const int K = game.horizon(), n = d.num_players();
  const int oi = d.input_offset(i), mi = d.input_dim(i);
  const auto sym = [](const Matrix& M) -> Matrix { return 0.5 * (M + M.transpose()); };
  BestResponse best{std::vector<Matrix>(K + 1), std::vector<Matrix>(K + 1),
                    std::vector<Vector>(K + 1), std::vector<Vector>(K + 1)};
  Matrix V = sym(game.terminal[i].Q);
  Vector v = game.terminal[i].l;
  best.V[K] = V;
  best.v[K] = v;
  for (int k = K - 1; k >= 0; --k) {
    const LqStage& s = game.stages[k];
    const StageQuadratic& c = s.costs[i];
    // Substituting u_j = −P_j x − α_j: x' = Ā x + B_i u_i + e, and player i's stage cost
    // ½xᵀQ̄x + l̄ᵀx + ½u_iᵀR_ii u_i + r_iiᵀu_i + u_iᵀH_ii x + const, where each read u_j adds
    // ½(P_jx + α_j)ᵀR_ij(P_jx + α_j) − r_ijᵀ(P_jx + α_j) − (P_jx + α_j)ᵀH_ij x.
    Matrix A_bar = s.A, Q_bar = sym(c.Q);
    Vector e = Vector::Zero(d.nx()), l_bar = c.l;
    for (int j = 0; j < n; ++j) {
      if (j == i) continue;
      const int oj = d.input_offset(j), mj = d.input_dim(j);
      const Matrix Bj = s.B.middleCols(oj, mj);
      const Matrix Pj = others.P[k].middleRows(oj, mj);
      const Vector aj = others.alpha.col(k).segment(oj, mj);
      A_bar -= Bj * Pj;
      e -= Bj * aj;
      if (!game.reads_input[i][j]) continue;
      Q_bar += Pj.transpose() * c.R[j] * Pj - Pj.transpose() * c.H[j] - c.H[j].transpose() * Pj;
      l_bar += Pj.transpose() * (c.R[j] * aj - c.r[j]) - c.H[j].transpose() * aj;
    }
    const bool own = game.reads_input[i][i] != 0;
    const Matrix R = own ? c.R[i] : Matrix::Zero(mi, mi);
    const Vector r = own ? c.r[i] : Vector::Zero(mi);
    const Matrix H = own ? c.H[i] : Matrix::Zero(mi, d.nx());
    const Matrix Bi = s.B.middleCols(oi, mi);
    // Stationarity in u_i of Q(x, u_i) = stage cost + ½x'ᵀVx' + vᵀx'.
    const Matrix M = R + Bi.transpose() * V * Bi;
    const Matrix N = Bi.transpose() * V * A_bar + H;
    const Vector h = Bi.transpose() * (V * e + v) + r;
    const Eigen::FullPivLU<Matrix> lu(M);
    best.K[k] = lu.solve(N);
    best.kappa[k] = lu.solve(h);
    v = l_bar + A_bar.transpose() * (V * e + v) - N.transpose() * best.kappa[k];
    V = sym(Q_bar + A_bar.transpose() * V * A_bar - N.transpose() * best.K[k]);
    best.V[k] = V;
    best.v[k] = v;
  }
  return best;
}

double ScaledError(const Matrix& a, const Matrix& b) {
  return (a - b).cwiseAbs().maxCoeff() / std::max(1.0, b.cwiseAbs().maxCoeff());
}

std::string Describe(int game_index, const LqGame& game) {
  std::ostringstream out;
  out << "game " << game_index << ": " << game.dims.num_players() << " players, nx "
      << game.dims.nx() << ", nu " << game.dims.nu() << ", K " << game.horizon();
  return out.str();
}

/// Each player's strategy and value from `solver` is its best response to the others'.
template <typename Solver>
void ExpectEveryStrategyIsABestResponse(int seed) {
  std::mt19937 rng(seed);
  for (int g = 0; g < kGames; ++g) {
    const LqGame game = testing::RandomMixedGame(rng, /*separate_dynamics=*/g % 4 == 3);
    SCOPED_TRACE(Describe(g, game));
    const GameDims& d = game.dims;
    Solver solver(d, game.horizon());
    FeedbackStrategy strategy(d.nx(), d.nu(), game.horizon());
    LqValues values = solver.MakeValues();
    ASSERT_EQ(solver.Solve(game, strategy, values), LqSolveStatus::kSuccess);
    for (int i = 0; i < d.num_players(); ++i) {
      const BestResponse best = BestResponseOf(game, strategy, i);
      const int oi = d.input_offset(i), mi = d.input_dim(i);
      for (int k = 0; k < game.horizon(); ++k) {
        EXPECT_LT(ScaledError(strategy.P[k].middleRows(oi, mi), best.K[k]), kTol)
            << "P of player " << i << " at k = " << k;
        EXPECT_LT(ScaledError(strategy.alpha.col(k).segment(oi, mi), best.kappa[k]), kTol)
            << "α of player " << i << " at k = " << k;
      }
      for (int k = 0; k <= game.horizon(); ++k) {
        EXPECT_LT(ScaledError(values.Z[k][i], best.V[k]), kTol) << "Z of " << i << ", k " << k;
        EXPECT_LT(ScaledError(values.zeta[k][i], best.v[k]), kTol) << "ζ of " << i << ", k " << k;
      }
    }
  }
}

TEST(LqBestResponse, FastSolverStrategiesAreEachPlayersBestResponse) {
  ExpectEveryStrategyIsABestResponse<LqGameSolver>(101);
}

TEST(LqBestResponse, DenseSolverStrategiesAreEachPlayersBestResponse) {
  ExpectEveryStrategyIsABestResponse<DenseLqGameSolver>(101);
}

TEST(LqBestResponse, OracleRejectsAGainOffByOneMillionth) {
  // The oracle's resolution: one gain entry moved by 1e-6 is no longer a best response.
  std::mt19937 rng(102);
  const LqGame game = testing::RandomMixedGame(rng, false);
  const GameDims& d = game.dims;
  DenseLqGameSolver solver(d, game.horizon());
  FeedbackStrategy strategy(d.nx(), d.nu(), game.horizon());
  ASSERT_EQ(solver.Solve(game, strategy), LqSolveStatus::kSuccess);
  const int k = game.horizon() / 2;
  strategy.P[k](d.input_offset(1), 0) += 1e-6;
  // Player 1's best response at k is computed from the others' gains, so it differs from
  // the perturbed P_1; every other player's best response to it changes at steps ≤ k.
  const BestResponse best = BestResponseOf(game, strategy, 1);
  EXPECT_GT(ScaledError(strategy.P[k].middleRows(d.input_offset(1), d.input_dim(1)), best.K[k]),
            10 * kTol);
  const BestResponse other = BestResponseOf(game, strategy, 0);
  EXPECT_GT(ScaledError(strategy.P[k].middleRows(0, d.input_dim(0)), other.K[k]), 10 * kTol);
}

TEST(LqBestResponse, FastSolverAgreesWithTheTextbookSolver) {
  std::mt19937 rng(103);
  for (int g = 0; g < kGames; ++g) {
    const LqGame game = testing::RandomMixedGame(rng, g % 2 == 1);
    SCOPED_TRACE(Describe(g, game));
    const GameDims& d = game.dims;
    const int K = game.horizon();
    LqGameSolver fast(d, K);
    DenseLqGameSolver dense(d, K);
    FeedbackStrategy fast_strategy(d.nx(), d.nu(), K), dense_strategy = fast_strategy;
    LqValues fast_values = fast.MakeValues(), dense_values = dense.MakeValues();
    ASSERT_EQ(fast.Solve(game, fast_strategy, fast_values), LqSolveStatus::kSuccess);
    ASSERT_EQ(dense.Solve(game, dense_strategy, dense_values), LqSolveStatus::kSuccess);
    for (int k = 0; k < K; ++k) {
      EXPECT_LT(ScaledError(fast_strategy.P[k], dense_strategy.P[k]), kTol) << "k = " << k;
      EXPECT_LT(ScaledError(fast_strategy.alpha.col(k), dense_strategy.alpha.col(k)), kTol)
          << "k = " << k;
    }
    for (int k = 0; k <= K; ++k) {
      for (int i = 0; i < d.num_players(); ++i) {
        EXPECT_LT(ScaledError(fast_values.Z[k][i], dense_values.Z[k][i]), kTol);
        EXPECT_LT(ScaledError(fast_values.zeta[k][i], dense_values.zeta[k][i]), kTol);
      }
    }
  }
}

}  // namespace
}  // namespace flinq
