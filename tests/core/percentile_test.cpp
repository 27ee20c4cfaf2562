// SPDX-License-Identifier: BSD-3-Clause
// The percentile of the Monte Carlo and closed-loop summaries: numpy's default definition.
#include "flinq/core/percentile.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "flinq/core/check.hpp"

namespace flinq {
namespace {

TEST(Percentile, InterpolatesBetweenClosestRanks) {
  const std::vector<double> values = {5.0, 1.0, 4.0, 2.0, 3.0};  // unsorted on purpose
  EXPECT_DOUBLE_EQ(Percentile(values, 0.0), 1.0);
  EXPECT_DOUBLE_EQ(Percentile(values, 0.5), 3.0);
  EXPECT_DOUBLE_EQ(Percentile(values, 0.9), 4.6);  // h = 3.6: 4 + 0.6·(5 − 4)
  EXPECT_DOUBLE_EQ(Percentile(values, 0.99), 4.96);
  EXPECT_DOUBLE_EQ(Percentile(values, 1.0), 5.0);
  EXPECT_DOUBLE_EQ(Percentile({1.0, 2.0}, 0.5), 1.5);
  EXPECT_DOUBLE_EQ(Percentile({10.0, 20.0, 30.0, 40.0}, 0.25), 17.5);  // h = 0.75
  EXPECT_DOUBLE_EQ(Percentile({7.0}, 0.9), 7.0);
  EXPECT_TRUE(std::isnan(Percentile({}, 0.5)));
  EXPECT_THROW(Percentile(values, 1.5), InvalidArgument);
}

}  // namespace
}  // namespace flinq
