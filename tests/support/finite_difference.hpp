// SPDX-License-Identifier: BSD-3-Clause
// Central finite differences used to check analytic derivatives: plain ones compared by
// RelativeError, and ones with a per-entry error estimate compared block by block
// (CentralDifferences, MatchesPerBlock), which see an error in a small block of a large matrix.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <sstream>
#include <vector>

#include "flinq/core/game_dims.hpp"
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

/// Central differences with step h and an estimate of their error, entry by entry.
struct DifferenceJacobian {
  Matrix value;  ///< (f(x + h e_c) − f(x − h e_c)) / 2h
  Matrix error;  ///< estimated |value − exact derivative|
};

/// Which rounding of f's evaluation the error estimate counts in row r: that of f_r and of the
/// inputs carried through f, or also that of intermediate quantities as large as f's largest
/// entry, for an f whose small entries arise by cancellation (cos θ near θ = π/2 carries the
/// rounding of θ, not of its own tiny value).
enum class Rounding { kOfRow, kOfLargestEntry };

/// The truncation error of the h-step difference (∝ h²) is a third of its gap to the 2h-step
/// one. Its rounding error is that of f's evaluation over h: about ε(|f_r| + Σ_c |∂f_r/∂x_c||x_c|)
/// in row r (the rounding of the inputs carried through f), with max_r |f_r| for |f_r| under
/// Rounding::kOfLargestEntry, counted as kRoundingUlps ulps. The steps are divided by as
/// represented, x + h − (x − h), not as intended.
inline DifferenceJacobian CentralDifferences(const std::function<Vector(const Vector&)>& f,
                                             const Vector& x,
                                             Rounding rounding = Rounding::kOfRow) {
  constexpr double kRoundingUlps = 8.0;
  constexpr double kEps = std::numeric_limits<double>::epsilon();
  const int m = static_cast<int>(f(x).size()), n = static_cast<int>(x.size());
  DifferenceJacobian d{Matrix(m, n), Matrix(m, n)};
  Vector size = Vector::Zero(m), steps(n);
  for (int c = 0; c < n; ++c) {
    const auto difference = [&](double h) {
      Vector xp = x, xm = x;
      xp(c) += h;
      xm(c) -= h;
      const Vector fp = f(xp), fm = f(xm);
      size = size.cwiseMax(fp.cwiseAbs()).cwiseMax(fm.cwiseAbs());
      return Vector((fp - fm) / (xp(c) - xm(c)));
    };
    steps(c) = CentralStep(x(c));
    d.value.col(c) = difference(steps(c));
    d.error.col(c) = (d.value.col(c) - difference(2.0 * steps(c))).cwiseAbs() / 3.0;
  }
  if (rounding == Rounding::kOfLargestEntry) size.setConstant(size.maxCoeff());
  const Vector noise = kRoundingUlps * kEps * (size + d.value.cwiseAbs() * x.cwiseAbs());
  for (int c = 0; c < n; ++c) d.error.col(c) += noise / steps(c);
  return d;
}

/// The gradient of a scalar f as a column (n × 1), with its error estimate.
inline DifferenceJacobian CentralDifferences(const std::function<double(const Vector&)>& f,
                                             const Vector& x) {
  DifferenceJacobian d =
      CentralDifferences([&](const Vector& xs) { return Vector::Constant(1, f(xs)); }, x);
  d.value.transposeInPlace();
  d.error.transposeInPlace();
  return d;
}

/// Block sizes of the joint state and of the joint input, player by player.
inline std::vector<int> StateBlocks(const GameDims& dims) {
  std::vector<int> sizes;
  for (int i = 0; i < dims.num_players(); ++i) sizes.push_back(dims.state_dim(i));
  return sizes;
}
inline std::vector<int> InputBlocks(const GameDims& dims) {
  std::vector<int> sizes;
  for (int i = 0; i < dims.num_players(); ++i) sizes.push_back(dims.input_dim(i));
  return sizes;
}
/// `n` blocks of one entry each: every entry compared at its own tolerance.
inline std::vector<int> EntryBlocks(int n) { return std::vector<int>(n, 1); }

/// In every block of the partition rows × cols, the largest |analytic − fd.value| must stay
/// within kSafety times the block's largest error estimate: the tolerance of each block is its
/// own differencing error, not a fraction of the whole matrix's largest entry.
inline ::testing::AssertionResult MatchesPerBlock(const Matrix& analytic,
                                                  const DifferenceJacobian& fd,
                                                  const std::vector<int>& rows,
                                                  const std::vector<int>& cols) {
  constexpr double kSafety = 10.0;
  const auto total = [](const std::vector<int>& sizes) {
    int sum = 0;
    for (int s : sizes) sum += s;
    return sum;
  };
  if (analytic.rows() != fd.value.rows() || analytic.cols() != fd.value.cols() ||
      total(rows) != analytic.rows() || total(cols) != analytic.cols()) {
    return ::testing::AssertionFailure()
           << "sizes differ: analytic " << analytic.rows() << " × " << analytic.cols()
           << ", differences " << fd.value.rows() << " × " << fd.value.cols() << ", blocks "
           << total(rows) << " × " << total(cols);
  }
  std::ostringstream failures;
  failures.precision(12);
  int row = 0;
  for (std::size_t a = 0; a < rows.size(); row += rows[a], ++a) {
    int col = 0;
    for (std::size_t b = 0; b < cols.size(); col += cols[b], ++b) {
      if (rows[a] == 0 || cols[b] == 0) continue;
      const auto block = [&](const Matrix& M) { return M.block(row, col, rows[a], cols[b]); };
      const double gap = (block(analytic) - block(fd.value)).cwiseAbs().maxCoeff();
      const double tolerance = kSafety * block(fd.error).maxCoeff();
      if (!(gap <= tolerance)) {
        failures << "\nblock (" << a << ", " << b << ") at rows " << row << "+" << rows[a]
                 << ", cols " << col << "+" << cols[b] << ": |analytic − fd| = " << gap
                 << " > tolerance " << tolerance << "\nanalytic\n"
                 << block(analytic) << "\nfd\n"
                 << block(fd.value);
      }
    }
  }
  if (failures.str().empty()) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << failures.str();
}

}  // namespace flinq::testing
