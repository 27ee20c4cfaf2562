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

double Quality(const Matrix& run, const Matrix& reference,
               const std::vector<PositionDims>& positions, QualityMetric metric) {
  FLINQ_THROW_UNLESS(run.rows() == reference.rows() && run.cols() == reference.cols(),
                     "quality: trajectories of different shapes");
  if (!run.allFinite() || !reference.allFinite()) return std::numeric_limits<double>::quiet_NaN();
  double q = 0.0;
  if (metric == QualityMetric::kTimeAligned) {
    for (int k = 0; k < run.cols(); ++k) {
      double squared = 0.0;
      for (const PositionDims& p : positions) {
        squared += std::pow(run(p.x, k) - reference(p.x, k), 2) +
                   std::pow(run(p.y, k) - reference(p.y, k), 2);
      }
      q = std::max(q, std::sqrt(squared));
    }
    return q;
  }
  for (const PositionDims& p : positions) {
    for (int k = 0; k < reference.cols(); ++k) {
      double nearest = std::numeric_limits<double>::infinity();
      for (int j = 0; j < run.cols(); ++j) {
        nearest = std::min(
            nearest, std::hypot(run(p.x, j) - reference(p.x, k), run(p.y, j) - reference(p.y, k)));
      }
      q = std::max(q, nearest);
    }
  }
  return q;
}

}  // namespace flinq
