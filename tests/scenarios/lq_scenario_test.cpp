// SPDX-License-Identifier: BSD-3-Clause
// LQ games written as scenario files (tests/scenarios/data), solved by IlqSolver and compared
// with solutions computed here from the file's numbers alone: a batch least-squares LQR for
// one player, and the coupled feedback-Nash Riccati recursion for two.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <filesystem>
#include <string>
#include <vector>

#include "flinq/scenarios/scenario.hpp"
#include "flinq/solver/ilq_solver.hpp"

namespace flinq {
namespace {

Scenario LoadData(const std::string& name) {
  return LoadScenarioFile(
      (std::filesystem::path(FLINQ_SOURCE_DIR) / "tests/scenarios/data" / name).string());
}

IlqResults SolveBaseline(const Scenario& s) {
  IlqSolver solver(s.baseline, s.baseline_options);
  return solver.Solve();
}

// lqr_linear.json: x_{k+1} = A x_k + B u_k, J = Σ_{k<K} ℓ(x_k, u_k) + ℓ_K(x_K) with
// ℓ = ½·2(x0 − 1)² + ½·0.5 x1² + ½·0.1 u², ℓ_K the state part. Minimized over the stacked
// inputs U: X = Φ x0 + Γ U, so J is a quadratic in U whose minimizer solves one linear system.
TEST(LqScenario, OnePlayerFileMatchesBatchLeastSquares) {
  const Scenario s = LoadData("lqr_linear.json");
  EXPECT_EQ(s.players[0].state_names, (std::vector<std::string>{"x0", "x1"}));
  EXPECT_FALSE(s.flat_unavailable.empty());  // a Linear player has no flat form

  const int K = 30;
  // Dynamic sizes: GCC 12 warns falsely about fixed 2-vectors under AVX.
  Matrix A(2, 2), B(2, 1), Q = Matrix::Zero(2, 2);
  A << 1, 0.1, 0, 1;
  B << 0.005, 0.1;
  Q(0, 0) = 2;
  Q(1, 1) = 0.5;
  Vector x0(2), target(2);
  x0 << -1, 0.5;
  target << 1, 0;
  const double R = 0.1;

  // Rows 2k, 2k+1 of Φ and Γ give x_k, k = 0 … K.
  Matrix Phi = Matrix::Zero(2 * (K + 1), 2), Gamma = Matrix::Zero(2 * (K + 1), K);
  Matrix power = Matrix::Identity(2, 2);
  for (int k = 0; k <= K; ++k) {
    Phi.block(2 * k, 0, 2, 2) = power;
    power = A * power;
    for (int j = 0; j < k; ++j) {
      Matrix A_pow = Matrix::Identity(2, 2);
      for (int p = 0; p < k - 1 - j; ++p) A_pow = A * A_pow;
      Gamma.block(2 * k, j, 2, 1) = A_pow * B;
    }
  }
  Matrix Qbar = Matrix::Zero(2 * (K + 1), 2 * (K + 1));
  Vector Xbar(2 * (K + 1));
  for (int k = 0; k <= K; ++k) {
    Qbar.block(2 * k, 2 * k, 2, 2) = Q;
    Xbar.segment(2 * k, 2) = target;
  }
  const Matrix H = Gamma.transpose() * Qbar * Gamma + R * Matrix::Identity(K, K);
  const Vector g = Gamma.transpose() * Qbar * (Phi * x0 - Xbar);
  const Vector U = -H.ldlt().solve(g);
  const Vector X = Phi * x0 + Gamma * U;

  const IlqResults results = SolveBaseline(s);
  ASSERT_TRUE(results.converged()) << results.message;
  for (int k = 0; k < K; ++k) {
    EXPECT_NEAR(results.trajectory.controls(0, k), U(k), 1e-8) << "k = " << k;
  }
  for (int k = 0; k <= K; ++k) {
    EXPECT_NEAR(results.trajectory.states(0, k), X(2 * k), 1e-8) << "k = " << k;
    EXPECT_NEAR(results.trajectory.states(1, k), X(2 * k + 1), 1e-8) << "k = " << k;
  }
}

// lq_game_double_integrators.json: two double integrators (p, v), each integrated exactly
// (RK4 is exact for p̈ = a under a held input), x = (p1, v1, p2, v2). Costs ½xᵀQ_i x + ½R_i u_i²
// with Q_1 from ½(p1 − p2)² + ½·0.1 v1², Q_2 from ½·0.5 p2² + ½·0.2 (v2 − v1)². The feedback
// Nash equilibrium u_i = −P_i x solves, from Z_i = Q_i at K backwards,
//   (R_i + B_iᵀZ_iB_i) P_i + B_iᵀZ_i Σ_{j≠i} B_j P_j = B_iᵀZ_i A,
//   Z_i ← Q_i + P_iᵀR_iP_i + Fᵀ Z_i F,  F = A − Σ_j B_j P_j.
TEST(LqScenario, TwoPlayerFileMatchesCoupledRiccatiEquations) {
  const Scenario s = LoadData("lq_game_double_integrators.json");
  ASSERT_EQ(s.players.size(), 2u);
  EXPECT_EQ(s.players[1].state_names, (std::vector<std::string>{"p", "v"}));

  const int K = 40;
  const double dt = 0.1;
  Matrix A = Matrix::Identity(4, 4);
  A(0, 1) = A(2, 3) = dt;
  Matrix B1 = Matrix::Zero(4, 1), B2 = Matrix::Zero(4, 1);
  B1 << dt * dt / 2, dt, 0, 0;
  B2 << 0, 0, dt * dt / 2, dt;
  // ½w (a − b)² has Hessian w [1 −1; −1 1] in (a, b).
  Matrix Q1 = Matrix::Zero(4, 4), Q2 = Matrix::Zero(4, 4);
  Q1(0, 0) = Q1(2, 2) = 1;
  Q1(0, 2) = Q1(2, 0) = -1;
  Q1(1, 1) = 0.1;
  Q2(2, 2) = 0.5;
  Q2(3, 3) = Q2(1, 1) = 0.2;
  Q2(1, 3) = Q2(3, 1) = -0.2;
  const double R1 = 1, R2 = 2;
  Vector x0(4);
  x0 << 0, 1, 2, 0;

  std::vector<Matrix> P1(K), P2(K);
  Matrix Z1 = Q1, Z2 = Q2;
  for (int k = K - 1; k >= 0; --k) {
    // The two gain equations stacked: [a11 a12; a21 a22] [P1; P2] = [B1ᵀZ1A; B2ᵀZ2A].
    Matrix lhs(2, 2), rhs(2, 4);
    lhs << R1 + (B1.transpose() * Z1 * B1)(0, 0), (B1.transpose() * Z1 * B2)(0, 0),
        (B2.transpose() * Z2 * B1)(0, 0), R2 + (B2.transpose() * Z2 * B2)(0, 0);
    rhs.row(0) = B1.transpose() * Z1 * A;
    rhs.row(1) = B2.transpose() * Z2 * A;
    const Matrix P = lhs.partialPivLu().solve(rhs);
    P1[k] = P.row(0);
    P2[k] = P.row(1);
    const Matrix F = A - B1 * P1[k] - B2 * P2[k];
    Z1 = Q1 + R1 * P1[k].transpose() * P1[k] + F.transpose() * Z1 * F;
    Z2 = Q2 + R2 * P2[k].transpose() * P2[k] + F.transpose() * Z2 * F;
  }

  const IlqResults results = SolveBaseline(s);
  ASSERT_TRUE(results.converged()) << results.message;
  Vector x = x0;
  for (int k = 0; k < K; ++k) {
    ASSERT_LT((results.trajectory.states.col(k) - x).norm(), 1e-8)
        << "k = " << k << ": " << results.trajectory.states.col(k).transpose() << " vs "
        << x.transpose();
    const double u1 = -(P1[k] * x)(0), u2 = -(P2[k] * x)(0);
    EXPECT_NEAR(results.trajectory.controls(0, k), u1, 1e-8) << "k = " << k;
    EXPECT_NEAR(results.trajectory.controls(1, k), u2, 1e-8) << "k = " << k;
    // The solver's feedback is the equilibrium's (the LQ step is exact for an LQ game).
    EXPECT_NEAR((results.feedback[k].row(0) - P1[k]).norm(), 0.0, 1e-8) << "k = " << k;
    EXPECT_NEAR((results.feedback[k].row(1) - P2[k]).norm(), 0.0, 1e-8) << "k = " << k;
    x = A * x + B1 * u1 + B2 * u2;
  }
  EXPECT_LT((results.trajectory.states.col(K) - x).norm(), 1e-8);
  // The game is coupled: each player's gain reads the other's state.
  EXPECT_GT(std::abs(P1[0](0, 2)), 1e-2);
  EXPECT_GT(std::abs(P2[0](0, 1)), 1e-2);
}

}  // namespace
}  // namespace flinq
