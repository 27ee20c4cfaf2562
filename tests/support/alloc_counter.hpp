// SPDX-License-Identifier: BSD-3-Clause
// Counts heap allocations of the test process, to prove that hot loops allocate nothing.
#pragma once

#include <cstddef>

namespace flinq::testing {

/// True when this build can count (not under AddressSanitizer, which owns malloc).
bool AllocationCountingEnabled();
/// Number of calls to malloc, calloc, realloc and the aligned entry points (aligned_alloc,
/// posix_memalign, memalign, valloc, pvalloc): every operator new, std::allocator and Eigen
/// allocation ends in one of them.
std::size_t AllocationCount();

}  // namespace flinq::testing
