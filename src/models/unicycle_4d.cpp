// SPDX-License-Identifier: BSD-3-Clause
#include "flinq/models/unicycle_4d.hpp"

#include <cmath>

#include "sized_ref.hpp"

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

namespace {

// Cleared through fixed-size maps, as for Car6D.
void WriteJacobians(double v, double c, double s, MatrixRef fx, MatrixRef fu) {
  eigen_assert(fx.rows() == 4 && fx.cols() == 4 && fu.rows() == 4 && fu.cols() == 2);
  SizedRef<4, 4>(fx).setZero();
  SizedRef<4, 2>(fu).setZero();
  fx(Unicycle4D::kPx, Unicycle4D::kTheta) = -v * s;
  fx(Unicycle4D::kPx, Unicycle4D::kV) = c;
  fx(Unicycle4D::kPy, Unicycle4D::kTheta) = v * c;
  fx(Unicycle4D::kPy, Unicycle4D::kV) = s;
  fu(Unicycle4D::kTheta, Unicycle4D::kOmega) = 1.0;
  fu(Unicycle4D::kV, Unicycle4D::kAccel) = 1.0;
}

}  // namespace

void Unicycle4D::Linearize(const VectorCRef& x, const VectorCRef& /*u*/, MatrixRef fx,
                           MatrixRef fu) const {
  const double theta = x(kTheta);
  WriteJacobians(x(kV), std::cos(theta), std::sin(theta), fx, fu);
}

void Unicycle4D::EvaluateAndLinearize(const VectorCRef& x, const VectorCRef& u, VectorRef xdot,
                                      MatrixRef fx, MatrixRef fu) const {
  const double theta = x(kTheta), v = x(kV);
  const double c = std::cos(theta), s = std::sin(theta);
  xdot(kPx) = v * c;
  xdot(kPy) = v * s;
  xdot(kTheta) = u(kOmega);
  xdot(kV) = u(kAccel);
  WriteJacobians(v, c, s, fx, fu);
}

}  // namespace flinq
