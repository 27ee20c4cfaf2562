// SPDX-License-Identifier: BSD-3-Clause
// Seeded random vectors and matrices for tests (never Eigen::Random).
#pragma once

#include <random>

#include "flinq/core/types.hpp"

namespace flinq::testing {

inline double UniformScalar(std::mt19937& rng, double lo, double hi) {
  return std::uniform_real_distribution<double>(lo, hi)(rng);
}

inline Vector UniformVector(std::mt19937& rng, int n, double lo, double hi) {
  std::uniform_real_distribution<double> dist(lo, hi);
  Vector v(n);
  for (int i = 0; i < n; ++i) v(i) = dist(rng);
  return v;
}

inline Matrix UniformMatrix(std::mt19937& rng, int rows, int cols, double lo, double hi) {
  std::uniform_real_distribution<double> dist(lo, hi);
  Matrix m(rows, cols);
  for (int c = 0; c < cols; ++c)
    for (int r = 0; r < rows; ++r) m(r, c) = dist(rng);
  return m;
}

}  // namespace flinq::testing
