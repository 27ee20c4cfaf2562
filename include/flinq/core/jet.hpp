// SPDX-License-Identifier: BSD-3-Clause
// Second-order forward-mode automatic differentiation with fixed-size Eigen storage.
#pragma once

#include <Eigen/Core>
#include <cmath>

namespace flinq {

/// A value with its exact gradient and Hessian with respect to N seeded variables. Every
/// operation applies the second-order chain rule on fixed-size storage (no heap), so the same
/// template code can be evaluated with double for values and with Jet<N> for derivatives.
template <int N>
struct Jet {
  using Gradient = Eigen::Matrix<double, N, 1>;
  using Hessian = Eigen::Matrix<double, N, N>;

  double v;
  Gradient g;
  Hessian h;

  /// The index-th seeded variable: unit gradient, zero Hessian.
  static Jet Variable(double value, int index) {
    Jet x = Constant(value);
    x.g(index) = 1.0;
    return x;
  }
  static Jet Constant(double value) { return Jet{value, Gradient::Zero(), Hessian::Zero()}; }

  Jet& operator+=(const Jet& b) { return *this = *this + b; }
  Jet& operator-=(const Jet& b) { return *this = *this - b; }
  Jet& operator*=(const Jet& b) { return *this = *this * b; }
  Jet& operator/=(const Jet& b) { return *this = *this / b; }
  Jet& operator+=(double b) { return *this = *this + b; }
  Jet& operator-=(double b) { return *this = *this - b; }
  Jet& operator*=(double b) { return *this = *this * b; }
  Jet& operator/=(double b) { return *this = *this / b; }
};

namespace jet_internal {

/// f(a) from f(a.v), f'(a.v) and f''(a.v).
template <int N>
Jet<N> Chain(const Jet<N>& a, double f, double df, double d2f) {
  return Jet<N>{f, df * a.g, df * a.h + d2f * a.g * a.g.transpose()};
}

}  // namespace jet_internal

template <int N>
Jet<N> operator-(const Jet<N>& a) {
  return Jet<N>{-a.v, -a.g, -a.h};
}

template <int N>
Jet<N> operator+(const Jet<N>& a, const Jet<N>& b) {
  return Jet<N>{a.v + b.v, a.g + b.g, a.h + b.h};
}
template <int N>
Jet<N> operator+(const Jet<N>& a, double b) {
  return Jet<N>{a.v + b, a.g, a.h};
}
template <int N>
Jet<N> operator+(double a, const Jet<N>& b) {
  return b + a;
}

template <int N>
Jet<N> operator-(const Jet<N>& a, const Jet<N>& b) {
  return Jet<N>{a.v - b.v, a.g - b.g, a.h - b.h};
}
template <int N>
Jet<N> operator-(const Jet<N>& a, double b) {
  return Jet<N>{a.v - b, a.g, a.h};
}
template <int N>
Jet<N> operator-(double a, const Jet<N>& b) {
  return Jet<N>{a - b.v, -b.g, -b.h};
}

template <int N>
Jet<N> operator*(const Jet<N>& a, const Jet<N>& b) {
  return Jet<N>{a.v * b.v, a.v * b.g + b.v * a.g,
                a.v * b.h + b.v * a.h + a.g * b.g.transpose() + b.g * a.g.transpose()};
}
template <int N>
Jet<N> operator*(const Jet<N>& a, double b) {
  return Jet<N>{a.v * b, b * a.g, b * a.h};
}
template <int N>
Jet<N> operator*(double a, const Jet<N>& b) {
  return b * a;
}

/// 1/a.
template <int N>
Jet<N> inverse(const Jet<N>& a) {
  const double r = 1.0 / a.v;
  return jet_internal::Chain(a, r, -r * r, 2.0 * r * r * r);
}

template <int N>
Jet<N> operator/(const Jet<N>& a, const Jet<N>& b) {
  return a * inverse(b);
}
template <int N>
Jet<N> operator/(const Jet<N>& a, double b) {
  return a * (1.0 / b);
}
template <int N>
Jet<N> operator/(double a, const Jet<N>& b) {
  return a * inverse(b);
}

template <int N>
Jet<N> sin(const Jet<N>& a) {
  const double s = std::sin(a.v);
  return jet_internal::Chain(a, s, std::cos(a.v), -s);
}

template <int N>
Jet<N> cos(const Jet<N>& a) {
  const double c = std::cos(a.v);
  return jet_internal::Chain(a, c, -std::sin(a.v), -c);
}

template <int N>
Jet<N> atan(const Jet<N>& a) {
  const double d = 1.0 / (1.0 + a.v * a.v);
  return jet_internal::Chain(a, std::atan(a.v), d, -2.0 * a.v * d * d);
}

/// Defined where y and x are not both zero; the branch cut of std::atan2 is kept.
template <int N>
Jet<N> atan2(const Jet<N>& y, const Jet<N>& x) {
  const double r2 = x.v * x.v + y.v * y.v;
  const double fy = x.v / r2, fx = -y.v / r2;
  const double fyy = -2.0 * x.v * y.v / (r2 * r2), fxx = -fyy;
  const double fxy = (y.v * y.v - x.v * x.v) / (r2 * r2);
  return Jet<N>{std::atan2(y.v, x.v), fy * y.g + fx * x.g,
                fy * y.h + fx * x.h + fyy * y.g * y.g.transpose() + fxx * x.g * x.g.transpose() +
                    fxy * (y.g * x.g.transpose() + x.g * y.g.transpose())};
}

/// Defined for a.v > 0 (the derivatives are infinite at 0).
template <int N>
Jet<N> sqrt(const Jet<N>& a) {
  const double s = std::sqrt(a.v);
  return jet_internal::Chain(a, s, 0.5 / s, -0.25 / (a.v * s));
}

template <int N>
Jet<N> square(const Jet<N>& a) {
  return jet_internal::Chain(a, a.v * a.v, 2.0 * a.v, 2.0);
}

}  // namespace flinq
