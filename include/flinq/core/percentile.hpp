// SPDX-License-Identifier: BSD-3-Clause
// The percentile of the Monte Carlo and closed-loop summaries, in core so that the report can
// recompute a summary's percentiles from its CSV rows with the same definition.
#pragma once

#include <vector>

namespace flinq {

/// Linear interpolation between closest ranks (numpy's default): with the values sorted,
/// v[h] for h = fraction·(n − 1), interpolated between neighbours. NaN for no values.
double Percentile(std::vector<double> values, double fraction);

}  // namespace flinq
