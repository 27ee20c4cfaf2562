// SPDX-License-Identifier: BSD-3-Clause
#include "flinq/experiments/quality.hpp"

#include <cmath>
#include <cstring>
#include <limits>

#include "flinq/core/check.hpp"

namespace flinq {

const char* ToString(QualityMetric metric) {
  return metric == QualityMetric::kTimeAligned ? "time_aligned" : "path";
}

QualityMetric ParseQualityMetric(const char* name) {
  if (std::strcmp(name, "time_aligned") == 0) return QualityMetric::kTimeAligned;
  if (std::strcmp(name, "path") == 0) return QualityMetric::kPath;
  FLINQ_THROW_UNLESS(false,
                     "quality metric must be \"time_aligned\" or \"path\", got \"" << name << "\"");
  return QualityMetric::kTimeAligned;
}

double Quality(const Matrix& run, const Matrix& reference, const GameDims& dims,
               QualityMetric metric) {
  FLINQ_THROW_UNLESS(run.rows() == reference.rows() && run.cols() == reference.cols(),
                     "quality: trajectories of different shapes");
  if (!run.allFinite() || !reference.allFinite()) return std::numeric_limits<double>::quiet_NaN();
  double q = 0.0;
  if (metric == QualityMetric::kTimeAligned) {
    for (int k = 0; k < run.cols(); ++k) {
      double squared = 0.0;
      for (int i = 0; i < dims.num_players(); ++i) {
        const int o = dims.state_offset(i);
        squared += std::pow(run(o, k) - reference(o, k), 2) +
                   std::pow(run(o + 1, k) - reference(o + 1, k), 2);
      }
      q = std::max(q, std::sqrt(squared));
    }
    return q;
  }
  for (int i = 0; i < dims.num_players(); ++i) {
    const int o = dims.state_offset(i);
    for (int k = 0; k < reference.cols(); ++k) {
      double nearest = std::numeric_limits<double>::infinity();
      for (int j = 0; j < run.cols(); ++j) {
        nearest = std::min(
            nearest, std::hypot(run(o, j) - reference(o, k), run(o + 1, j) - reference(o + 1, k)));
      }
      q = std::max(q, nearest);
    }
  }
  return q;
}

}  // namespace flinq
