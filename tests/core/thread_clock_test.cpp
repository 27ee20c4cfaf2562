// SPDX-License-Identifier: BSD-3-Clause
// The thread's CPU clock: it never goes back and advances with the thread's own work (no
// timing is asserted, only order).
#include "flinq/core/thread_clock.hpp"

#include <gtest/gtest.h>

namespace flinq {
namespace {

TEST(ThreadCpuSeconds, NeverGoesBackAndAdvancesWithTheThreadsWork) {
  const double start = ThreadCpuSeconds();
  double previous = start;
  volatile double sink = 0.0;
  // The clock's resolution is at most a scheduler tick: a few hundred million additions
  // take far longer than that on any machine.
  for (int round = 0; round < 1000 && previous == start; ++round) {
    for (int i = 0; i < 1000000; ++i) sink = sink + 1.0;
    const double now = ThreadCpuSeconds();
    ASSERT_GE(now, previous);
    previous = now;
  }
  EXPECT_GT(previous, start);
}

}  // namespace
}  // namespace flinq
