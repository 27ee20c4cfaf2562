// SPDX-License-Identifier: BSD-3-Clause
// A runtime-sized matrix reference seen at compile-time sizes: at a player's few states,
// runtime-sized expressions cost more in size checks and loop set-up than in arithmetic.
#pragma once

#include "flinq/core/types.hpp"

namespace flinq {

/// `a` (any outer stride) as an Eigen map of R × C, each fixed or Eigen::Dynamic.
template <int R, int C>
Eigen::Map<Eigen::Matrix<double, R, C>, 0, Eigen::OuterStride<>> SizedRef(MatrixRef a) {
  return {a.data(), a.rows(), a.cols(), Eigen::OuterStride<>(a.outerStride())};
}

}  // namespace flinq
