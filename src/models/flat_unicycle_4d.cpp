// SPDX-License-Identifier: BSD-3-Clause
#include "flinq/models/flat_unicycle_4d.hpp"

#include <Eigen/Core>
#include <array>
#include <cmath>
#include <sstream>

#include "flinq/core/check.hpp"
#include "flinq/core/jet.hpp"

namespace flinq {
namespace {

constexpr int kStateDim = 4, kInputDim = 2;
// Jet variables: the flat entries that the maps depend on nonlinearly (v_x, v_y), then z.
constexpr int kNumJetVars = 4;
constexpr int kNumFlatVars = kNumJetVars - kInputDim;
using UnicycleJet = Jet<kNumJetVars>;
constexpr std::array<const char*, kStateDim> kFlatNames = {"p_x", "p_y", "v_x", "v_y"};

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

// Writes λ_p (p ≥ 2, given as jets) and u_q into `out`: jet variable j < kNumFlatVars is
// ξ_{j+2}, the rest are z. The positions ξ_0, ξ_1 enter only x_0, x_1, linearly.
void Scatter(const VectorCRef& xi, const std::array<UnicycleJet, kNumFlatVars>& x_tail,
             const std::array<UnicycleJet, kInputDim>& u, FlatMapDerivatives& out) {
  constexpr int f = kNumFlatVars, k = kInputDim;
  out.x.head<2>() = xi.head<2>();
  out.dx_dxi.setZero();
  out.dx_dxi(0, 0) = 1.0;
  out.dx_dxi(1, 1) = 1.0;
  out.d2x_dxi2[0].setZero();
  out.d2x_dxi2[1].setZero();
  for (int p = 0; p < f; ++p) {
    out.x(p + 2) = x_tail[p].v;
    out.dx_dxi.block<1, f>(p + 2, 2) = x_tail[p].g.head<f>().transpose();
    out.d2x_dxi2[p + 2].setZero();
    out.d2x_dxi2[p + 2].bottomRightCorner<f, f>() = x_tail[p].h.topLeftCorner<f, f>();
  }
  out.du_dxi.setZero();
  for (int q = 0; q < k; ++q) {
    out.u(q) = u[q].v;
    out.du_dxi.block<1, f>(q, 2) = u[q].g.head<f>().transpose();
    out.du_dz.row(q) = u[q].g.tail<k>().transpose();
    out.d2u_dxi2[q].setZero();
    out.d2u_dxi2[q].bottomRightCorner<f, f>() = u[q].h.topLeftCorner<f, f>();
    out.d2u_dzdxi[q].setZero();
    out.d2u_dzdxi[q].rightCols<f>() = u[q].h.bottomLeftCorner<k, f>();
  }
}

bool HasShape(const Matrix& m, int rows, int cols) { return m.rows() == rows && m.cols() == cols; }

bool HasShape(const FlatMapDerivatives& d, int n, int k) {
  if (d.x.size() != n || d.u.size() != k || !HasShape(d.dx_dxi, n, n) ||
      !HasShape(d.du_dxi, k, n) || !HasShape(d.du_dz, k, k) ||
      static_cast<int>(d.d2x_dxi2.size()) != n || static_cast<int>(d.d2u_dxi2.size()) != k ||
      static_cast<int>(d.d2u_dzdxi.size()) != k) {
    return false;
  }
  for (const Matrix& m : d.d2x_dxi2) {
    if (!HasShape(m, n, n)) return false;
  }
  for (int q = 0; q < k; ++q) {
    if (!HasShape(d.d2u_dxi2[q], n, n) || !HasShape(d.d2u_dzdxi[q], k, n)) return false;
  }
  return true;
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

void FlatUnicycle4D::FlatInput(const VectorCRef& x, const VectorCRef& u, VectorRef z) const {
  Eigen::Matrix2d M;
  Eigen::Vector2d m;
  Decoupling(x, M, m);
  z = M * u + m;
}

bool FlatUnicycle4D::IsSingular(const VectorCRef& xi, std::string* reason) const {
  for (int i = 0; i < kStateDim; ++i) {
    if (std::isfinite(xi(i))) continue;
    if (reason != nullptr) {
      std::ostringstream message;
      message << kFlatNames[i] << " is " << xi(i)
              << (i >= kVx ? ", so the speed is undefined" : ": the flat state is not finite");
      *reason = message.str();
    }
    return true;
  }
  const double speed = std::hypot(xi(kVx), xi(kVy));
  if (speed >= min_speed_) return false;
  if (reason != nullptr) {
    std::ostringstream message;
    message << "speed " << speed << " m/s is below the singularity threshold " << min_speed_
            << " m/s: the feedback linearization is undefined";
    *reason = message.str();
  }
  return true;
}

void FlatUnicycle4D::MapDerivatives(const VectorCRef& xi, const VectorCRef& z,
                                    FlatMapDerivatives& out) const {
  FLINQ_THROW_UNLESS(
      xi.size() == kStateDim && z.size() == kInputDim && HasShape(out, kStateDim, kInputDim),
      "FlatUnicycle4D::MapDerivatives: xi must have 4 entries, z 2, and out "
      "must come from CreateMapDerivatives()");
  const UnicycleJet vx = UnicycleJet::Variable(xi(kVx), 0);
  const UnicycleJet vy = UnicycleJet::Variable(xi(kVy), 1);
  const UnicycleJet z1 = UnicycleJet::Variable(z(0), 2);
  const UnicycleJet z2 = UnicycleJet::Variable(z(1), 3);
  std::array<UnicycleJet, kNumFlatVars> x_tail;  // (θ, v)
  std::array<UnicycleJet, kInputDim> u;          // (ω, a)
  Lambda(vx, vy, x_tail[0], x_tail[1]);
  ControlLaw(x_tail[0], x_tail[1], z1, z2, u[0], u[1]);
  Scatter(xi, x_tail, u, out);
}

}  // namespace flinq
