// SPDX-License-Identifier: BSD-3-Clause
// Interposes glibc's malloc family with counting versions (test binaries only). Eigen
// allocates with std::malloc, operator new ends in malloc and the aligned operator new in
// aligned_alloc, so this sees all of them (tests/support/alloc_counter_test.cpp shows it).
#include "alloc_counter.hpp"

#include <atomic>
#include <cerrno>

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
void* __libc_memalign(std::size_t alignment, std::size_t size);
void* __libc_valloc(std::size_t size);
void* __libc_pvalloc(std::size_t size);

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
// glibc has no __libc_ entry for these two; memalign gives the same storage (glibc's own
// aligned_alloc is an alias of memalign), with posix_memalign's argument check added.
void* aligned_alloc(std::size_t alignment, std::size_t size) {
  allocation_count.fetch_add(1, std::memory_order_relaxed);
  return __libc_memalign(alignment, size);
}
int posix_memalign(void** out, std::size_t alignment, std::size_t size) {
  allocation_count.fetch_add(1, std::memory_order_relaxed);
  const bool power_of_two = alignment != 0 && (alignment & (alignment - 1)) == 0;
  if (!power_of_two || alignment % sizeof(void*) != 0) return EINVAL;
  void* p = __libc_memalign(alignment, size);
  if (p == nullptr) return ENOMEM;
  *out = p;
  return 0;
}
void* memalign(std::size_t alignment, std::size_t size) {
  allocation_count.fetch_add(1, std::memory_order_relaxed);
  return __libc_memalign(alignment, size);
}
void* valloc(std::size_t size) {
  allocation_count.fetch_add(1, std::memory_order_relaxed);
  return __libc_valloc(size);
}
void* pvalloc(std::size_t size) {
  allocation_count.fetch_add(1, std::memory_order_relaxed);
  return __libc_pvalloc(size);
}
}
#endif
