// SPDX-License-Identifier: BSD-3-Clause
// Analytic Jacobians and control-affine structure of the single-player models.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <memory>
#include <random>
#include <string>

#include "flinq/core/check.hpp"
#include "flinq/models/car_6d.hpp"
#include "flinq/models/linear_dynamics.hpp"
#include "flinq/models/unicycle_4d.hpp"
#include "support/expect_invalid.hpp"
#include "support/finite_difference.hpp"
#include "support/random.hpp"

namespace flinq {
namespace {

using testing::ThrownMessage;

using testing::CentralDifferences;
using testing::EntryBlocks;
using testing::MatchesPerBlock;
using testing::RelativeError;
using testing::UniformMatrix;
using testing::UniformScalar;
using testing::UniformVector;

constexpr int kNumPoints = 20;
constexpr double kAffineTol = 1e-12;

struct ModelCase {
  std::string label;
  std::function<std::shared_ptr<const ControlAffineDynamics>()> make;
  // Draws a state inside the model's domain (the car's steering stays away from ±π/2).
  std::function<Vector(std::mt19937&, int)> sample_state;
};

Vector SampleBox(std::mt19937& rng, int n) { return UniformVector(rng, n, -3.0, 3.0); }

Vector SampleCarState(std::mt19937& rng, int n) {
  Vector x = UniformVector(rng, n, -3.0, 3.0);
  x(Car6D::kPhi) = UniformScalar(rng, -1.2, 1.2);
  return x;
}

std::shared_ptr<const ControlAffineDynamics> MakeRandomLinear() {
  std::mt19937 rng(7);
  return std::make_shared<LinearDynamics>(LinearDynamics::Continuous(
      UniformMatrix(rng, 5, 5, -1.0, 1.0), UniformMatrix(rng, 5, 3, -1.0, 1.0)));
}

std::string ModelCaseName(const ::testing::TestParamInfo<ModelCase>& param_info) {
  return param_info.param.label;
}

class DynamicsJacobianTest : public ::testing::TestWithParam<ModelCase> {};

TEST_P(DynamicsJacobianTest, LinearizeMatchesFiniteDifferences) {
  const auto model = GetParam().make();
  const int n = model->state_dim(), m = model->input_dim();
  std::mt19937 rng(20240611);
  Matrix fx(n, n), fu(n, m);
  for (int p = 0; p < kNumPoints; ++p) {
    const Vector x = GetParam().sample_state(rng, n);
    const Vector u = UniformVector(rng, m, -2.0, 2.0);
    model->Linearize(x, u, fx, fu);
    const auto f_of_x = [&](const Vector& xs) {
      Vector xdot(n);
      model->Evaluate(xs, u, xdot);
      return xdot;
    };
    const auto f_of_u = [&](const Vector& us) {
      Vector xdot(n);
      model->Evaluate(x, us, xdot);
      return xdot;
    };
    EXPECT_TRUE(MatchesPerBlock(fx, CentralDifferences(f_of_x, x), EntryBlocks(n), EntryBlocks(n)))
        << "f_x, point " << p;
    EXPECT_TRUE(MatchesPerBlock(fu, CentralDifferences(f_of_u, u), EntryBlocks(n), EntryBlocks(m)))
        << "f_u, point " << p;
  }
}

TEST_P(DynamicsJacobianTest, EvaluateIsDriftPlusInputMatrixTimesInput) {
  const auto model = GetParam().make();
  const int n = model->state_dim(), m = model->input_dim();
  std::mt19937 rng(99);
  Vector f(n), xdot(n);
  Matrix g(n, m), fx(n, n), fu(n, m);
  for (int p = 0; p < kNumPoints; ++p) {
    const Vector x = GetParam().sample_state(rng, n);
    const Vector u = UniformVector(rng, m, -2.0, 2.0);
    model->Drift(x, f);
    model->InputMatrix(x, g);
    model->Evaluate(x, u, xdot);
    EXPECT_LT(RelativeError(xdot, f + g * u), kAffineTol) << "point " << p;
    model->Linearize(x, u, fx, fu);
    EXPECT_EQ(fu, g) << "point " << p;
  }
}

// The linearization's one-call form gives the two calls' values exactly (the RK4 Jacobians use
// it), also into outputs with stale entries and into blocks of larger matrices.
TEST_P(DynamicsJacobianTest, EvaluateAndLinearizeEqualsTheTwoCalls) {
  const auto model = GetParam().make();
  const int n = model->state_dim(), m = model->input_dim();
  std::mt19937 rng(31);
  Vector xdot(n), xdot_both(n);
  Matrix fx(n, n), fu(n, m);
  Matrix fx_both = Matrix::Constant(n + 2, n + 1, 7.0), fu_both = Matrix::Constant(n + 1, m, 7.0);
  for (int p = 0; p < kNumPoints; ++p) {
    const Vector x = GetParam().sample_state(rng, n);
    const Vector u = UniformVector(rng, m, -2.0, 2.0);
    model->Evaluate(x, u, xdot);
    model->Linearize(x, u, fx, fu);
    xdot_both.setConstant(7.0);
    fx_both.topLeftCorner(n, n).setConstant(7.0);
    fu_both.topRows(n).setConstant(7.0);
    model->EvaluateAndLinearize(x, u, xdot_both, fx_both.topLeftCorner(n, n), fu_both.topRows(n));
    EXPECT_EQ(xdot_both, xdot) << "point " << p;
    EXPECT_EQ(Matrix(fx_both.topLeftCorner(n, n)), fx) << "point " << p;
    EXPECT_EQ(Matrix(fu_both.topRows(n)), fu) << "point " << p;
    EXPECT_EQ(fx_both(n + 1, 0), 7.0) << "wrote outside fx, point " << p;
    EXPECT_EQ(fu_both(n, 0), 7.0) << "wrote outside fu, point " << p;
  }
}

// fx·m at fixed sizes into a fixed-size map, as the RK4 stage Jacobians multiply when a model
// has no own product (Eigen may sum otherwise for other destinations).
template <int N, int C>
Matrix FixedSizeProduct(const Matrix& fx, const Matrix& m) {
  Matrix product(N, C);
  Eigen::Map<Eigen::Matrix<double, N, C>>(product.data()).noalias() =
      Eigen::Map<const Eigen::Matrix<double, N, N>>(fx.data()) *
      Eigen::Map<const Eigen::Matrix<double, N, C>>(m.data());
  return product;
}
Matrix ReferenceProduct(const Matrix& fx, const Matrix& m) {
  const int n = static_cast<int>(fx.rows()), c = static_cast<int>(m.cols());
  if (n == 6 && c == 6) return FixedSizeProduct<6, 6>(fx, m);
  if (n == 6 && c == 2) return FixedSizeProduct<6, 2>(fx, m);
  if (n == 4 && c == 4) return FixedSizeProduct<4, 4>(fx, m);
  if (n == 4 && c == 2) return FixedSizeProduct<4, 2>(fx, m);
  return fx * m;
}

// A model's own fx·m (the RK4 stage Jacobians' products) is the fixed-size Eigen product bit
// for bit: it fails when the model skips an entry Linearize writes or sums in another order.
TEST_P(DynamicsJacobianTest, MultiplyStateJacobianIsTheDenseProduct) {
  const auto model = GetParam().make();
  const int n = model->state_dim(), m = model->input_dim();
  std::mt19937 rng(57);
  Matrix fx(n, n), fu(n, m);
  for (int p = 0; p < kNumPoints; ++p) {
    const Vector x = GetParam().sample_state(rng, n);
    const Vector u = UniformVector(rng, m, -2.0, 2.0);
    model->Linearize(x, u, fx, fu);
    for (const int cols : {n, m}) {
      const Matrix factor = UniformMatrix(rng, n, cols, -5.0, 5.0);
      Matrix out = Matrix::Constant(n, cols, 7.0);
      if (!model->MultiplyStateJacobian(fx.data(), factor.data(), cols, out.data())) {
        EXPECT_EQ(out, Matrix::Constant(n, cols, 7.0)) << "wrote though it declined";
        continue;
      }
      const Matrix reference = ReferenceProduct(fx, factor);
      EXPECT_EQ(out, reference) << "point " << p << ", " << cols << " columns";
    }
  }
}

TEST_P(DynamicsJacobianTest, NamesMatchDimensions) {
  const auto model = GetParam().make();
  EXPECT_EQ(static_cast<int>(model->state_names().size()), model->state_dim());
  EXPECT_EQ(static_cast<int>(model->input_names().size()), model->input_dim());
  EXPECT_FALSE(model->name().empty());
}

INSTANTIATE_TEST_SUITE_P(
    Models, DynamicsJacobianTest,
    ::testing::Values(
        ModelCase{"Unicycle4D", [] { return std::make_shared<Unicycle4D>(); }, SampleBox},
        ModelCase{"Car6D_L4", [] { return std::make_shared<Car6D>(4.0); }, SampleCarState},
        ModelCase{"Car6D_L2_5", [] { return std::make_shared<Car6D>(2.5); }, SampleCarState},
        ModelCase{"LinearContinuous", MakeRandomLinear, SampleBox}),
    ModelCaseName);

TEST(Unicycle4DTest, KnownValue) {
  const Unicycle4D model;
  Vector x(4), u(2), xdot(4), expected(4);
  x << 1.0, -2.0, 0.0, 2.0;
  u << 0.3, -0.5;
  model.Evaluate(x, u, xdot);
  expected << 2.0, 0.0, 0.3, -0.5;
  EXPECT_LT((xdot - expected).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_EQ(model.state_names(), (std::vector<std::string>{"px", "py", "theta", "v"}));
  EXPECT_EQ(model.input_names(), (std::vector<std::string>{"omega", "accel"}));
}

TEST(Car6DTest, KnownValue) {
  const Car6D model(4.0);
  Vector x(6), u(2), xdot(6), expected(6);
  x << 0.0, 0.0, kPi / 2.0, kPi / 4.0, 2.0, 0.7;
  u << -0.1, 0.4;
  model.Evaluate(x, u, xdot);
  // θ̇ = (v/L) tan φ = (2/4)·1.
  expected << 0.0, 2.0, 0.5, -0.1, 0.7, 0.4;
  EXPECT_LT((xdot - expected).cwiseAbs().maxCoeff(), 1e-14);
  EXPECT_DOUBLE_EQ(model.inter_axle_length(), 4.0);
  EXPECT_EQ(model.state_dim(), 6);
  EXPECT_EQ(model.input_dim(), 2);
}

TEST(Car6DTest, RejectsInvalidLength) {
  EXPECT_THROW(Car6D(0.0), InvalidArgument);
  EXPECT_THROW(Car6D(-1.0), InvalidArgument);
  EXPECT_THROW(Car6D{std::numeric_limits<double>::quiet_NaN()}, InvalidArgument);
  EXPECT_THROW(Car6D{std::numeric_limits<double>::infinity()}, InvalidArgument);
  EXPECT_NO_THROW(Car6D(2.5));
}

TEST(LinearDynamicsTest, ContinuousRejectsBadShapes) {
  const Matrix A = Matrix::Identity(3, 3);
  const Matrix B = Matrix::Ones(3, 2);
  EXPECT_NE(ThrownMessage([&] { LinearDynamics::Continuous(Matrix::Ones(3, 2), B); }).find("A"),
            std::string::npos);
  EXPECT_NE(ThrownMessage([&] { LinearDynamics::Continuous(A, Matrix::Ones(2, 2)); }).find("B"),
            std::string::npos);
  EXPECT_NE(ThrownMessage([&] { LinearDynamics::Continuous(Matrix(0, 0), B); }).find("A"),
            std::string::npos);
  EXPECT_NE(ThrownMessage([&] { LinearDynamics::Continuous(A, Matrix(3, 0)); }).find("B"),
            std::string::npos);
  Matrix A_nan = A;
  A_nan(1, 2) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(ThrownMessage([&] { LinearDynamics::Continuous(A_nan, B); }).find("A"),
            std::string::npos);
  Matrix B_inf = B;
  B_inf(0, 1) = std::numeric_limits<double>::infinity();
  EXPECT_NE(ThrownMessage([&] { LinearDynamics::Continuous(A, B_inf); }).find("B"),
            std::string::npos);
}

TEST(LinearDynamicsTest, ContinuousAccessorsAndNames) {
  std::mt19937 rng(3);
  const Matrix A = UniformMatrix(rng, 3, 3, -1.0, 1.0);
  const Matrix B = UniformMatrix(rng, 3, 2, -1.0, 1.0);
  const LinearDynamics model = LinearDynamics::Continuous(A, B);
  EXPECT_FALSE(model.is_discrete());
  EXPECT_EQ(model.discrete_dt(), 0.0);
  EXPECT_EQ(model.A(), A);
  EXPECT_EQ(model.B(), B);
  EXPECT_EQ(model.state_names(), (std::vector<std::string>{"x0", "x1", "x2"}));
  EXPECT_EQ(model.input_names(), (std::vector<std::string>{"u0", "u1"}));
}

TEST(LinearDynamicsTest, DiscreteKeepsPairAndExposesEulerEquivalent) {
  std::mt19937 rng(5);
  const Matrix Ad = UniformMatrix(rng, 4, 4, -1.0, 1.0);
  const Matrix Bd = UniformMatrix(rng, 4, 2, -1.0, 1.0);
  const double dt = 0.25;
  const LinearDynamics model = LinearDynamics::Discrete(Ad, Bd, dt);
  EXPECT_TRUE(model.is_discrete());
  EXPECT_EQ(model.discrete_dt(), dt);
  EXPECT_EQ(model.discrete_A(), Ad);
  EXPECT_EQ(model.discrete_B(), Bd);
  EXPECT_LT(RelativeError(model.A(), (Ad - Matrix::Identity(4, 4)) / dt), 1e-15);
  EXPECT_LT(RelativeError(model.B(), Bd / dt), 1e-15);
}

TEST(LinearDynamicsTest, DiscreteRejectsBadDt) {
  const Matrix A = Matrix::Identity(2, 2);
  const Matrix B = Matrix::Ones(2, 1);
  for (const double dt : {0.0, -0.1, std::numeric_limits<double>::quiet_NaN(),
                          std::numeric_limits<double>::infinity()}) {
    EXPECT_NE(ThrownMessage([&] { LinearDynamics::Discrete(A, B, dt); }).find("dt"),
              std::string::npos)
        << "dt = " << dt;
  }
  EXPECT_NE(ThrownMessage([&] { LinearDynamics::Discrete(A, Matrix::Ones(3, 1), 0.1); }).find("B"),
            std::string::npos);
}

}  // namespace
}  // namespace flinq
