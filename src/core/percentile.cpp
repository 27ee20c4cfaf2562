// SPDX-License-Identifier: BSD-3-Clause
#include "flinq/core/percentile.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "flinq/core/check.hpp"

namespace flinq {

double Percentile(std::vector<double> values, double fraction) {
  FLINQ_THROW_UNLESS(fraction >= 0.0 && fraction <= 1.0,
                     "percentile: fraction must be in [0, 1], got " << fraction);
  if (values.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(values.begin(), values.end());
  const double h = fraction * static_cast<double>(values.size() - 1);
  const std::size_t below = static_cast<std::size_t>(std::floor(h));
  if (below + 1 >= values.size()) return values.back();
  return values[below] + (h - static_cast<double>(below)) * (values[below + 1] - values[below]);
}

}  // namespace flinq
