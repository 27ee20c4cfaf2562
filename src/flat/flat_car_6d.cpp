// SPDX-License-Identifier: BSD-3-Clause
#include "flinq/flat/flat_car_6d.hpp"

#include <Eigen/Core>
#include <array>
#include <cmath>

#include "flat_map_scatter.hpp"
#include "flinq/core/check.hpp"
#include "flinq/core/jet.hpp"

namespace flinq {
namespace {

constexpr int kStateDim = 6, kInputDim = 2;
// Jet variables: the flat entries that the maps depend on nonlinearly (v_x, v_y, a_x, a_y),
// then z.
constexpr int kNumJetVars = 6;
constexpr int kNumFlatVars = kNumJetVars - kInputDim;
using CarJet = Jet<kNumJetVars>;
using CarDual = flat_model_internal::Dual<kNumFlatVars>;
constexpr std::array<const char*, kStateDim> kFlatNames = {"p_x", "p_y", "v_x",
                                                           "v_y", "a_x", "a_y"};
// flat_map_scatter.hpp reads (v_x, v_y) at these indices.
static_assert(FlatCar6D::kVx == flat_model_internal::kVx &&
              FlatCar6D::kVy == flat_model_internal::kVy);

double ValidatedLength(double inter_axle_length) {
  FLINQ_THROW_UNLESS(
      std::isfinite(inter_axle_length) && inter_axle_length > 0.0,
      "FlatCar6D: inter_axle_length must be positive and finite, got " << inter_axle_length);
  return inter_axle_length;
}

// λ without the positions, which map through identity. One template for values and jets.
// φ uses the form that is regular at every heading: tanφ = L (v_x a_y − v_y a_x) / v³.
template <typename T>
void Lambda(const T& vx, const T& vy, const T& ax, const T& ay, double length, T& theta, T& phi,
            T& v, T& accel) {
  using std::atan;
  using std::atan2;
  using std::sqrt;
  const T speed_sq = vx * vx + vy * vy;
  theta = atan2(vy, vx);
  v = sqrt(speed_sq);
  accel = (vx * ax + vy * ay) / v;
  phi = atan(length * (vx * ay - vy * ax) / (speed_sq * v));
}

// Drift m(x) of (d³p_x/dt³, d³p_y/dt³) = M(x)u + m(x), from the trigonometric terms of x.
template <typename T>
void DriftTerm(const T& cos_theta, const T& sin_theta, const T& tan_phi, const T& v, const T& accel,
               double length, T& m1, T& m2) {
  const T yaw_rate = (v / length) * tan_phi;
  const T lateral_accel = v * yaw_rate;
  m1 = -yaw_rate * (3.0 * accel * sin_theta + lateral_accel * cos_theta);
  m2 = yaw_rate * (3.0 * accel * cos_theta - lateral_accel * sin_theta);
}

// u = M⁻¹(x)(z − m(x)) with M⁻¹ = [[−sinθ/s, cosθ/s], [cosθ, sinθ]], 1/s = L cos²φ / v²:
// row 0 is ω, row 1 is j.
template <typename T>
void ControlLaw(const T& theta, const T& phi, const T& v, const T& accel, const T& z1, const T& z2,
                double length, T& omega, T& jerk) {
  using std::cos;
  using std::sin;
  const T cos_theta = cos(theta), sin_theta = sin(theta);
  const T cos_phi = cos(phi);
  const T tan_phi = sin(phi) / cos_phi;
  T m1, m2;
  DriftTerm(cos_theta, sin_theta, tan_phi, v, accel, length, m1, m2);
  const T inverse_gain = length * cos_phi * cos_phi / (v * v);
  const T w1 = z1 - m1, w2 = z2 - m2;
  omega = inverse_gain * (cos_theta * w2 - sin_theta * w1);
  jerk = cos_theta * w1 + sin_theta * w2;
}

}  // namespace

FlatCar6D::FlatCar6D(double inter_axle_length, double min_speed)
    : model_(ValidatedLength(inter_axle_length)), min_speed_(min_speed) {
  FLINQ_THROW_UNLESS(std::isfinite(min_speed) && min_speed > 0.0,
                     "FlatCar6D: min_speed must be positive and finite, got " << min_speed);
}

void FlatCar6D::ToFlatState(const VectorCRef& x, VectorRef xi) const {
  const double theta = x(Car6D::kTheta), v = x(Car6D::kV), accel = x(Car6D::kAccel);
  const double cos_theta = std::cos(theta), sin_theta = std::sin(theta);
  const double lateral_accel = v * v / inter_axle_length() * std::tan(x(Car6D::kPhi));
  xi(kPx) = x(Car6D::kPx);
  xi(kPy) = x(Car6D::kPy);
  xi(kVx) = v * cos_theta;
  xi(kVy) = v * sin_theta;
  xi(kAx) = accel * cos_theta - lateral_accel * sin_theta;
  xi(kAy) = accel * sin_theta + lateral_accel * cos_theta;
}

void FlatCar6D::FromFlatState(const VectorCRef& xi, VectorRef x) const {
  double theta, phi, v, accel;
  Lambda(xi(kVx), xi(kVy), xi(kAx), xi(kAy), inter_axle_length(), theta, phi, v, accel);
  x(Car6D::kPx) = xi(kPx);
  x(Car6D::kPy) = xi(kPy);
  x(Car6D::kTheta) = theta;
  x(Car6D::kPhi) = phi;
  x(Car6D::kV) = v;
  x(Car6D::kAccel) = accel;
}

void FlatCar6D::Decoupling(const VectorCRef& x, MatrixRef M, VectorRef m) const {
  const double theta = x(Car6D::kTheta), phi = x(Car6D::kPhi), v = x(Car6D::kV);
  const double cos_theta = std::cos(theta), sin_theta = std::sin(theta);
  const double cos_phi = std::cos(phi);
  const double gain = v * v / (inter_axle_length() * cos_phi * cos_phi);
  // Rows (d³p_x/dt³, d³p_y/dt³), columns (ω, j).
  M(0, 0) = -gain * sin_theta;
  M(0, 1) = cos_theta;
  M(1, 0) = gain * cos_theta;
  M(1, 1) = sin_theta;
  DriftTerm(cos_theta, sin_theta, std::tan(phi), v, x(Car6D::kAccel), inter_axle_length(), m(0),
            m(1));
}

void FlatCar6D::LinearizingControl(const VectorCRef& x, const VectorCRef& z, VectorRef u) const {
  double omega, jerk;
  ControlLaw(x(Car6D::kTheta), x(Car6D::kPhi), x(Car6D::kV), x(Car6D::kAccel), z(0), z(1),
             inter_axle_length(), omega, jerk);
  u(Car6D::kOmega) = omega;
  u(Car6D::kJerk) = jerk;
}

bool FlatCar6D::IsSingular(const VectorCRef& xi, std::string* reason) const {
  return flat_model_internal::SpeedIsSingular(xi, kFlatNames, min_speed_, reason);
}

void FlatCar6D::MapDerivatives(const VectorCRef& xi, const VectorCRef& z,
                               FlatMapDerivatives& out) const {
  flat_model_internal::CheckMapDerivativesArguments("FlatCar6D", xi, z, out, kStateDim, kInputDim);
  const CarJet vx = CarJet::Variable(xi(kVx), 0);
  const CarJet vy = CarJet::Variable(xi(kVy), 1);
  const CarJet ax = CarJet::Variable(xi(kAx), 2);
  const CarJet ay = CarJet::Variable(xi(kAy), 3);
  const CarJet z1 = CarJet::Variable(z(0), 4);
  const CarJet z2 = CarJet::Variable(z(1), 5);
  std::array<CarJet, kNumFlatVars> x_tail;
  std::array<CarJet, kInputDim> u;
  const double length = inter_axle_length();
  Lambda(vx, vy, ax, ay, length, x_tail[0], x_tail[1], x_tail[2], x_tail[3]);
  ControlLaw(x_tail[0], x_tail[1], x_tail[2], x_tail[3], z1, z2, length, u[0], u[1]);
  flat_model_internal::Scatter<kNumFlatVars, kInputDim>(xi, x_tail, u, out);
}

// λ as Lambda computes it (the same values), and u in algebraic forms of the trigonometric
// terms, which need no sin or cos of the duals: cosθ = v_x/v, sinθ = v_y/v, tanφ = τ and
// cos²φ = 1/(1 + τ²). u is affine in z, so ∂u/∂z = M⁻¹ comes from values.
void FlatCar6D::MapJacobians(const VectorCRef& xi, const VectorCRef& z,
                             FlatMapDerivatives& out) const {
  flat_model_internal::CheckMapDerivativesArguments("FlatCar6D", xi, z, out, kStateDim, kInputDim);
  const double length = inter_axle_length();
  const CarDual vx = CarDual::Variable(xi(kVx), 0);
  const CarDual vy = CarDual::Variable(xi(kVy), 1);
  const CarDual ax = CarDual::Variable(xi(kAx), 2);
  const CarDual ay = CarDual::Variable(xi(kAy), 3);
  const CarDual speed_sq = vx * vx + vy * vy;
  const CarDual v = sqrt(speed_sq);
  const CarDual accel = (vx * ax + vy * ay) / v;
  const CarDual tan_phi = length * (vx * ay - vy * ax) / (speed_sq * v);
  const std::array<CarDual, kNumFlatVars> x_tail = {atan2(vy, vx), atan(tan_phi), v, accel};
  const CarDual cos_theta = vx / v, sin_theta = vy / v;
  CarDual m1, m2;
  DriftTerm(cos_theta, sin_theta, tan_phi, v, accel, length, m1, m2);
  const CarDual inverse_gain = length / (speed_sq * (1.0 + tan_phi * tan_phi));
  const CarDual w1 = z(0) - m1, w2 = z(1) - m2;
  const std::array<CarDual, kInputDim> u = {inverse_gain * (cos_theta * w2 - sin_theta * w1),
                                            cos_theta * w1 + sin_theta * w2};
  Eigen::Matrix2d du_dz;
  du_dz << -inverse_gain.v * sin_theta.v, inverse_gain.v * cos_theta.v, cos_theta.v, sin_theta.v;
  flat_model_internal::ScatterJacobians<kNumFlatVars, kInputDim>(xi, x_tail, u, du_dz, out);
}

}  // namespace flinq
