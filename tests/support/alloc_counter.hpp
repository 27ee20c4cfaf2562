// SPDX-License-Identifier: BSD-3-Clause
// Counts heap allocations of the test process, to prove that hot loops allocate nothing.
#pragma once

#include <cstddef>

namespace flinq::testing {

/// True when this build can count (not under AddressSanitizer, which owns malloc).
bool AllocationCountingEnabled();
/// Number of malloc/calloc/realloc calls (operator new and Eigen both end there).
std::size_t AllocationCount();

}  // namespace flinq::testing
