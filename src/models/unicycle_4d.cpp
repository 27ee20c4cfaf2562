// SPDX-License-Identifier: BSD-3-Clause
#include "flinq/models/unicycle_4d.hpp"

#include <cmath>

namespace flinq {

std::vector<std::string> Unicycle4D::state_names() const { return {"px", "py", "theta", "v"}; }

std::vector<std::string> Unicycle4D::input_names() const { return {"omega", "accel"}; }

void Unicycle4D::Drift(const VectorCRef& x, VectorRef f) const {
  const double theta = x(kTheta), v = x(kV);
  f(kPx) = v * std::cos(theta);
  f(kPy) = v * std::sin(theta);
  f(kTheta) = 0.0;
  f(kV) = 0.0;
}

void Unicycle4D::InputMatrix(const VectorCRef& /*x*/, MatrixRef g) const {
  g.setZero();
  g(kTheta, kOmega) = 1.0;
  g(kV, kAccel) = 1.0;
}

void Unicycle4D::Evaluate(const VectorCRef& x, const VectorCRef& u, VectorRef xdot) const {
  const double theta = x(kTheta), v = x(kV);
  xdot(kPx) = v * std::cos(theta);
  xdot(kPy) = v * std::sin(theta);
  xdot(kTheta) = u(kOmega);
  xdot(kV) = u(kAccel);
}

void Unicycle4D::Linearize(const VectorCRef& x, const VectorCRef& /*u*/, MatrixRef fx,
                           MatrixRef fu) const {
  const double theta = x(kTheta), v = x(kV);
  const double c = std::cos(theta), s = std::sin(theta);
  fx.setZero();
  fx(kPx, kTheta) = -v * s;
  fx(kPx, kV) = c;
  fx(kPy, kTheta) = v * c;
  fx(kPy, kV) = s;
  InputMatrix(x, fu);
}

}  // namespace flinq
