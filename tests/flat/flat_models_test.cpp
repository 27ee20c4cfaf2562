// SPDX-License-Identifier: BSD-3-Clause
// Feedback linearization of the unicycle and the car: map round trips, the closed loop against
// the integrator chain, derivatives against finite differences, singularities, no allocation.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <memory>
#include <ostream>
#include <random>
#include <string>
#include <vector>

#include "flinq/core/check.hpp"
#include "flinq/flat/flat_car_6d.hpp"
#include "flinq/flat/flat_unicycle_4d.hpp"
#include "flinq/models/car_6d.hpp"
#include "flinq/models/unicycle_4d.hpp"
#include "support/alloc_counter.hpp"
#include "support/finite_difference.hpp"
#include "support/random.hpp"

namespace flinq {
namespace {

using testing::CentralDifferences;
using testing::DifferenceJacobian;
using testing::EntryBlocks;
using testing::MatchesPerBlock;
using testing::RelativeError;
using testing::Rounding;
using testing::UniformScalar;
using testing::UniformVector;

constexpr int kNumPoints = 24;
constexpr double kRoundTripTol = 1e-10;
constexpr double kClosedLoopTol = 1e-6;

// The maps compute θ = atan2(…) and use cos θ, sin θ: near the axis headings small entries
// arise by cancellation and carry the rounding of the largest ones.
DifferenceJacobian Differences(const std::function<Vector(const Vector&)>& f, const Vector& at) {
  return CentralDifferences(f, at, Rounding::kOfLargestEntry);
}

double WrapAngle(double angle) { return std::remainder(angle, 2.0 * kPi); }

// Headings 0, π/2, π, −π/2 exactly (where the reference's φ formula fails), then random.
std::vector<double> Headings(std::mt19937& rng, int count) {
  std::vector<double> headings = {0.0, 0.5 * kPi, kPi, -0.5 * kPi};
  while (static_cast<int>(headings.size()) < count)
    headings.push_back(UniformScalar(rng, -kPi, kPi));
  return headings;
}

struct FlatCase {
  std::string label;
  std::function<std::shared_ptr<const FlatModel>()> make;
  // A nonsingular state x with the given heading and a speed in [min_speed, 15].
  std::function<Vector(std::mt19937&, double heading, double min_speed)> sample_state;
  int theta_index;
};

void PrintTo(const FlatCase& c, std::ostream* os) { *os << c.label; }

Vector SampleUnicycleState(std::mt19937& rng, double heading, double min_speed) {
  Vector x(4);
  x << UniformScalar(rng, -10.0, 10.0), UniformScalar(rng, -10.0, 10.0), heading,
      UniformScalar(rng, min_speed, 15.0);
  return x;
}

Vector SampleCarState(std::mt19937& rng, double heading, double min_speed) {
  Vector x(6);
  x << UniformScalar(rng, -10.0, 10.0), UniformScalar(rng, -10.0, 10.0), heading,
      UniformScalar(rng, -1.0, 1.0), UniformScalar(rng, min_speed, 15.0),
      UniformScalar(rng, -3.0, 3.0);
  return x;
}

std::vector<FlatCase> FlatCases() {
  return {
      {"FlatUnicycle4D", [] { return std::make_shared<FlatUnicycle4D>(); }, SampleUnicycleState,
       Unicycle4D::kTheta},
      {"FlatCar6D", [] { return std::make_shared<FlatCar6D>(); }, SampleCarState, Car6D::kTheta},
      // A second length, so that L is not silently hard-coded anywhere.
      {"FlatCar6DShort", [] { return std::make_shared<FlatCar6D>(2.5); }, SampleCarState,
       Car6D::kTheta},
  };
}

std::string FlatCaseName(const ::testing::TestParamInfo<FlatCase>& param_info) {
  return param_info.param.label;
}

class FlatModelTest : public ::testing::TestWithParam<FlatCase> {
 protected:
  void SetUp() override {
    model_ = GetParam().make();
    n_ = model_->state_dim();
    k_ = model_->input_dim();
  }

  Vector ToFlat(const Vector& x) const {
    Vector xi(n_);
    model_->ToFlatState(x, xi);
    return xi;
  }
  Vector FromFlat(const Vector& xi) const {
    Vector x(n_);
    model_->FromFlatState(xi, x);
    return x;
  }
  Vector Control(const Vector& x, const Vector& z) const {
    Vector u(k_);
    model_->LinearizingControl(x, z, u);
    return u;
  }
  Vector Input(const Vector& x, const Vector& u) const {
    Vector z(k_);
    model_->FlatInput(x, u, z);
    return z;
  }
  Vector StateDerivative(const Vector& x, const Vector& u) const {
    Vector xdot(n_);
    model_->dynamics().Evaluate(x, u, xdot);
    return xdot;
  }
  // λ(ξ) with θ unwrapped next to `theta_ref`, so finite differences never cross atan2's cut.
  Vector FromFlatNear(const Vector& xi, double theta_ref) const {
    Vector x = FromFlat(xi);
    const int t = GetParam().theta_index;
    x(t) = theta_ref + WrapAngle(x(t) - theta_ref);
    return x;
  }
  FlatMapDerivatives Derivatives(const Vector& xi, const Vector& z) const {
    FlatMapDerivatives d = model_->CreateMapDerivatives();
    model_->MapDerivatives(xi, z, d);
    return d;
  }
  // Compares states, θ modulo 2π.
  double StateError(const Vector& a, const Vector& b) const {
    Vector diff = a - b;
    const int t = GetParam().theta_index;
    diff(t) = WrapAngle(diff(t));
    return diff.cwiseAbs().maxCoeff() / std::max(1.0, b.cwiseAbs().maxCoeff());
  }
  // The integrator chain ξ̇ = (ṗ, p̈, …, z): each derivative block shifts up by one.
  Vector ChainDerivative(const Vector& xi, const Vector& z) const {
    Vector xi_dot(n_);
    xi_dot.head(n_ - 2) = xi.tail(n_ - 2);
    xi_dot.tail(2) = z;
    return xi_dot;
  }
  // Exact solution of the chain under constant z, block d = 0…r−1:
  // Σ_{j=d}^{r−1} ξ_j t^(j−d)/(j−d)! + z t^(r−d)/(r−d)!, with ξ_j the j-th derivative block.
  Vector ChainSolution(const Vector& xi, const Vector& z, double t) const {
    const int r = model_->relative_degree();
    Vector out = Vector::Zero(n_);
    for (int d = 0; d < r; ++d) {
      double factor = 1.0;  // t^(j−d)/(j−d)!
      for (int j = d; j <= r; ++j) {
        const Vector block = j < r ? Vector(xi.segment(2 * j, 2)) : z;
        out.segment(2 * d, 2) += factor * block;
        factor *= t / (j - d + 1);
      }
    }
    return out;
  }

  std::shared_ptr<const FlatModel> model_;
  int n_ = 0, k_ = 0;
};

TEST_P(FlatModelTest, DimensionsMatchTheIntegratorChain) {
  EXPECT_EQ(n_, 2 * model_->relative_degree());
  EXPECT_EQ(k_, 2);
  EXPECT_EQ(model_->name().rfind("Flat", 0), 0u);
  EXPECT_NE(model_->name().find(model_->dynamics().name()), std::string::npos);
  const FlatMapDerivatives d = model_->CreateMapDerivatives();
  EXPECT_EQ(d.x.size(), n_);
  EXPECT_EQ(d.u.size(), k_);
  EXPECT_EQ(d.dx_dxi.rows(), n_);
  EXPECT_EQ(d.dx_dxi.cols(), n_);
  EXPECT_EQ(d.du_dxi.rows(), k_);
  EXPECT_EQ(d.du_dxi.cols(), n_);
  EXPECT_EQ(d.du_dz.rows(), k_);
  EXPECT_EQ(d.du_dz.cols(), k_);
  ASSERT_EQ(static_cast<int>(d.d2x_dxi2.size()), n_);
  ASSERT_EQ(static_cast<int>(d.d2u_dxi2.size()), k_);
  ASSERT_EQ(static_cast<int>(d.d2u_dzdxi.size()), k_);
  for (const Matrix& h : d.d2x_dxi2) EXPECT_TRUE(h.rows() == n_ && h.cols() == n_ && h.isZero(0));
  for (int q = 0; q < k_; ++q) {
    EXPECT_TRUE(d.d2u_dxi2[q].rows() == n_ && d.d2u_dxi2[q].cols() == n_);
    EXPECT_TRUE(d.d2u_dzdxi[q].rows() == k_ && d.d2u_dzdxi[q].cols() == n_);
  }
}

TEST_P(FlatModelTest, StateRoundTrips) {
  std::mt19937 rng(101);
  for (double heading : Headings(rng, kNumPoints)) {
    const Vector x = GetParam().sample_state(rng, heading, 0.5);
    EXPECT_LT(StateError(FromFlat(ToFlat(x)), x), kRoundTripTol) << "x = " << x.transpose();

    Vector xi(n_);
    xi.head(2) = UniformVector(rng, 2, -10.0, 10.0);
    const double speed = UniformScalar(rng, 0.5, 15.0);
    xi.segment(2, 2) << speed * std::cos(heading), speed * std::sin(heading);
    xi.tail(n_ - 4) = UniformVector(rng, n_ - 4, -20.0, 20.0);
    EXPECT_LT(RelativeError(ToFlat(FromFlat(xi)), xi), kRoundTripTol) << "xi = " << xi.transpose();
  }
}

TEST_P(FlatModelTest, RegularAtAxisAlignedHeadings) {
  // The reference's steering formula divides by sinθ; ours must be finite and exact here.
  std::mt19937 rng(102);
  for (double heading : {0.0, 0.5 * kPi, kPi, -0.5 * kPi, -kPi}) {
    const Vector x = GetParam().sample_state(rng, heading, 0.5);
    const Vector back = FromFlat(ToFlat(x));
    ASSERT_TRUE(back.allFinite()) << "heading " << heading;
    EXPECT_LT(StateError(back, x), kRoundTripTol) << "heading " << heading;
  }
}

TEST_P(FlatModelTest, InputRoundTrips) {
  std::mt19937 rng(103);
  for (double heading : Headings(rng, kNumPoints)) {
    const Vector x = GetParam().sample_state(rng, heading, 0.5);
    const Vector u = UniformVector(rng, k_, -2.0, 2.0);
    const Vector z = UniformVector(rng, k_, -5.0, 5.0);
    EXPECT_LT(RelativeError(Control(x, Input(x, u)), u), kRoundTripTol) << "x = " << x.transpose();
    EXPECT_LT(RelativeError(Input(x, Control(x, z)), z), kRoundTripTol) << "x = " << x.transpose();
  }
}

TEST_P(FlatModelTest, DecouplingTimesLinearizingControlIsIdentity) {
  std::mt19937 rng(104);
  Matrix M(k_, k_);
  Vector m(k_);
  for (double heading : Headings(rng, kNumPoints)) {
    const Vector x = GetParam().sample_state(rng, heading, 0.5);
    model_->Decoupling(x, M, m);
    // u is affine in z: its columns at the unit vectors, minus u(x, 0), form M⁻¹.
    Matrix M_inverse(k_, k_);
    const Vector u0 = Control(x, Vector::Zero(k_));
    for (int c = 0; c < k_; ++c) M_inverse.col(c) = Control(x, Vector::Unit(k_, c)) - u0;
    EXPECT_LT(RelativeError(M * M_inverse, Matrix::Identity(k_, k_)), kRoundTripTol);
    EXPECT_LT(RelativeError(Control(x, m), Vector::Zero(k_)), kRoundTripTol);
    EXPECT_LT(RelativeError(Derivatives(ToFlat(x), u0).du_dz, M_inverse), kRoundTripTol);
  }
}

TEST_P(FlatModelTest, DecouplingIsTheTopDerivativeAlongTheDynamics) {
  // d/dt of the last ξ block along ẋ = f(x) + g(x)u must be M(x)u + m(x), for any u.
  std::mt19937 rng(105);
  for (double heading : Headings(rng, kNumPoints)) {
    const Vector x = GetParam().sample_state(rng, heading, 0.5);
    const Vector u = UniformVector(rng, k_, -2.0, 2.0);
    const Vector xdot = StateDerivative(x, u);
    const auto along = [&](const Vector& t) -> Vector { return ToFlat(x + t(0) * xdot); };
    // ξ̇ = (the shifted ξ, M u + m), entry by entry against its own differencing error.
    EXPECT_TRUE(MatchesPerBlock(ChainDerivative(ToFlat(x), Input(x, u)),
                                Differences(along, Vector::Zero(1)), EntryBlocks(n_), {1}))
        << "x = " << x.transpose();
  }
}

TEST_P(FlatModelTest, LinearizingControlGivesTheChainToFirstOrder) {
  std::mt19937 rng(106);
  for (double heading : Headings(rng, kNumPoints)) {
    const Vector x = GetParam().sample_state(rng, heading, 0.5);
    const Vector z = UniformVector(rng, k_, -5.0, 5.0);
    const Vector xdot = StateDerivative(x, Control(x, z));
    const auto along = [&](const Vector& t) -> Vector { return ToFlat(x + t(0) * xdot); };
    EXPECT_TRUE(MatchesPerBlock(ChainDerivative(ToFlat(x), z), Differences(along, Vector::Zero(1)),
                                EntryBlocks(n_), {1}))
        << "x = " << x.transpose();
  }
}

TEST_P(FlatModelTest, ClosedLoopReproducesTheIntegratorChain) {
  constexpr double kDuration = 0.2;
  constexpr int kSteps = 2000;
  const double dt = kDuration / kSteps;
  std::mt19937 rng(107);
  // u depends on x, so it is recomputed at every RK4 stage.
  const auto closed_loop = [&](const Vector& x, const Vector& z) -> Vector {
    return StateDerivative(x, Control(x, z));
  };
  for (double heading : Headings(rng, 10)) {
    // Speed at least 2 m/s so that |z| ≤ 2 and |a| ≤ 3 cannot stop the vehicle within 0.2 s.
    Vector x = GetParam().sample_state(rng, heading, 2.0);
    const Vector z = UniformVector(rng, k_, -2.0, 2.0);
    const Vector xi0 = ToFlat(x);
    for (int s = 0; s < kSteps; ++s) {
      const Vector k1 = closed_loop(x, z);
      const Vector k2 = closed_loop(x + 0.5 * dt * k1, z);
      const Vector k3 = closed_loop(x + 0.5 * dt * k2, z);
      const Vector k4 = closed_loop(x + dt * k3, z);
      x += dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    }
    EXPECT_LT(RelativeError(ToFlat(x), ChainSolution(xi0, z, kDuration)), kClosedLoopTol)
        << "xi0 = " << xi0.transpose();
  }
}

TEST_P(FlatModelTest, KnownValues) {
  if (n_ == 4) {
    Vector x(4), z(2), expected(2);
    x << 1.0, 2.0, 0.0, 2.0;
    z << 1.0, 1.0;
    expected << 0.5, 1.0;  // ω = (cosθ z2 − sinθ z1)/v, a = cosθ z1 + sinθ z2
    EXPECT_LT(RelativeError(Control(x, z), expected), 1e-15);
  } else {
    // θ = π/2, φ = 0: no drift, and M = [[−v²/L, 0], [0, 1]].
    const double length = static_cast<const FlatCar6D&>(*model_).inter_axle_length();
    Vector x(6);
    x << 0.0, 0.0, 0.5 * kPi, 0.0, 2.0, 1.0;
    Matrix M(2, 2), expected_M(2, 2);
    Vector m(2);
    model_->Decoupling(x, M, m);
    expected_M << -4.0 / length, 0.0, 0.0, 1.0;
    EXPECT_LT(RelativeError(M, expected_M), 1e-15);
    EXPECT_LT(m.norm(), 1e-15);
  }
}

TEST_P(FlatModelTest, MapDerivativesMatchFiniteDifferences) {
  std::mt19937 rng(108);
  for (double heading : Headings(rng, kNumPoints)) {
    const Vector x = GetParam().sample_state(rng, heading, 0.5);
    const Vector xi = ToFlat(x);
    const Vector z = UniformVector(rng, k_, -5.0, 5.0);
    const FlatMapDerivatives d = Derivatives(xi, z);
    const std::string where = "xi = " + ::testing::PrintToString(xi.transpose().eval());
    const double theta = d.x(GetParam().theta_index);

    // Values come from the same templates as FromFlatState and LinearizingControl.
    EXPECT_LT(RelativeError(d.x, FromFlat(xi)), 1e-14) << where;
    EXPECT_LT(RelativeError(d.u, Control(FromFlat(xi), z)), 1e-14) << where;

    // Every entry against its own differencing error (MatchesPerBlock), so that an error in a
    // small entry is not hidden by the identity's ones or the car's large second derivatives.
    const auto matches = [](const Matrix& analytic, const DifferenceJacobian& fd) {
      return MatchesPerBlock(analytic, fd, EntryBlocks(static_cast<int>(analytic.rows())),
                             EntryBlocks(static_cast<int>(analytic.cols())));
    };
    const auto lambda = [&](const Vector& s) -> Vector { return FromFlatNear(s, theta); };
    EXPECT_TRUE(matches(d.dx_dxi, Differences(lambda, xi))) << where;
    const auto u_of_xi = [&](const Vector& s) -> Vector { return Control(FromFlat(s), z); };
    EXPECT_TRUE(matches(d.du_dxi, Differences(u_of_xi, xi))) << where;
    const auto u_of_z = [&](const Vector& s) -> Vector { return Control(FromFlat(xi), s); };
    EXPECT_TRUE(matches(d.du_dz, Differences(u_of_z, z))) << where;

    for (int p = 0; p < n_; ++p) {
      const auto row = [&](const Vector& s) -> Vector {
        return Derivatives(s, z).dx_dxi.row(p).transpose();
      };
      EXPECT_TRUE(matches(d.d2x_dxi2[p], Differences(row, xi))) << where << ", x_" << p;
      EXPECT_LT(RelativeError(d.d2x_dxi2[p], d.d2x_dxi2[p].transpose()), 1e-14);
    }
    for (int q = 0; q < k_; ++q) {
      const auto xi_row = [&](const Vector& s) -> Vector {
        return Derivatives(s, z).du_dxi.row(q).transpose();
      };
      EXPECT_TRUE(matches(d.d2u_dxi2[q], Differences(xi_row, xi))) << where << ", u_" << q;
      EXPECT_LT(RelativeError(d.d2u_dxi2[q], d.d2u_dxi2[q].transpose()), 1e-14);
      // ∂²u_q/∂z∂ξ both ways: ∂/∂ξ of ∂u_q/∂z, and (∂/∂z of ∂u_q/∂ξ)ᵀ.
      const auto z_row_of_xi = [&](const Vector& s) -> Vector {
        return Derivatives(s, z).du_dz.row(q).transpose();
      };
      EXPECT_TRUE(matches(d.d2u_dzdxi[q], Differences(z_row_of_xi, xi))) << where << ", u_" << q;
      const auto xi_row_of_z = [&](const Vector& s) -> Vector {
        return Derivatives(xi, s).du_dxi.row(q).transpose();
      };
      DifferenceJacobian by_z = Differences(xi_row_of_z, z);
      by_z.value.transposeInPlace();
      by_z.error.transposeInPlace();
      EXPECT_TRUE(matches(d.d2u_dzdxi[q], by_z)) << where << ", u_" << q;
    }
  }
}

TEST_P(FlatModelTest, MapDerivativesOverwriteEveryEntry) {
  std::mt19937 rng(109);
  const Vector xi = ToFlat(GetParam().sample_state(rng, 0.3, 0.5));
  const Vector z = UniformVector(rng, k_, -5.0, 5.0);
  const FlatMapDerivatives fresh = Derivatives(xi, z);
  FlatMapDerivatives reused = model_->CreateMapDerivatives();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  reused.x.setConstant(nan);
  reused.u.setConstant(nan);
  reused.dx_dxi.setConstant(nan);
  reused.du_dxi.setConstant(nan);
  reused.du_dz.setConstant(nan);
  for (Matrix& h : reused.d2x_dxi2) h.setConstant(nan);
  for (Matrix& h : reused.d2u_dxi2) h.setConstant(nan);
  for (Matrix& h : reused.d2u_dzdxi) h.setConstant(nan);
  model_->MapDerivatives(xi, z, reused);
  EXPECT_EQ(reused.x, fresh.x);
  EXPECT_EQ(reused.u, fresh.u);
  EXPECT_EQ(reused.dx_dxi, fresh.dx_dxi);
  EXPECT_EQ(reused.du_dxi, fresh.du_dxi);
  EXPECT_EQ(reused.du_dz, fresh.du_dz);
  for (int p = 0; p < n_; ++p) EXPECT_EQ(reused.d2x_dxi2[p], fresh.d2x_dxi2[p]) << p;
  for (int q = 0; q < k_; ++q) {
    EXPECT_EQ(reused.d2u_dxi2[q], fresh.d2u_dxi2[q]) << q;
    EXPECT_EQ(reused.d2u_dzdxi[q], fresh.d2u_dzdxi[q]) << q;
  }
}

TEST_P(FlatModelTest, MapJacobiansAreTheFirstOrderPartOfMapDerivatives) {
  std::mt19937 rng(111);
  for (double heading : Headings(rng, kNumPoints)) {
    const Vector xi = ToFlat(GetParam().sample_state(rng, heading, 0.5));
    const Vector z = UniformVector(rng, k_, -5.0, 5.0);
    const FlatMapDerivatives full = Derivatives(xi, z);
    FlatMapDerivatives first = model_->CreateMapDerivatives();
    const double nan = std::numeric_limits<double>::quiet_NaN();
    first.dx_dxi.setConstant(nan);
    first.du_dxi.setConstant(nan);
    for (Matrix& h : first.d2u_dxi2) h.setConstant(nan);
    model_->MapJacobians(xi, z, first);
    // Algebraic forms of the same maps in another derivative type: equal up to rounding.
    EXPECT_LT(RelativeError(first.x, full.x), 1e-14);
    EXPECT_LT(RelativeError(first.u, full.u), 1e-14);
    EXPECT_LT(RelativeError(first.dx_dxi, full.dx_dxi), 1e-13);
    EXPECT_LT(RelativeError(first.du_dxi, full.du_dxi), 1e-13);
    EXPECT_LT(RelativeError(first.du_dz, full.du_dz), 1e-13);
    // The structure TransformedCost relies on: λ is the identity on the positions, and
    // neither λ's other entries nor u depend on them.
    EXPECT_TRUE(first.dx_dxi.topRows(2).isIdentity(0.0));
    EXPECT_TRUE(first.dx_dxi.bottomLeftCorner(n_ - 2, 2).isZero(0.0));
    EXPECT_TRUE(first.du_dxi.leftCols(2).isZero(0.0));
    // Second-order members are not written.
    for (const Matrix& h : first.d2u_dxi2) EXPECT_TRUE(h.array().isNaN().all());
  }
}

TEST_P(FlatModelTest, MapDerivativesRejectWrongBuffers) {
  FlatMapDerivatives d = model_->CreateMapDerivatives();
  d.d2u_dxi2.pop_back();
  EXPECT_THROW(model_->MapDerivatives(Vector::Ones(n_), Vector::Zero(k_), d), InvalidArgument);
  EXPECT_THROW(model_->MapJacobians(Vector::Ones(n_), Vector::Zero(k_), d), InvalidArgument);
}

TEST_P(FlatModelTest, SingularAtLowSpeedAndNonFiniteStates) {
  std::string reason;
  Vector xi = Vector::Zero(n_);
  EXPECT_TRUE(model_->IsSingular(xi, &reason));
  EXPECT_NE(reason.find("speed"), std::string::npos) << reason;
  EXPECT_TRUE(model_->IsSingular(xi));

  xi(2) = 0.004;
  reason.clear();
  EXPECT_TRUE(model_->IsSingular(xi, &reason));
  EXPECT_NE(reason.find("speed 0.004 m/s is below the singularity threshold 0.01 m/s"),
            std::string::npos)
      << reason;

  xi(2) = std::nextafter(0.01, 0.0);  // just below: not "0.01 is below 0.01"
  reason.clear();
  EXPECT_TRUE(model_->IsSingular(xi, &reason));
  EXPECT_NE(reason.find("speed 0.009999999999999998 m/s is below the singularity threshold "
                        "0.01 m/s"),
            std::string::npos)
      << reason;

  xi(2) = 0.6;
  xi(3) = -0.8;  // speed 1
  reason = "untouched";
  EXPECT_FALSE(model_->IsSingular(xi, &reason));
  EXPECT_EQ(reason, "untouched");
  EXPECT_FALSE(model_->IsSingular(xi));

  Vector nan_velocity = xi;
  nan_velocity(2) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE(model_->IsSingular(nan_velocity, &reason));
  EXPECT_NE(reason.find("speed"), std::string::npos) << reason;
  for (int i = 0; i < n_; ++i) {
    Vector bad = xi;
    bad(i) = i % 2 == 0 ? std::numeric_limits<double>::infinity()
                        : std::numeric_limits<double>::quiet_NaN();
    EXPECT_TRUE(model_->IsSingular(bad, &reason)) << "entry " << i;
    EXPECT_TRUE(model_->IsSingular(bad)) << "entry " << i;
  }
}

TEST_P(FlatModelTest, MethodsDoNotAllocate) {
  if (!testing::AllocationCountingEnabled()) GTEST_SKIP() << "allocation counting unavailable";
  std::mt19937 rng(110);
  const Vector x = GetParam().sample_state(rng, 1.0, 0.5);
  const Vector z = UniformVector(rng, k_, -5.0, 5.0);
  Vector xi(n_), x_back(n_), u(k_), z_back(k_), m(k_);
  Matrix M(k_, k_);
  FlatMapDerivatives d = model_->CreateMapDerivatives();
  std::string reason;
  const FlatModel& model = *model_;
  const std::size_t before = testing::AllocationCount();
  model.ToFlatState(x, xi);
  model.FromFlatState(xi, x_back);
  model.Decoupling(x, M, m);
  model.LinearizingControl(x, z, u);
  model.FlatInput(x, u, z_back);
  const bool singular = model.IsSingular(xi) || model.IsSingular(xi, &reason);
  model.MapDerivatives(xi, z, d);
  model.MapJacobians(xi, z, d);
  const std::size_t after = testing::AllocationCount();
  EXPECT_EQ(after, before);
  EXPECT_FALSE(singular);
  EXPECT_TRUE(d.du_dxi.allFinite());
}

INSTANTIATE_TEST_SUITE_P(Models, FlatModelTest, ::testing::ValuesIn(FlatCases()), FlatCaseName);

TEST(FlatModelConstruction, RejectsInvalidParameters) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  for (double bad : {0.0, -1.0, nan, inf}) {
    EXPECT_THROW(FlatUnicycle4D{bad}, InvalidArgument) << bad;
    EXPECT_THROW(FlatCar6D(4.0, bad), InvalidArgument) << bad;
    EXPECT_THROW(FlatCar6D(bad, 0.01), InvalidArgument) << bad;
  }
  const auto message = [](const std::function<void()>& construct) -> std::string {
    try {
      construct();
    } catch (const InvalidArgument& e) {
      return e.what();
    }
    return "";
  };
  EXPECT_NE(message([] { FlatUnicycle4D{-1.0}; }).find("min_speed"), std::string::npos);
  EXPECT_NE(message([] { FlatCar6D(4.0, 0.0); }).find("min_speed"), std::string::npos);
  EXPECT_NE(message([] { FlatCar6D(-4.0); }).find("inter_axle_length"), std::string::npos);
  EXPECT_NO_THROW(FlatCar6D(2.5, 0.5));
}

TEST(FlatUnicycle4D, RowsOfTheInverseAreNotSwapped) {
  // Acceleration along the heading is a, not ω (the reference returned these rows swapped).
  const FlatUnicycle4D model;
  Vector x(4), z(2), u(2);
  x << 0.0, 0.0, 0.5 * kPi, 3.0;
  z << 0.0, 2.0;  // along +y, the heading
  model.LinearizingControl(x, z, u);
  EXPECT_NEAR(u(Unicycle4D::kOmega), 0.0, 1e-15);
  EXPECT_NEAR(u(Unicycle4D::kAccel), 2.0, 1e-15);
  z << -3.0, 0.0;  // to the left of +y: turning left at ω = 1 rad/s
  model.LinearizingControl(x, z, u);
  EXPECT_NEAR(u(Unicycle4D::kOmega), 1.0, 1e-15);
  EXPECT_NEAR(u(Unicycle4D::kAccel), 0.0, 1e-15);
}

}  // namespace
}  // namespace flinq
