// SPDX-License-Identifier: BSD-3-Clause
// The quality metric q: how far a run's trajectory is from the reference equilibrium.
#pragma once

#include <vector>

#include "flinq/core/position_dims.hpp"
#include "flinq/core/types.hpp"

namespace flinq {

enum class QualityMetric {
  /// Paper eq. quality_metric: q = max_t ‖p(t) − p̃(t)‖₂ over every player's (p_x, p_y) stacked.
  kTimeAligned,
  /// The reference code's variant: q = max_i max_k min_j ‖p_i(j) − p̃_i(k)‖, a directed,
  /// time-agnostic Hausdorff distance from the reference path to the run's path.
  kPath,
};

const char* ToString(QualityMetric metric);
/// "time_aligned" or "path"; throws InvalidArgument otherwise.
QualityMetric ParseQualityMetric(const char* name);

/// q between two state trajectories (nx × (K+1)), measured on the players' `positions`
/// (PlayerPositions of the game's dynamics). NaN if either is not finite.
double Quality(const Matrix& run, const Matrix& reference,
               const std::vector<PositionDims>& positions, QualityMetric metric);

}  // namespace flinq
