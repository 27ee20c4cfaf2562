// SPDX-License-Identifier: BSD-3-Clause
// Both LQ game solvers (fast and textbook) against independent solutions: batch least squares
// for one player, the stationary coupled Riccati equations, unilateral deviations, and
// shifted nominals. The exact N-player best-response oracle is in best_response_test.cpp.
#include "flinq/lq/lq_game_solver.hpp"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <limits>
#include <random>
#include <string>
#include <type_traits>

#include "flinq/core/check.hpp"
#include "flinq/lq/dense_lq_game_solver.hpp"
#include "lq/random_lq_games.hpp"
#include "support/alloc_counter.hpp"

namespace flinq {
namespace {

using testing::RandomGame;
using testing::UniformMatrix;
using testing::UniformScalar;
using testing::UniformVector;

/// Every test runs against the fast solver and the textbook one.
template <typename Solver>
class LqSolverTest : public ::testing::Test {};
using Solvers = ::testing::Types<LqGameSolver, DenseLqGameSolver>;
class SolverName {
 public:
  template <typename T>
  static std::string GetName(int) {
    return std::is_same_v<T, LqGameSolver> ? "Fast" : "Dense";
  }
};
TYPED_TEST_SUITE(LqSolverTest, Solvers, SolverName);

/// Rolls out δu = −P δx − α from x0; returns the states (nx × K+1) and inputs (nu × K).
void RolloutPolicy(const LqGame& game, const FeedbackStrategy& s, const Vector& x0, Matrix& states,
                   Matrix& inputs) {
  const int K = game.horizon();
  states.resize(game.dims.nx(), K + 1);
  inputs.resize(game.dims.nu(), K);
  states.col(0) = x0;
  for (int k = 0; k < K; ++k) {
    inputs.col(k) = -s.P[k] * states.col(k) - s.alpha.col(k);
    states.col(k + 1) = game.stages[k].A * states.col(k) + game.stages[k].B * inputs.col(k);
  }
}

double PlayerCost(const LqGame& game, int i, const Matrix& states, const Matrix& inputs) {
  const GameDims& d = game.dims;
  double total = 0.0;
  for (int k = 0; k < game.horizon(); ++k) {
    const StageQuadratic& c = game.stages[k].costs[i];
    const Vector x = states.col(k);
    total += 0.5 * x.dot(c.Q * x) + c.l.dot(x);
    for (int j = 0; j < d.num_players(); ++j) {
      const Vector u = inputs.col(k).segment(d.input_offset(j), d.input_dim(j));
      total += 0.5 * u.dot(c.R[j] * u) + c.r[j].dot(u) + u.dot(c.H[j] * x);
    }
  }
  const Vector xK = states.col(game.horizon());
  return total + 0.5 * xK.dot(game.terminal[i].Q * xK) + game.terminal[i].l.dot(xK);
}

/// Open-loop optimum of a one-player LQ problem by batch least squares over all inputs.
Vector BatchOptimalInputs(const LqGame& game, const Vector& x0) {
  const int nx = game.dims.nx(), nu = game.dims.nu(), K = game.horizon();
  // x_k = Sx[k] x0 + Su[k] U, with U stacking u_0 … u_{K−1}.
  std::vector<Matrix> Sx(K + 1), Su(K + 1);
  Sx[0] = Matrix::Identity(nx, nx);
  Su[0] = Matrix::Zero(nx, nu * K);
  for (int k = 0; k < K; ++k) {
    Sx[k + 1] = game.stages[k].A * Sx[k];
    Su[k + 1] = game.stages[k].A * Su[k];
    Su[k + 1].middleCols(k * nu, nu) += game.stages[k].B;
  }
  Matrix H = Matrix::Zero(nu * K, nu * K);
  Vector g = Vector::Zero(nu * K);
  auto add_state_cost = [&](int k, const Matrix& Q, const Vector& l) {
    H += Su[k].transpose() * Q * Su[k];
    g += Su[k].transpose() * (Q * Sx[k] * x0 + l);
  };
  for (int k = 0; k < K; ++k) {
    const StageQuadratic& c = game.stages[k].costs[0];
    add_state_cost(k, c.Q, c.l);
    // u_kᵀ H x_k = E_kᵀ U with E_k selecting u_k.
    Matrix E = Matrix::Zero(nu, nu * K);
    E.middleCols(k * nu, nu).setIdentity();
    H += E.transpose() * c.R[0] * E;
    g += E.transpose() * c.r[0];
    const Matrix cross = E.transpose() * c.H[0] * Su[k];
    H += cross + cross.transpose();
    g += E.transpose() * c.H[0] * Sx[k] * x0;
  }
  add_state_cost(K, game.terminal[0].Q, game.terminal[0].l);
  return H.ldlt().solve(-g);
}

TYPED_TEST(LqSolverTest, OnePlayerMatchesBatchLeastSquares) {
  std::mt19937 rng(7);
  const GameDims dims({4}, {2});
  const LqGame game = RandomGame(rng, dims, 15, /*cross_terms=*/true, false);
  TypeParam solver(dims, game.horizon());
  FeedbackStrategy strategy(dims.nx(), dims.nu(), game.horizon());
  ASSERT_EQ(solver.Solve(game, strategy), LqSolveStatus::kSuccess);

  const Vector x0 = UniformVector(rng, 4, -2.0, 2.0);
  Matrix states, inputs;
  RolloutPolicy(game, strategy, x0, states, inputs);
  const Vector batch = BatchOptimalInputs(game, x0);
  for (int k = 0; k < game.horizon(); ++k) {
    EXPECT_LT((inputs.col(k) - batch.segment(2 * k, 2)).norm(), 1e-9) << "k = " << k;
  }
}

TYPED_TEST(LqSolverTest, OnePlayerMatchesStandardRiccatiRecursion) {
  std::mt19937 rng(11);
  const GameDims dims({3}, {1});
  const LqGame game = RandomGame(rng, dims, 30, true, false);
  TypeParam solver(dims, game.horizon());
  FeedbackStrategy strategy(dims.nx(), dims.nu(), game.horizon());
  LqValues values = solver.MakeValues();
  ASSERT_EQ(solver.Solve(game, strategy, values), LqSolveStatus::kSuccess);

  // Textbook form: K = (R + BᵀVB)⁻¹(BᵀVA + H), V ← Q + AᵀVA − (BᵀVA + H)ᵀ K.
  Matrix V = game.terminal[0].Q;
  Vector v = game.terminal[0].l;
  for (int k = game.horizon() - 1; k >= 0; --k) {
    const LqStage& s = game.stages[k];
    const StageQuadratic& c = s.costs[0];
    const Matrix G = c.R[0] + s.B.transpose() * V * s.B;
    const Matrix N = s.B.transpose() * V * s.A + c.H[0];
    const Vector h = s.B.transpose() * v + c.r[0];
    const Matrix K = G.ldlt().solve(N);
    const Vector kff = G.ldlt().solve(h);
    EXPECT_LT((strategy.P[k] - K).cwiseAbs().maxCoeff(), 1e-9) << "k = " << k;
    EXPECT_LT((strategy.alpha.col(k) - kff).cwiseAbs().maxCoeff(), 1e-9) << "k = " << k;
    v = c.l + s.A.transpose() * v - N.transpose() * kff;
    V = c.Q + s.A.transpose() * V * s.A - N.transpose() * K;
    V = 0.5 * (V + V.transpose()).eval();
    EXPECT_LT((values.Z[k][0] - V).cwiseAbs().maxCoeff(), 1e-8 * (1.0 + V.norm()));
    EXPECT_LT((values.zeta[k][0] - v).cwiseAbs().maxCoeff(), 1e-8 * (1.0 + v.norm()));
  }
}

/// The two-player point mass of the reference's unit test, time invariant and long.
LqGame PointMassGame(int horizon) {
  const double dt = 0.1;
  const GameDims dims({2, 0}, {1, 1});
  LqGame game(dims, horizon);
  Matrix A(2, 2);
  A << 1.0, dt, 0.0, 1.0;
  Matrix B(2, 2);
  B << 0.05 * dt, 0.032 * dt, 1.0 * dt, 0.11 * dt;
  for (LqStage& s : game.stages) {
    s.A = A;
    s.B = B;
    s.costs[0].Q = Matrix::Identity(2, 2);
    s.costs[1].Q = 0.5 * Matrix::Identity(2, 2);
    s.costs[0].R[0] = Matrix::Identity(1, 1);
    s.costs[1].R[1] = Matrix::Identity(1, 1);
  }
  return game;
}

TYPED_TEST(LqSolverTest, LongHorizonReachesCoupledRiccatiFixedPoint) {
  const LqGame game = PointMassGame(2000);
  const GameDims& dims = game.dims;
  TypeParam solver(dims, game.horizon());
  FeedbackStrategy strategy(dims.nx(), dims.nu(), game.horizon());
  LqValues values = solver.MakeValues();
  ASSERT_EQ(solver.Solve(game, strategy, values), LqSolveStatus::kSuccess);

  // The stationary feedback Nash equations, evaluated at the solver's P_0 and Z_1:
  // (R_ii + B_iᵀZ_iB_i)P_i + B_iᵀZ_i Σ_{j≠i} B_jP_j = B_iᵀZ_iA, and
  // Z_i = Q_i + P_iᵀR_iiP_i + FᵀZ_iF with F = A − BP.
  const Matrix& A = game.stages[0].A;
  const Matrix& B = game.stages[0].B;
  const Matrix& P = strategy.P[0];
  const Matrix F = A - B * P;
  for (int i = 0; i < 2; ++i) {
    const Matrix& Z = values.Z[1][i];
    const Matrix Bi = B.col(i);
    const Matrix residual_p = game.stages[0].costs[i].R[i] * P.row(i) + Bi.transpose() * Z * B * P -
                              Bi.transpose() * Z * A;
    EXPECT_LT(residual_p.cwiseAbs().maxCoeff(), 1e-10) << "player " << i;
    const Matrix residual_z = game.stages[0].costs[i].Q +
                              P.row(i).transpose() * game.stages[0].costs[i].R[i] * P.row(i) +
                              F.transpose() * Z * F - values.Z[0][i];
    EXPECT_LT(residual_z.cwiseAbs().maxCoeff(), 1e-8) << "player " << i;
  }
  // Stationary: the gains no longer depend on k far from the end.
  EXPECT_LT((strategy.P[0] - strategy.P[100]).cwiseAbs().maxCoeff(), 1e-10);
}

TYPED_TEST(LqSolverTest, EachPlayersGainIsItsBestResponse) {
  // Holding the other player's gain fixed, player i's problem is an LQR on the closed loop
  // A − B_j P_j; its textbook solution must reproduce the game's P_i.
  const LqGame game = PointMassGame(1000);
  TypeParam solver(game.dims, game.horizon());
  FeedbackStrategy strategy(game.dims.nx(), game.dims.nu(), game.horizon());
  ASSERT_EQ(solver.Solve(game, strategy), LqSolveStatus::kSuccess);
  const Matrix& A = game.stages[0].A;
  const Matrix& B = game.stages[0].B;
  for (int i = 0; i < 2; ++i) {
    const int j = 1 - i;
    const Matrix Acl = A - B.col(j) * strategy.P[0].row(j);
    const Matrix Bi = B.col(i);
    const Matrix& Q = game.stages[0].costs[i].Q;
    const Matrix& R = game.stages[0].costs[i].R[i];
    Matrix V = Matrix::Zero(2, 2), K;
    for (int it = 0; it < 5000; ++it) {
      K = (R + Bi.transpose() * V * Bi).ldlt().solve(Bi.transpose() * V * Acl);
      V = Q + Acl.transpose() * V * Acl - (Bi.transpose() * V * Acl).transpose() * K;
    }
    EXPECT_LT((K - strategy.P[0].row(i)).cwiseAbs().maxCoeff(), 1e-9) << "player " << i;
  }
}

TYPED_TEST(LqSolverTest, NoUnilateralDeviationLowersAPlayersCost) {
  std::mt19937 rng(3);
  for (int trial = 0; trial < 5; ++trial) {
    const GameDims dims({6, 0, 0}, {2, 1, 2});
    const LqGame game = RandomGame(rng, dims, 12, trial % 2 == 1, /*other_input_costs=*/true);
    TypeParam solver(dims, game.horizon());
    FeedbackStrategy nash(dims.nx(), dims.nu(), game.horizon());
    ASSERT_EQ(solver.Solve(game, nash), LqSolveStatus::kSuccess);
    const Vector x0 = UniformVector(rng, dims.nx(), -1.0, 1.0);
    Matrix states, inputs;
    RolloutPolicy(game, nash, x0, states, inputs);
    for (int i = 0; i < dims.num_players(); ++i) {
      const double nash_cost = PlayerCost(game, i, states, inputs);
      for (int sample = 0; sample < 50; ++sample) {
        FeedbackStrategy deviated = nash;
        const int oi = dims.input_offset(i), mi = dims.input_dim(i);
        for (int k = 0; k < game.horizon(); ++k) {
          deviated.P[k].middleRows(oi, mi) += UniformMatrix(rng, mi, dims.nx(), -0.1, 0.1);
          deviated.alpha.col(k).segment(oi, mi) += UniformVector(rng, mi, -0.1, 0.1);
        }
        Matrix s2, u2;
        RolloutPolicy(game, deviated, x0, s2, u2);
        EXPECT_GE(PlayerCost(game, i, s2, u2), nash_cost - 1e-9)
            << "trial " << trial << ", player " << i;
      }
    }
  }
}

TYPED_TEST(LqSolverTest, LinearTermsShiftTheSolutionToTheNominal) {
  // Costs ½(x − x̄_k)ᵀQ_i(x − x̄_k) + ½(u_i − ū_ik)ᵀR(u_i − ū_ik) about a dynamically consistent
  // nominal (x̄_{k+1} = A x̄_k + B ū_k) are the unshifted game in deviation coordinates, so
  // the gains are unchanged and u = ū_k − P_k(x − x̄_k), i.e. α_k = −(ū_k + P_k x̄_k).
  std::mt19937 rng(5);
  const LqGame base = PointMassGame(200);
  const int K = base.horizon();
  LqGame shifted = base;
  Matrix x_bar(2, K + 1), u_bar(2, K);
  x_bar.col(0) << 3.0, -1.0;
  for (int k = 0; k < K; ++k) {
    u_bar.col(k) = UniformVector(rng, 2, -1.0, 1.0);
    x_bar.col(k + 1) = base.stages[k].A * x_bar.col(k) + base.stages[k].B * u_bar.col(k);
    for (int i = 0; i < 2; ++i) {
      StageQuadratic& c = shifted.stages[k].costs[i];
      c.l = -c.Q * x_bar.col(k);
      c.r[i] = -c.R[i] * u_bar.col(k).segment(i, 1);
    }
  }
  for (int i = 0; i < 2; ++i) {
    shifted.terminal[i].Q = 2.0 * Matrix::Identity(2, 2);
    shifted.terminal[i].l = -shifted.terminal[i].Q * x_bar.col(K);
  }
  LqGame base_with_terminal = base;
  for (int i = 0; i < 2; ++i) base_with_terminal.terminal[i].Q = shifted.terminal[i].Q;

  TypeParam solver(base.dims, K);
  FeedbackStrategy s0(2, 2, K), s1(2, 2, K);
  ASSERT_EQ(solver.Solve(base_with_terminal, s0), LqSolveStatus::kSuccess);
  ASSERT_EQ(solver.Solve(shifted, s1), LqSolveStatus::kSuccess);
  for (int k = 0; k < K; ++k) {
    EXPECT_LT((s0.P[k] - s1.P[k]).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LT((s1.alpha.col(k) + u_bar.col(k) + s1.P[k] * x_bar.col(k)).cwiseAbs().maxCoeff(), 1e-9)
        << "k = " << k;
  }
}

TYPED_TEST(LqSolverTest, ReportsSingularAndNonFiniteStages) {
  const GameDims dims({2}, {1});
  LqGame game(dims, 5);  // B = 0 and R = 0: S is the zero matrix
  for (LqStage& s : game.stages) s.A.setIdentity();
  TypeParam solver(dims, 5);
  FeedbackStrategy strategy(2, 1, 5);
  EXPECT_EQ(solver.Solve(game, strategy), LqSolveStatus::kSingular);
  EXPECT_EQ(solver.failed_stage(), 4);

  for (LqStage& s : game.stages) s.costs[0].R[0].setIdentity();
  game.stages[2].costs[0].Q(0, 0) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(solver.Solve(game, strategy), LqSolveStatus::kNotFinite);
  EXPECT_EQ(solver.failed_stage(), 1);  // the NaN reaches S through Z one stage earlier
}

TYPED_TEST(LqSolverTest, DeclaredSparsityGivesTheDenseSolution) {
  std::mt19937 rng(17);
  const GameDims dims({3, 2, 4}, {2, 1, 2});
  LqGame dense = RandomGame(rng, dims, 20, /*cross_terms=*/true, /*other_input_costs=*/true);
  // Separate dynamics: zero A outside the players' diagonal blocks and B_j outside their rows.
  for (LqStage& stage : dense.stages) {
    for (int i = 0; i < dims.num_players(); ++i) {
      for (int j = 0; j < dims.num_players(); ++j) {
        if (i != j) {
          stage.A.block(dims.state_offset(i), dims.state_offset(j), dims.state_dim(i),
                        dims.state_dim(j))
              .setZero();
          stage.B.block(dims.state_offset(i), dims.input_offset(j), dims.state_dim(i),
                        dims.input_dim(j))
              .setZero();
        }
      }
    }
  }
  LqGame sparse = dense;
  sparse.sparsity = JacobianSparsity::PerPlayer(dims);

  TypeParam solver(dims, 20);
  FeedbackStrategy from_dense(dims.nx(), dims.nu(), 20), from_sparse = from_dense;
  LqValues dense_values = solver.MakeValues(), sparse_values = solver.MakeValues();
  ASSERT_EQ(solver.Solve(dense, from_dense, dense_values), LqSolveStatus::kSuccess);
  ASSERT_EQ(solver.Solve(sparse, from_sparse, sparse_values), LqSolveStatus::kSuccess);
  for (int k = 0; k < 20; ++k) {
    EXPECT_LT((from_dense.P[k] - from_sparse.P[k]).cwiseAbs().maxCoeff(), 1e-10) << "k = " << k;
    EXPECT_LT((from_dense.alpha.col(k) - from_sparse.alpha.col(k)).cwiseAbs().maxCoeff(), 1e-10);
    for (int i = 0; i < 3; ++i) {
      EXPECT_LT((dense_values.Z[k][i] - sparse_values.Z[k][i]).cwiseAbs().maxCoeff(), 1e-9);
      EXPECT_EQ(sparse_values.Z[k][i], sparse_values.Z[k][i].transpose()) << "Z symmetric";
    }
  }
}

TEST(LqGameSolverTest, ZerosInsideTheBlocksGiveTheTextbookSolution) {
  // Entries inside the declared blocks zero at most stages and nonzero at one: the fast
  // solver skips an entry only if it is zero at every stage. Finding the pattern from one
  // stage, or skipping a block's column whose entries are zero at stage 0, fails this test.
  std::mt19937 rng(23);
  for (int trial = 0; trial < 4; ++trial) {
    LqGame game = testing::RandomMixedGame(rng, /*separate_dynamics=*/trial % 2 == 0);
    const int nx = game.dims.nx(), nu = game.dims.nu(), K = game.horizon();
    std::uniform_int_distribution<int> stage_of(0, K - 1);
    std::vector<std::pair<int, int>> a_kept, b_kept;  // nonzero at one stage only
    for (int c = 0; c < nx; ++c) {
      for (int r = 0; r < nx; ++r) {
        if (r != c && UniformScalar(rng, 0, 1) < 0.6) a_kept.emplace_back(r, c);
      }
    }
    for (int c = 0; c < nu; ++c) {
      for (int r = 0; r < nx; ++r) {
        if (UniformScalar(rng, 0, 1) < 0.5) b_kept.emplace_back(r, c);
      }
    }
    for (const auto& [r, c] : a_kept) {
      const int only = stage_of(rng);
      for (int k = 0; k < K; ++k) {
        if (k != only) game.stages[k].A(r, c) = 0.0;
      }
    }
    for (const auto& [r, c] : b_kept) {
      const int only = stage_of(rng);
      for (int k = 0; k < K; ++k) {
        if (k != only) game.stages[k].B(r, c) = 0.0;
      }
    }
    LqGameSolver fast(game.dims, K);
    DenseLqGameSolver textbook(game.dims, K);
    FeedbackStrategy s_fast(nx, nu, K), s_textbook = s_fast;
    LqValues v_fast = fast.MakeValues(), v_textbook = textbook.MakeValues();
    ASSERT_EQ(fast.Solve(game, s_fast, v_fast), LqSolveStatus::kSuccess);
    ASSERT_EQ(textbook.Solve(game, s_textbook, v_textbook), LqSolveStatus::kSuccess);
    for (int k = 0; k < K; ++k) {
      const double p_scale = 1.0 + s_textbook.P[k].cwiseAbs().maxCoeff();
      EXPECT_LT((s_fast.P[k] - s_textbook.P[k]).cwiseAbs().maxCoeff(), 1e-10 * p_scale)
          << "trial " << trial << ", k = " << k;
      EXPECT_LT((s_fast.alpha.col(k) - s_textbook.alpha.col(k)).cwiseAbs().maxCoeff(),
                1e-10 * (1.0 + s_textbook.alpha.col(k).cwiseAbs().maxCoeff()));
      for (int i = 0; i < game.dims.num_players(); ++i) {
        const double z_scale = 1.0 + v_textbook.Z[k][i].cwiseAbs().maxCoeff();
        EXPECT_LT((v_fast.Z[k][i] - v_textbook.Z[k][i]).cwiseAbs().maxCoeff(), 1e-10 * z_scale);
        EXPECT_LT((v_fast.zeta[k][i] - v_textbook.zeta[k][i]).cwiseAbs().maxCoeff(),
                  1e-10 * (1.0 + v_textbook.zeta[k][i].cwiseAbs().maxCoeff()));
        EXPECT_EQ(v_fast.Z[k][i], v_fast.Z[k][i].transpose()) << "Z symmetric";
      }
    }
  }
}

TEST(LqGameSolverTest, WideRowBlocksGiveTheTextbookSolution) {
  // nx = 24 runs the products' 24-row blocks alone (the roundabout), 40 a 24-row and a 16-row
  // block, 45 those, a 4-row one and a scalar row; random patterns inside the declared blocks.
  std::mt19937 rng(31);
  for (const GameDims& dims : {GameDims({6, 6, 6, 6}, {2, 2, 2, 2}), GameDims({24, 16}, {3, 2}),
                               GameDims({6, 6, 6, 6, 16, 5}, {2, 1, 2, 2, 2, 1})}) {
    LqGame game = testing::RandomGame(rng, dims, 12, /*cross_terms=*/true,
                                      /*other_input_costs=*/true);
    const int nx = dims.nx(), nu = dims.nu(), K = game.horizon();
    for (LqStage& stage : game.stages) {
      for (int c = 0; c < nx; ++c) {
        for (int r = 0; r < nx; ++r) {
          if (r != c && UniformScalar(rng, 0, 1) < 0.5) stage.A(r, c) = 0.0;
        }
      }
      for (int c = 0; c < nu; ++c) {
        for (int r = 0; r < nx; ++r) {
          if (UniformScalar(rng, 0, 1) < 0.4) stage.B(r, c) = 0.0;
        }
      }
    }
    LqGameSolver fast(dims, K);
    DenseLqGameSolver textbook(dims, K);
    FeedbackStrategy s_fast(nx, nu, K), s_textbook = s_fast;
    LqValues v_fast = fast.MakeValues(), v_textbook = textbook.MakeValues();
    ASSERT_EQ(fast.Solve(game, s_fast, v_fast), LqSolveStatus::kSuccess) << "nx = " << nx;
    ASSERT_EQ(textbook.Solve(game, s_textbook, v_textbook), LqSolveStatus::kSuccess);
    for (int k = 0; k < K; ++k) {
      const double p_scale = 1.0 + s_textbook.P[k].cwiseAbs().maxCoeff();
      EXPECT_LT((s_fast.P[k] - s_textbook.P[k]).cwiseAbs().maxCoeff(), 1e-10 * p_scale)
          << "nx = " << nx << ", k = " << k;
      EXPECT_LT((s_fast.alpha.col(k) - s_textbook.alpha.col(k)).cwiseAbs().maxCoeff(),
                1e-10 * (1.0 + s_textbook.alpha.col(k).cwiseAbs().maxCoeff()));
      for (int i = 0; i < dims.num_players(); ++i) {
        const double z_scale = 1.0 + v_textbook.Z[k][i].cwiseAbs().maxCoeff();
        EXPECT_LT((v_fast.Z[k][i] - v_textbook.Z[k][i]).cwiseAbs().maxCoeff(), 1e-10 * z_scale)
            << "nx = " << nx << ", k = " << k << ", player " << i;
        EXPECT_LT((v_fast.zeta[k][i] - v_textbook.zeta[k][i]).cwiseAbs().maxCoeff(),
                  1e-10 * (1.0 + v_textbook.zeta[k][i].cwiseAbs().maxCoeff()));
      }
    }
  }
}

// Sizes on the fast solver's compile-time list (src/lq/fixed_size_lq_solve.hpp): the point
// mass shared by two players, and two players with one state each under declared separate
// dynamics. Entries outside the declared blocks must not be read; the textbook solver gets
// the game with them zeroed. Also: no allocation, and the first nonconvex player and stage
// against R_ii + B_iᵀZ_iB_i from the textbook's values.
TEST(LqGameSolverTest, CompileTimeSizesGiveTheTextbookSolution) {
  std::mt19937 rng(31);
  const int K = 12;
  for (int trial = 0; trial < 4; ++trial) {
    const bool separate = trial % 2 == 1;
    const GameDims dims = separate ? GameDims({1, 1}, {1, 1}) : GameDims({2, 0}, {1, 1});
    LqGame textbook_game = RandomGame(rng, dims, K, /*cross_terms=*/true,
                                      /*other_input_costs=*/trial >= 2);
    // A player's own input cost indefinite at one stage: that player's stage problem may
    // have no minimum there.
    textbook_game.stages[K / 2].costs[trial % 2].R[trial % 2] *= -3.0;
    LqGame fast_game = textbook_game;
    if (separate) {
      fast_game.sparsity = JacobianSparsity::PerPlayer(dims);
      textbook_game.sparsity = fast_game.sparsity;
      for (int k = 0; k < K; ++k) {
        for (int r = 0; r < 2; ++r) {
          fast_game.stages[k].A(r, 1 - r) = 1e3;  // outside the declared blocks
          fast_game.stages[k].B(r, 1 - r) = std::numeric_limits<double>::quiet_NaN();
          textbook_game.stages[k].A(r, 1 - r) = 0.0;
          textbook_game.stages[k].B(r, 1 - r) = 0.0;
        }
      }
    }
    LqGameSolver fast(dims, K);
    DenseLqGameSolver textbook(dims, K);
    fast.check_convexity = true;
    FeedbackStrategy s_fast(2, 2, K), s_textbook = s_fast;
    LqValues v_fast = fast.MakeValues(), v_textbook = textbook.MakeValues();
    const std::size_t allocations = testing::AllocationCount();
    ASSERT_EQ(fast.Solve(fast_game, s_fast, v_fast), LqSolveStatus::kSuccess);
    if (testing::AllocationCountingEnabled()) {
      EXPECT_EQ(testing::AllocationCount(), allocations) << "trial " << trial;
    }
    ASSERT_EQ(textbook.Solve(textbook_game, s_textbook, v_textbook), LqSolveStatus::kSuccess);
    for (int k = 0; k < K; ++k) {
      EXPECT_LT((s_fast.P[k] - s_textbook.P[k]).cwiseAbs().maxCoeff(), 1e-10)
          << "trial " << trial << ", k = " << k;
      EXPECT_LT((s_fast.alpha.col(k) - s_textbook.alpha.col(k)).cwiseAbs().maxCoeff(), 1e-10);
      for (int i = 0; i < 2; ++i) {
        EXPECT_LT((v_fast.Z[k][i] - v_textbook.Z[k][i]).cwiseAbs().maxCoeff(), 1e-10);
        EXPECT_LT((v_fast.zeta[k][i] - v_textbook.zeta[k][i]).cwiseAbs().maxCoeff(), 1e-10);
        EXPECT_EQ(v_fast.Z[k][i], v_fast.Z[k][i].transpose()) << "Z symmetric";
      }
    }
    int nonconvex_player = -1, nonconvex_stage = -1;
    for (int k = K - 1; k >= 0 && nonconvex_player < 0; --k) {
      for (int i = 0; i < 2 && nonconvex_player < 0; ++i) {
        const Matrix& B = textbook_game.stages[k].B;
        const Matrix own = textbook_game.stages[k].costs[i].R[i] +
                           B.col(i).transpose() * v_textbook.Z[k + 1][i] * B.col(i);
        if (own(0, 0) <= 0.0) nonconvex_player = i, nonconvex_stage = k;
      }
    }
    EXPECT_EQ(fast.nonconvex_player(), nonconvex_player) << "trial " << trial;
    EXPECT_EQ(fast.nonconvex_stage(), nonconvex_stage) << "trial " << trial;
  }
}

// nu = 4, 6, 8 solve the coupled system at compile-time sizes (lq_game_solver.cpp), with
// rows of [P α]ᵀ in blocks of four and the rest one by one.
TEST(LqGameSolverTest, CompileTimeSystemSizesGiveTheTextbookSolution) {
  std::mt19937 rng(37);
  const int K = 10;
  for (const GameDims& dims : {GameDims({2, 3}, {2, 2}), GameDims({3, 2, 4}, {2, 2, 2}),
                               GameDims({2, 2, 2, 1}, {2, 2, 2, 2})}) {
    const LqGame game = RandomGame(rng, dims, K, /*cross_terms=*/true, /*other_input_costs=*/true);
    LqGameSolver fast(dims, K);
    DenseLqGameSolver textbook(dims, K);
    FeedbackStrategy s_fast(dims.nx(), dims.nu(), K), s_textbook = s_fast;
    ASSERT_EQ(fast.Solve(game, s_fast), LqSolveStatus::kSuccess);
    ASSERT_EQ(textbook.Solve(game, s_textbook), LqSolveStatus::kSuccess);
    for (int k = 0; k < K; ++k) {
      const double p_scale = 1.0 + s_textbook.P[k].cwiseAbs().maxCoeff();
      EXPECT_LT((s_fast.P[k] - s_textbook.P[k]).cwiseAbs().maxCoeff(), 1e-10 * p_scale)
          << "nu = " << dims.nu() << ", k = " << k;
      EXPECT_LT((s_fast.alpha.col(k) - s_textbook.alpha.col(k)).cwiseAbs().maxCoeff(),
                1e-10 * (1.0 + s_textbook.alpha.col(k).cwiseAbs().maxCoeff()));
    }
  }
}

TYPED_TEST(LqSolverTest, RejectsInvalidSparsity) {
  const GameDims dims({2, 2}, {1, 1});
  TypeParam solver(dims, 3);
  FeedbackStrategy strategy(4, 2, 3);
  LqGame game(dims, 3);
  game.sparsity.a_blocks = {2, 1};
  EXPECT_THROW(solver.Solve(game, strategy), InvalidArgument);
  game.sparsity = JacobianSparsity::PerPlayer(dims);
  game.sparsity.b_row_offset[1] = 3;
  EXPECT_THROW(solver.Solve(game, strategy), InvalidArgument);
  game.sparsity.b_row_count.pop_back();
  EXPECT_THROW(solver.Solve(game, strategy), InvalidArgument);
}

// The fast solver reads A and B as whole column-major arrays when it finds their patterns.
TEST(LqGameSolverTest, RejectsMissizedStageMatrices) {
  const GameDims dims({2}, {1});
  LqGameSolver solver(dims, 3);
  FeedbackStrategy strategy(2, 1, 3);
  LqGame game(dims, 3);
  game.stages[1].B = Matrix::Zero(2, 2);
  try {
    solver.Solve(game, strategy);
    ADD_FAILURE() << "a 2 x 2 B for nu = 1 was accepted";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("B 2 x 2"), std::string::npos) << e.what();
  }
}

TYPED_TEST(LqSolverTest, RejectsMismatchedDimensions) {
  const GameDims dims({2}, {1});
  TypeParam solver(dims, 5);
  FeedbackStrategy strategy(2, 1, 5);
  LqGame other(GameDims({3}, {1}), 5);
  EXPECT_THROW(solver.Solve(other, strategy), InvalidArgument);
  EXPECT_THROW(TypeParam(dims, 0), InvalidArgument);
}

}  // namespace
}  // namespace flinq
