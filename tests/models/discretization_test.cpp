// SPDX-License-Identifier: BSD-3-Clause
// Euler and RK4 step maps: exact Jacobians, convergence order, and option validation.
#include "flinq/models/discretization.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <memory>
#include <random>
#include <string>
#include <tuple>

#include "flinq/core/check.hpp"
#include "flinq/models/car_6d.hpp"
#include "flinq/models/linear_dynamics.hpp"
#include "flinq/models/unicycle_4d.hpp"
#include "support/alloc_counter.hpp"
#include "support/finite_difference.hpp"
#include "support/random.hpp"

namespace flinq {
namespace {

using testing::CentralDifferences;
using testing::EntryBlocks;
using testing::MatchesPerBlock;
using testing::UniformVector;

std::shared_ptr<const ControlAffineDynamics> MakeModel(const std::string& name) {
  if (name == "Unicycle4D") return std::make_shared<Unicycle4D>();
  return std::make_shared<Car6D>(4.0);
}

Vector SampleState(std::mt19937& rng, const ControlAffineDynamics& model) {
  Vector x = UniformVector(rng, model.state_dim(), -3.0, 3.0);
  if (model.name() == "Car6D") x(Car6D::kPhi) = UniformVector(rng, 1, -1.0, 1.0)(0);
  return x;
}

Vector Integrate(const ControlAffineDynamics& model, const Discretization& discretization,
                 const Vector& x, const Vector& u) {
  StepWorkspace ws(model.state_dim(), model.input_dim());
  Vector x_next(model.state_dim());
  IntegrateStep(model, discretization, x, u, x_next, ws);
  return x_next;
}

using StepCase = std::tuple<std::string, Integrator, int>;

class StepJacobianTest : public ::testing::TestWithParam<StepCase> {
 protected:
  std::shared_ptr<const ControlAffineDynamics> model_ = MakeModel(std::get<0>(GetParam()));
  Discretization discretization_{0.1, std::get<1>(GetParam()), std::get<2>(GetParam())};
};

TEST_P(StepJacobianTest, MatchesFiniteDifferencesOfIntegrateStep) {
  const ControlAffineDynamics& model = *model_;
  const int n = model.state_dim(), m = model.input_dim();
  StepWorkspace ws(n, m);
  Vector x_next(n);
  Matrix A(n, n), B(n, m);
  std::mt19937 rng(1234);
  for (int p = 0; p < 10; ++p) {
    const Vector x = SampleState(rng, model);
    const Vector u = UniformVector(rng, m, -2.0, 2.0);
    LinearizeStep(model, discretization_, x, u, x_next, A, B, ws);
    const auto step_of_x = [&](const Vector& xs) {
      return Integrate(model, discretization_, xs, u);
    };
    const auto step_of_u = [&](const Vector& us) {
      return Integrate(model, discretization_, x, us);
    };
    EXPECT_TRUE(
        MatchesPerBlock(A, CentralDifferences(step_of_x, x), EntryBlocks(n), EntryBlocks(n)))
        << "A, point " << p;
    EXPECT_TRUE(
        MatchesPerBlock(B, CentralDifferences(step_of_u, u), EntryBlocks(n), EntryBlocks(m)))
        << "B, point " << p;
    EXPECT_EQ(x_next, Integrate(model, discretization_, x, u)) << "point " << p;
  }
}

TEST_P(StepJacobianTest, IntegrateStepAllowsAliasedOutput) {
  const ControlAffineDynamics& model = *model_;
  std::mt19937 rng(77);
  const Vector x = SampleState(rng, model);
  const Vector u = UniformVector(rng, model.input_dim(), -2.0, 2.0);
  StepWorkspace ws(model.state_dim(), model.input_dim());
  Vector x_inout = x;
  IntegrateStep(model, discretization_, x_inout, u, x_inout, ws);
  EXPECT_EQ(x_inout, Integrate(model, discretization_, x, u));
}

TEST_P(StepJacobianTest, StepsDoNotAllocate) {
  if (!testing::AllocationCountingEnabled()) GTEST_SKIP() << "allocation counting unavailable";
  const ControlAffineDynamics& model = *model_;
  const int n = model.state_dim(), m = model.input_dim();
  std::mt19937 rng(5);
  const Vector x = SampleState(rng, model);
  const Vector u = UniformVector(rng, m, -2.0, 2.0);
  StepWorkspace ws(n, m);
  Vector x_next(n);
  Matrix A(n, n), B(n, m);
  const std::size_t before = testing::AllocationCount();
  IntegrateStep(model, discretization_, x, u, x_next, ws);
  LinearizeStep(model, discretization_, x, u, x_next, A, B, ws);
  EXPECT_EQ(testing::AllocationCount(), before);
}

// Above about 20 states Eigen switches to blocked matrix products; they must stay on the stack.
TEST(StepAllocationTest, LargeLinearModelDoesNotAllocate) {
  if (!testing::AllocationCountingEnabled()) GTEST_SKIP() << "allocation counting unavailable";
  std::mt19937 rng(6);
  const int n = 40, m = 5;
  const LinearDynamics model = LinearDynamics::Continuous(testing::UniformMatrix(rng, n, n, -1, 1),
                                                          testing::UniformMatrix(rng, n, m, -1, 1));
  const Discretization discretization{0.1, Integrator::kRk4, 3};
  const Vector x = UniformVector(rng, n, -1.0, 1.0);
  const Vector u = UniformVector(rng, m, -1.0, 1.0);
  StepWorkspace ws(n, m);
  Vector x_next(n);
  Matrix A(n, n), B(n, m);
  const std::size_t before = testing::AllocationCount();
  IntegrateStep(model, discretization, x, u, x_next, ws);
  LinearizeStep(model, discretization, x, u, x_next, A, B, ws);
  EXPECT_EQ(testing::AllocationCount(), before);
}

std::string StepCaseName(const ::testing::TestParamInfo<StepCase>& param_info) {
  const auto& [model, integrator, substeps] = param_info.param;
  return model + (integrator == Integrator::kEuler ? "_Euler_" : "_Rk4_") +
         std::to_string(substeps) + "substeps";
}

INSTANTIATE_TEST_SUITE_P(Schemes, StepJacobianTest,
                         ::testing::Combine(::testing::Values("Unicycle4D", "Car6D"),
                                            ::testing::Values(Integrator::kEuler, Integrator::kRk4),
                                            ::testing::Values(1, 2)),
                         StepCaseName);

// Integrates the unicycle over 1 s with constant inputs, one scheme step per dt.
Vector RolloutUnicycle(Integrator integrator, double dt) {
  const Unicycle4D model;
  const Discretization discretization{dt, integrator, 1};
  StepWorkspace ws(4, 2);
  Vector x(4), u(2);
  x << 0.5, -1.0, 0.3, 1.5;
  u << 0.8, 0.4;
  const int steps = static_cast<int>(std::lround(1.0 / dt));
  for (int k = 0; k < steps; ++k) IntegrateStep(model, discretization, x, u, x, ws);
  return x;
}

double ErrorRatio(Integrator integrator, double dt) {
  const Vector reference = RolloutUnicycle(Integrator::kRk4, dt / 64.0);
  const double coarse = (RolloutUnicycle(integrator, dt) - reference).norm();
  const double fine = (RolloutUnicycle(integrator, dt / 2.0) - reference).norm();
  return coarse / fine;
}

TEST(DiscretizationOrderTest, Rk4IsFourthOrder) {
  const double ratio = ErrorRatio(Integrator::kRk4, 0.1);
  EXPECT_GT(ratio, 12.0);
  EXPECT_LT(ratio, 20.0);
}

TEST(DiscretizationOrderTest, EulerIsFirstOrder) {
  const double ratio = ErrorRatio(Integrator::kEuler, 0.1);
  EXPECT_GT(ratio, 1.7);
  EXPECT_LT(ratio, 2.3);
}

TEST(DiscretizationExactnessTest, Rk4IsExactZohForDoubleIntegrator) {
  Matrix A(2, 2), B(2, 1);
  A << 0.0, 1.0, 0.0, 0.0;
  B << 0.0, 1.0;
  const LinearDynamics model = LinearDynamics::Continuous(A, B);
  const double dt = 0.1;
  Matrix Ad(2, 2), Bd(2, 1);
  Ad << 1.0, dt, 0.0, 1.0;
  Bd << 0.5 * dt * dt, dt;
  StepWorkspace ws(2, 1);
  std::mt19937 rng(11);
  for (const int substeps : {1, 2}) {
    const Discretization discretization{dt, Integrator::kRk4, substeps};
    Vector x_next(2);
    Matrix A_step(2, 2), B_step(2, 1);
    const Vector x = UniformVector(rng, 2, -2.0, 2.0);
    const Vector u = UniformVector(rng, 1, -2.0, 2.0);
    LinearizeStep(model, discretization, x, u, x_next, A_step, B_step, ws);
    EXPECT_LT((A_step - Ad).cwiseAbs().maxCoeff(), 1e-12) << substeps << " substeps";
    EXPECT_LT((B_step - Bd).cwiseAbs().maxCoeff(), 1e-12) << substeps << " substeps";
    const Vector expected = Ad * x + Bd * u;
    EXPECT_LT((Integrate(model, discretization, x, u) - expected).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LT((x_next - expected).cwiseAbs().maxCoeff(), 1e-12);
  }
}

TEST(StepWorkspaceTest, SizesEveryBuffer) {
  const StepWorkspace ws(6, 2);
  for (int s = 0; s < 4; ++s) {
    EXPECT_EQ(ws.k[s].size(), 6);
    EXPECT_EQ(ws.kx[s].rows(), 6);
    EXPECT_EQ(ws.kx[s].cols(), 6);
    EXPECT_EQ(ws.ku[s].rows(), 6);
    EXPECT_EQ(ws.ku[s].cols(), 2);
  }
  EXPECT_EQ(ws.stage_x.size(), 6);
  EXPECT_EQ(ws.x_sub.size(), 6);
  for (const Matrix* m : {&ws.fx, &ws.A_sub, &ws.A_tmp}) {
    EXPECT_EQ(m->rows(), 6);
    EXPECT_EQ(m->cols(), 6);
  }
  for (const Matrix* m : {&ws.fu, &ws.B_sub, &ws.B_tmp}) {
    EXPECT_EQ(m->rows(), 6);
    EXPECT_EQ(m->cols(), 2);
  }
}

// Returns what() of the InvalidArgument thrown by Validate(), or "" when it accepts.
std::string ValidationMessage(const Discretization& discretization) {
  try {
    discretization.Validate();
  } catch (const InvalidArgument& e) {
    return e.what();
  }
  return "";
}

TEST(DiscretizationValidateTest, RejectsBadFields) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  for (const double dt : {0.0, -0.1, nan, inf}) {
    EXPECT_NE(ValidationMessage({dt, Integrator::kRk4, 1}).find("dt"), std::string::npos)
        << "dt = " << dt;
  }
  for (const int substeps : {0, -3}) {
    EXPECT_NE(ValidationMessage({0.1, Integrator::kEuler, substeps}).find("substeps"),
              std::string::npos)
        << "substeps = " << substeps;
  }
  EXPECT_THROW((Discretization{0.0, Integrator::kRk4, 1}.Validate()), InvalidArgument);
  EXPECT_NO_THROW(Discretization{}.Validate());
  EXPECT_NO_THROW((Discretization{0.05, Integrator::kEuler, 4}.Validate()));
}

}  // namespace
}  // namespace flinq
