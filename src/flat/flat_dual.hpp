// SPDX-License-Identifier: BSD-3-Clause
// First-order forward-mode differentiation for the flat models' maps: a value and its gradient
// only, for FlatModel::MapJacobians. Jet<N> (flinq/core/jet.hpp) also carries the N × N
// Hessian, whose outer products make it several times costlier than the Jacobian that a
// Gauss–Newton quadraticization needs. The models differentiate in ξ's nonlinear entries
// only (N = 2 or 4: one AVX register) and write ∂u/∂z = M⁻¹ from values, u being affine in z.
// Private to src/models (not installed).
#pragma once

#include <Eigen/Core>
#include <cmath>

namespace flinq::flat_model_internal {

template <int N>
struct Dual {
  using Gradient = Eigen::Matrix<double, N, 1>;

  double v;
  Gradient g;

  static Dual Variable(double value, int index) {
    Dual x{value, Gradient::Zero()};
    x.g(index) = 1.0;
    return x;
  }
};

template <int N>
Dual<N> Chain(const Dual<N>& a, double f, double df) {
  return Dual<N>{f, df * a.g};
}

template <int N>
Dual<N> operator-(const Dual<N>& a) {
  return Dual<N>{-a.v, -a.g};
}
template <int N>
Dual<N> operator+(const Dual<N>& a, const Dual<N>& b) {
  return Dual<N>{a.v + b.v, a.g + b.g};
}
template <int N>
Dual<N> operator-(const Dual<N>& a, const Dual<N>& b) {
  return Dual<N>{a.v - b.v, a.g - b.g};
}
template <int N>
Dual<N> operator*(const Dual<N>& a, const Dual<N>& b) {
  return Dual<N>{a.v * b.v, b.v * a.g + a.v * b.g};
}
template <int N>
Dual<N> operator*(const Dual<N>& a, double b) {
  return Dual<N>{a.v * b, b * a.g};
}
template <int N>
Dual<N> operator*(double a, const Dual<N>& b) {
  return b * a;
}
template <int N>
Dual<N> operator/(const Dual<N>& a, const Dual<N>& b) {
  const double q = a.v / b.v;
  return Dual<N>{q, (a.g - q * b.g) / b.v};
}
template <int N>
Dual<N> operator/(const Dual<N>& a, double b) {
  return Dual<N>{a.v / b, a.g / b};
}
template <int N>
Dual<N> operator+(double a, const Dual<N>& b) {
  return Dual<N>{a + b.v, b.g};
}
template <int N>
Dual<N> operator-(double a, const Dual<N>& b) {
  return Dual<N>{a - b.v, -b.g};
}
template <int N>
Dual<N> operator/(double a, const Dual<N>& b) {
  const double q = a / b.v;
  return Dual<N>{q, (-q / b.v) * b.g};
}

template <int N>
Dual<N> sin(const Dual<N>& a) {
  return Chain(a, std::sin(a.v), std::cos(a.v));
}
template <int N>
Dual<N> cos(const Dual<N>& a) {
  return Chain(a, std::cos(a.v), -std::sin(a.v));
}
template <int N>
Dual<N> atan(const Dual<N>& a) {
  return Chain(a, std::atan(a.v), 1.0 / (1.0 + a.v * a.v));
}
template <int N>
Dual<N> sqrt(const Dual<N>& a) {
  const double s = std::sqrt(a.v);
  return Chain(a, s, 0.5 / s);
}
template <int N>
Dual<N> atan2(const Dual<N>& y, const Dual<N>& x) {
  const double r2 = x.v * x.v + y.v * y.v;
  return Dual<N>{std::atan2(y.v, x.v), (x.v * y.g - y.v * x.g) / r2};
}

}  // namespace flinq::flat_model_internal
