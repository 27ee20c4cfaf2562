// SPDX-License-Identifier: BSD-3-Clause
// Central finite differences used to check analytic derivatives.
#pragma once

#include <cmath>
#include <functional>

#include "flinq/core/types.hpp"

namespace flinq::testing {

/// Step for central differences at value v: cbrt(machine eps)·max(1, |v|).
inline double CentralStep(double v) { return 6e-6 * std::max(1.0, std::abs(v)); }

/// Jacobian of f: R^n → R^m at x by central differences.
inline Matrix NumericalJacobian(const std::function<Vector(const Vector&)>& f, const Vector& x) {
  const Vector f0 = f(x);
  Matrix J(f0.size(), x.size());
  for (int c = 0; c < x.size(); ++c) {
    const double h = CentralStep(x(c));
    Vector xp = x, xm = x;
    xp(c) += h;
    xm(c) -= h;
    J.col(c) = (f(xp) - f(xm)) / (2.0 * h);
  }
  return J;
}

/// Gradient of a scalar function at x by central differences.
inline Vector NumericalGradient(const std::function<double(const Vector&)>& f, const Vector& x) {
  Vector g(x.size());
  for (int c = 0; c < x.size(); ++c) {
    const double h = CentralStep(x(c));
    Vector xp = x, xm = x;
    xp(c) += h;
    xm(c) -= h;
    g(c) = (f(xp) - f(xm)) / (2.0 * h);
  }
  return g;
}

/// Largest entry of |a − b| relative to max(1, largest |b|).
inline double RelativeError(const Matrix& a, const Matrix& b) {
  const double scale = std::max(1.0, b.cwiseAbs().maxCoeff());
  return (a - b).cwiseAbs().maxCoeff() / scale;
}

}  // namespace flinq::testing
