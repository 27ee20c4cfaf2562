// SPDX-License-Identifier: BSD-3-Clause
#include "flinq/flat/flat_unicycle_4d.hpp"

#include <Eigen/Core>
#include <array>
#include <cmath>

#include "flat_map_scatter.hpp"
#include "flinq/core/check.hpp"
#include "flinq/core/jet.hpp"

namespace flinq {
namespace {

constexpr int kStateDim = 4, kInputDim = 2;
// Jet variables: the flat entries that the maps depend on nonlinearly (v_x, v_y), then z.
constexpr int kNumJetVars = 4;
constexpr int kNumFlatVars = kNumJetVars - kInputDim;
using UnicycleJet = Jet<kNumJetVars>;
using UnicycleDual = flat_model_internal::Dual<kNumFlatVars>;
constexpr std::array<const char*, kStateDim> kFlatNames = {"p_x", "p_y", "v_x", "v_y"};
// flat_map_scatter.hpp reads (v_x, v_y) at these indices.
static_assert(FlatUnicycle4D::kVx == flat_model_internal::kVx &&
              FlatUnicycle4D::kVy == flat_model_internal::kVy);

// λ without the positions, which map through identity. One template for values and jets.
template <typename T>
void Lambda(const T& vx, const T& vy, T& theta, T& v) {
  using std::atan2;
  using std::sqrt;
  theta = atan2(vy, vx);
  v = sqrt(vx * vx + vy * vy);
}

// u = M⁻¹(x) z (m = 0): row 0 is ω, row 1 is a.
template <typename T>
void ControlLaw(const T& theta, const T& v, const T& z1, const T& z2, T& omega, T& accel) {
  using std::cos;
  using std::sin;
  const T cos_theta = cos(theta), sin_theta = sin(theta);
  omega = (cos_theta * z2 - sin_theta * z1) / v;
  accel = cos_theta * z1 + sin_theta * z2;
}

}  // namespace

FlatUnicycle4D::FlatUnicycle4D(double min_speed) : min_speed_(min_speed) {
  FLINQ_THROW_UNLESS(std::isfinite(min_speed) && min_speed > 0.0,
                     "FlatUnicycle4D: min_speed must be positive and finite, got " << min_speed);
}

void FlatUnicycle4D::ToFlatState(const VectorCRef& x, VectorRef xi) const {
  const double theta = x(Unicycle4D::kTheta), v = x(Unicycle4D::kV);
  xi(kPx) = x(Unicycle4D::kPx);
  xi(kPy) = x(Unicycle4D::kPy);
  xi(kVx) = v * std::cos(theta);
  xi(kVy) = v * std::sin(theta);
}

void FlatUnicycle4D::FromFlatState(const VectorCRef& xi, VectorRef x) const {
  double theta, v;
  Lambda(xi(kVx), xi(kVy), theta, v);
  x(Unicycle4D::kPx) = xi(kPx);
  x(Unicycle4D::kPy) = xi(kPy);
  x(Unicycle4D::kTheta) = theta;
  x(Unicycle4D::kV) = v;
}

void FlatUnicycle4D::Decoupling(const VectorCRef& x, MatrixRef M, VectorRef m) const {
  const double theta = x(Unicycle4D::kTheta), v = x(Unicycle4D::kV);
  const double cos_theta = std::cos(theta), sin_theta = std::sin(theta);
  // Rows (p̈_x, p̈_y), columns (ω, a).
  M(0, 0) = -v * sin_theta;
  M(0, 1) = cos_theta;
  M(1, 0) = v * cos_theta;
  M(1, 1) = sin_theta;
  m.setZero();
}

void FlatUnicycle4D::LinearizingControl(const VectorCRef& x, const VectorCRef& z,
                                        VectorRef u) const {
  double omega, accel;
  ControlLaw(x(Unicycle4D::kTheta), x(Unicycle4D::kV), z(0), z(1), omega, accel);
  u(Unicycle4D::kOmega) = omega;
  u(Unicycle4D::kAccel) = accel;
}

bool FlatUnicycle4D::IsSingular(const VectorCRef& xi, std::string* reason) const {
  return flat_model_internal::SpeedIsSingular(xi, kFlatNames, min_speed_, reason);
}

void FlatUnicycle4D::MapDerivatives(const VectorCRef& xi, const VectorCRef& z,
                                    FlatMapDerivatives& out) const {
  flat_model_internal::CheckMapDerivativesArguments("FlatUnicycle4D", xi, z, out, kStateDim,
                                                    kInputDim);
  const UnicycleJet vx = UnicycleJet::Variable(xi(kVx), 0);
  const UnicycleJet vy = UnicycleJet::Variable(xi(kVy), 1);
  const UnicycleJet z1 = UnicycleJet::Variable(z(0), 2);
  const UnicycleJet z2 = UnicycleJet::Variable(z(1), 3);
  std::array<UnicycleJet, kNumFlatVars> x_tail;
  std::array<UnicycleJet, kInputDim> u;
  Lambda(vx, vy, x_tail[0], x_tail[1]);
  ControlLaw(x_tail[0], x_tail[1], z1, z2, u[0], u[1]);
  flat_model_internal::Scatter<kNumFlatVars, kInputDim>(xi, x_tail, u, out);
}

// λ as Lambda computes it, and u with cosθ = v_x/v, sinθ = v_y/v instead of sin and cos of
// the duals. u is affine in z, so ∂u/∂z = M⁻¹ comes from values.
void FlatUnicycle4D::MapJacobians(const VectorCRef& xi, const VectorCRef& z,
                                  FlatMapDerivatives& out) const {
  flat_model_internal::CheckMapDerivativesArguments("FlatUnicycle4D", xi, z, out, kStateDim,
                                                    kInputDim);
  const UnicycleDual vx = UnicycleDual::Variable(xi(kVx), 0);
  const UnicycleDual vy = UnicycleDual::Variable(xi(kVy), 1);
  std::array<UnicycleDual, kNumFlatVars> x_tail;
  Lambda(vx, vy, x_tail[0], x_tail[1]);
  const UnicycleDual& v = x_tail[1];
  const UnicycleDual cos_theta = vx / v, sin_theta = vy / v;
  const std::array<UnicycleDual, kInputDim> u = {(cos_theta * z(1) - sin_theta * z(0)) / v,
                                                 cos_theta * z(0) + sin_theta * z(1)};
  Eigen::Matrix2d du_dz;
  du_dz << -sin_theta.v / v.v, cos_theta.v / v.v, cos_theta.v, sin_theta.v;
  flat_model_internal::ScatterJacobians<kNumFlatVars, kInputDim>(xi, x_tail, u, du_dz, out);
}

}  // namespace flinq
