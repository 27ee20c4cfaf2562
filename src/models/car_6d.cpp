// SPDX-License-Identifier: BSD-3-Clause
#include "flinq/models/car_6d.hpp"

#include <cmath>

#include "flinq/core/check.hpp"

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
  const double theta = x(kTheta), phi = x(kPhi), v = x(kV);
  const double c = std::cos(theta), s = std::sin(theta);
  const double cos_phi = std::cos(phi);
  fx.setZero();
  fx(kPx, kTheta) = -v * s;
  fx(kPx, kV) = c;
  fx(kPy, kTheta) = v * c;
  fx(kPy, kV) = s;
  fx(kTheta, kPhi) = v / (length_ * cos_phi * cos_phi);
  fx(kTheta, kV) = std::tan(phi) / length_;
  fx(kV, kAccel) = 1.0;
  InputMatrix(x, fu);
}

}  // namespace flinq
