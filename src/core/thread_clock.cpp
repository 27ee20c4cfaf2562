// SPDX-License-Identifier: BSD-3-Clause
#include "flinq/core/thread_clock.hpp"

#include <ctime>

namespace flinq {

double ThreadCpuSeconds() {
  timespec now{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &now);
  return static_cast<double>(now.tv_sec) + 1e-9 * static_cast<double>(now.tv_nsec);
}

}  // namespace flinq
