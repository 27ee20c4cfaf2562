// SPDX-License-Identifier: BSD-3-Clause
// Interposes glibc's malloc family with counting versions (test binaries only). Eigen
// allocates with std::malloc and operator new ends in malloc, so this sees both.
#include "alloc_counter.hpp"

#include <atomic>

#if defined(__SANITIZE_ADDRESS__)
#define FLINQ_COUNT_ALLOCATIONS 0
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define FLINQ_COUNT_ALLOCATIONS 0
#endif
#endif
#ifndef FLINQ_COUNT_ALLOCATIONS
#define FLINQ_COUNT_ALLOCATIONS 1
#endif

namespace {
std::atomic<std::size_t> allocation_count{0};
}  // namespace

namespace flinq::testing {
bool AllocationCountingEnabled() { return FLINQ_COUNT_ALLOCATIONS != 0; }
std::size_t AllocationCount() { return allocation_count.load(std::memory_order_relaxed); }
}  // namespace flinq::testing

#if FLINQ_COUNT_ALLOCATIONS
extern "C" {
void* __libc_malloc(std::size_t size);
void* __libc_calloc(std::size_t count, std::size_t size);
void* __libc_realloc(void* p, std::size_t size);

void* malloc(std::size_t size) {
  allocation_count.fetch_add(1, std::memory_order_relaxed);
  return __libc_malloc(size);
}
void* calloc(std::size_t count, std::size_t size) {
  allocation_count.fetch_add(1, std::memory_order_relaxed);
  return __libc_calloc(count, size);
}
void* realloc(void* p, std::size_t size) {
  allocation_count.fetch_add(1, std::memory_order_relaxed);
  return __libc_realloc(p, size);
}
}
#endif
