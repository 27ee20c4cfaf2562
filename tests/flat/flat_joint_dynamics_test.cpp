// SPDX-License-Identifier: BSD-3-Clause
// The joint flat system: its constant step is the exact image of the nonlinear dynamics
// under the linearizing control, singular states are named, non-flat models are refused.
#include "flinq/flat/flat_joint_dynamics.hpp"

#include <gtest/gtest.h>

#include <random>

#include "flinq/core/check.hpp"
#include "flinq/flat/flat_car_6d.hpp"
#include "flinq/flat/flat_unicycle_4d.hpp"
#include "support/random.hpp"
#include "support/sparsity.hpp"

namespace flinq {
namespace {

std::shared_ptr<FlatJointDynamics> CarAndPedestrian(double dt) {
  return std::make_shared<FlatJointDynamics>(
      std::vector<std::shared_ptr<const FlatModel>>{std::make_shared<FlatCar6D>(4.0),
                                                    std::make_shared<FlatUnicycle4D>()},
      dt);
}

/// Integrates player i's nonlinear model under u(x, z) with z held for `duration`.
Vector IntegrateNonlinear(const FlatModel& model, Vector x, const Vector& z, double duration) {
  const int steps = 4000;
  const double h = duration / steps;
  Vector u(model.input_dim()), k1(x.size()), k2(x.size()), k3(x.size()), k4(x.size());
  auto f = [&](const Vector& s, Vector& out) {
    model.LinearizingControl(s, z, u);
    model.dynamics().Evaluate(s, u, out);
  };
  for (int n = 0; n < steps; ++n) {
    f(x, k1);
    f(x + 0.5 * h * k1, k2);
    f(x + 0.5 * h * k2, k3);
    f(x + h * k3, k4);
    x += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
  }
  return x;
}

TEST(FlatJointDynamics, StepIsTheNonlinearFlowUnderTheLinearizingControl) {
  const double dt = 0.2;
  const auto flat = CarAndPedestrian(dt);
  const GameDims& d = flat->dims();
  std::mt19937 rng(8);
  auto data = flat->CreateData();
  for (int sample = 0; sample < 5; ++sample) {
    Vector x(d.nx());
    x << testing::UniformVector(rng, 2, -5, 5), 0.7 * sample, 0.2, 6.0, 0.5,
        testing::UniformVector(rng, 2, -5, 5), -0.9 * sample, 1.3;
    const Vector z = testing::UniformVector(rng, d.nu(), -1.0, 1.0);
    Vector xi(d.nx()), xi_next(d.nx());
    flat->ToFlatState(x, xi);
    flat->Step(xi, z, xi_next, *data);
    for (int i = 0; i < 2; ++i) {
      const int o = d.state_offset(i), n = d.state_dim(i);
      const Vector x_end =
          IntegrateNonlinear(flat->player(i), x.segment(o, n), z.segment(d.input_offset(i), 2), dt);
      Vector xi_end(n);
      flat->player(i).ToFlatState(x_end, xi_end);
      EXPECT_LT((xi_end - xi_next.segment(o, n)).cwiseAbs().maxCoeff(), 1e-8) << "player " << i;
    }
  }
}

TEST(FlatJointDynamics, LinearizationIsConstantAndBlockDiagonal) {
  const auto flat = CarAndPedestrian(0.1);
  const GameDims& d = flat->dims();
  EXPECT_TRUE(flat->is_linear());
  auto data = flat->CreateData();
  Matrix A(d.nx(), d.nx()), B(d.nx(), d.nu());
  flat->Linearize(Vector::Ones(d.nx()), Vector::Ones(d.nu()), A, B, *data);
  EXPECT_EQ(A, flat->A());
  EXPECT_EQ(B, flat->B());
  testing::ExpectWithinSparsity(flat->sparsity(), d, A, B);
  EXPECT_TRUE(A.block(0, 6, 6, 4).isZero(0.0));
  EXPECT_TRUE(B.block(0, 2, 6, 2).isZero(0.0));
  // Car chain p ← v ← a ← z: p gains dt³/6 z.
  EXPECT_NEAR(B(0, 0), 0.1 * 0.1 * 0.1 / 6.0, 1e-15);
  EXPECT_NEAR(A(0, 4), 0.1 * 0.1 / 2.0, 1e-15);
  // Pedestrian chain p ← v ← z.
  EXPECT_NEAR(B(6 + 1, 2 + 1), 0.1 * 0.1 / 2.0, 1e-15);
}

TEST(FlatJointDynamics, RoundTripsJointStatesAndInputs) {
  const auto flat = CarAndPedestrian(0.1);
  const GameDims& d = flat->dims();
  Vector x(d.nx()), xi(d.nx()), back(d.nx());
  x << 1.0, 2.0, 3.0, 0.1, 7.0, -0.5, -3.0, 4.0, 0.0, 1.2;
  flat->ToFlatState(x, xi);
  flat->FromFlatState(xi, back);
  EXPECT_LT((back - x).cwiseAbs().maxCoeff(), 1e-12);
  const Vector u = (Vector(4) << 0.1, -0.2, 0.3, 0.4).finished();
  Vector z(4), u_back(4);
  flat->FlatInputs(x, u, z);
  flat->LinearizingControls(xi, z, u_back);
  EXPECT_LT((u_back - u).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(FlatJointDynamics, NamesTheSingularPlayer) {
  const auto flat = CarAndPedestrian(0.1);
  Vector xi = Vector::Ones(10);
  xi(8) = 0.0;  // the pedestrian stands still
  xi(9) = 0.0;
  std::string reason;
  EXPECT_FALSE(flat->IsAdmissible(xi, &reason));
  EXPECT_NE(reason.find("player 1 (FlatUnicycle4D)"), std::string::npos) << reason;
  EXPECT_NE(reason.find("speed"), std::string::npos) << reason;
  EXPECT_TRUE(flat->IsAdmissible(Vector::Ones(10)));
}

TEST(FlatJointDynamics, RefusesAnEmptyListOrABadStep) {
  EXPECT_THROW(FlatJointDynamics({}, 0.1), InvalidArgument);
  EXPECT_THROW(FlatJointDynamics({std::make_shared<FlatUnicycle4D>()}, 0.0), InvalidArgument);
}

}  // namespace
}  // namespace flinq
