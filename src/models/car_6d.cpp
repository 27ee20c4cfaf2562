// SPDX-License-Identifier: BSD-3-Clause
#include "flinq/models/car_6d.hpp"

#include <cmath>

#include "flinq/core/check.hpp"
#include "multiply_add.hpp"
#include "sized_ref.hpp"

namespace flinq {

Car6D::Car6D(double inter_axle_length) : ControlAffineDynamics(6, 2), length_(inter_axle_length) {
  FLINQ_THROW_UNLESS(std::isfinite(length_) && length_ > 0.0,
                     "Car6D: inter_axle_length must be positive and finite, got " << length_);
}

std::vector<std::string> Car6D::state_names() const {
  return {"px", "py", "theta", "phi", "v", "accel"};
}

std::vector<std::string> Car6D::input_names() const { return {"omega", "jerk"}; }

void Car6D::Drift(const VectorCRef& x, VectorRef f) const {
  const double theta = x(kTheta), phi = x(kPhi), v = x(kV);
  f(kPx) = v * std::cos(theta);
  f(kPy) = v * std::sin(theta);
  f(kTheta) = (v / length_) * std::tan(phi);
  f(kPhi) = 0.0;
  f(kV) = x(kAccel);
  f(kAccel) = 0.0;
}

void Car6D::InputMatrix(const VectorCRef& /*x*/, MatrixRef g) const {
  g.setZero();
  g(kPhi, kOmega) = 1.0;
  g(kAccel, kJerk) = 1.0;
}

namespace {

// The Jacobians from the trigonometry they read, shared by Linearize and EvaluateAndLinearize.
// Cleared through fixed-size maps: a runtime-sized setZero cost more than the rest of a
// linearization step.
void WriteJacobians(double length, double v, double c, double s, double cos_phi, double tan_phi,
                    MatrixRef fx, MatrixRef fu) {
  eigen_assert(fx.rows() == 6 && fx.cols() == 6 && fu.rows() == 6 && fu.cols() == 2);
  SizedRef<6, 6>(fx).setZero();
  SizedRef<6, 2>(fu).setZero();
  fx(Car6D::kPx, Car6D::kTheta) = -v * s;
  fx(Car6D::kPx, Car6D::kV) = c;
  fx(Car6D::kPy, Car6D::kTheta) = v * c;
  fx(Car6D::kPy, Car6D::kV) = s;
  fx(Car6D::kTheta, Car6D::kPhi) = v / (length * cos_phi * cos_phi);
  fx(Car6D::kTheta, Car6D::kV) = tan_phi / length;
  fx(Car6D::kV, Car6D::kAccel) = 1.0;
  fu(Car6D::kPhi, Car6D::kOmega) = 1.0;
  fu(Car6D::kAccel, Car6D::kJerk) = 1.0;
}

}  // namespace

void Car6D::Evaluate(const VectorCRef& x, const VectorCRef& u, VectorRef xdot) const {
  const double theta = x(kTheta), phi = x(kPhi), v = x(kV);
  xdot(kPx) = v * std::cos(theta);
  xdot(kPy) = v * std::sin(theta);
  xdot(kTheta) = (v / length_) * std::tan(phi);
  xdot(kPhi) = u(kOmega);
  xdot(kV) = x(kAccel);
  xdot(kAccel) = u(kJerk);
}

void Car6D::Linearize(const VectorCRef& x, const VectorCRef& /*u*/, MatrixRef fx,
                      MatrixRef fu) const {
  const double theta = x(kTheta), phi = x(kPhi);
  WriteJacobians(length_, x(kV), std::cos(theta), std::sin(theta), std::cos(phi), std::tan(phi), fx,
                 fu);
}

void Car6D::EvaluateAndLinearize(const VectorCRef& x, const VectorCRef& u, VectorRef xdot,
                                 MatrixRef fx, MatrixRef fu) const {
  const double theta = x(kTheta), phi = x(kPhi), v = x(kV);
  const double c = std::cos(theta), s = std::sin(theta), tan_phi = std::tan(phi);
  xdot(kPx) = v * c;
  xdot(kPy) = v * s;
  xdot(kTheta) = (v / length_) * tan_phi;
  xdot(kPhi) = u(kOmega);
  xdot(kV) = x(kAccel);
  xdot(kAccel) = u(kJerk);
  WriteJacobians(length_, v, c, s, std::cos(phi), tan_phi, fx, fu);
}

bool Car6D::MultiplyStateJacobian(const double* fx, const double* m, int cols, double* out) const {
  // WriteJacobians' entries: rows px, py read θ and v, row θ reads φ and v, row v reads a;
  // each sum in Eigen's column order (θ < φ < v < a). Read once: stores to out may alias fx
  // for all the compiler knows.
  const auto f = [fx](int r, int c) { return fx[r + 6 * c]; };
  const double px_theta = f(kPx, kTheta), px_v = f(kPx, kV), py_theta = f(kPy, kTheta),
               py_v = f(kPy, kV), theta_phi = f(kTheta, kPhi), theta_v = f(kTheta, kV),
               v_accel = f(kV, kAccel);
  for (int j = 0; j < cols; ++j) {
    const double* mj = m + 6 * j;
    double* o = out + 6 * j;
    o[kPx] = MulAdd(px_v, mj[kV], px_theta * mj[kTheta]);
    o[kPy] = MulAdd(py_v, mj[kV], py_theta * mj[kTheta]);
    o[kTheta] = MulAdd(theta_v, mj[kV], theta_phi * mj[kPhi]);
    o[kPhi] = 0.0;
    o[kV] = v_accel * mj[kAccel];
    o[kAccel] = 0.0;
  }
  return true;
}

}  // namespace flinq
