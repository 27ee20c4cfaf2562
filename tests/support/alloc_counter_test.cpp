// SPDX-License-Identifier: BSD-3-Clause
// The allocation counter counts: each way a test's code under scrutiny may reach the heap
// raises it, and code that stays on the stack leaves it unchanged.
#include "support/alloc_counter.hpp"

#include <gtest/gtest.h>
#include <malloc.h>

#include <Eigen/Core>
#include <cerrno>
#include <cstdint>
#include <cstdlib>
#include <functional>
#include <memory>
#include <new>
#include <vector>

namespace flinq {
namespace {

using testing::AllocationCount;

// Keeps the compiler from eliding an allocation whose result is unused.
void Escape(const void* p) { asm volatile("" : : "r"(p) : "memory"); }

std::size_t AllocationsOf(const std::function<void()>& code) {
  const std::size_t before = AllocationCount();
  code();
  return AllocationCount() - before;
}

struct alignas(64) CacheLine {
  double values[8];
};

TEST(AllocationCounter, CountsEveryWayToTheHeap) {
  if (!testing::AllocationCountingEnabled()) GTEST_SKIP() << "allocation counting unavailable";
  EXPECT_GE(AllocationsOf([] {
              int* p = new int(1);
              Escape(p);
              delete p;
            }),
            1u)
      << "operator new";
  EXPECT_GE(AllocationsOf([] {
              std::vector<double> v(100, 1.0);
              Escape(v.data());
            }),
            1u)
      << "std::vector";
  EXPECT_GE(AllocationsOf([] {
              Eigen::VectorXd v = Eigen::VectorXd::Zero(100);
              Escape(v.data());
            }),
            1u)
      << "Eigen::VectorXd";
  EXPECT_GE(AllocationsOf([] {
              auto p = std::make_unique<CacheLine>();
              Escape(p.get());
            }),
            1u)
      << "aligned operator new (alignas(64))";
  EXPECT_GE(AllocationsOf([] {
              void* p = ::operator new (256, std::align_val_t{128});
              Escape(p);
              ::operator delete (p, std::align_val_t{128});
            }),
            1u)
      << "operator new(size, align_val_t)";
}

TEST(AllocationCounter, InterceptsTheAlignedEntryPoints) {
  if (!testing::AllocationCountingEnabled()) GTEST_SKIP() << "allocation counting unavailable";
  EXPECT_EQ(AllocationsOf([] {
              void* p = std::aligned_alloc(64, 256);
              ASSERT_NE(p, nullptr);
              EXPECT_EQ(reinterpret_cast<std::uintptr_t>(p) % 64, 0u);
              std::free(p);
            }),
            1u)
      << "aligned_alloc";
  EXPECT_EQ(AllocationsOf([] {
              void* p = nullptr;
              ASSERT_EQ(posix_memalign(&p, 128, 256), 0);
              EXPECT_EQ(reinterpret_cast<std::uintptr_t>(p) % 128, 0u);
              std::free(p);
              EXPECT_EQ(posix_memalign(&p, 24, 256), EINVAL) << "not a power of two";
            }),
            2u)
      << "posix_memalign";
  EXPECT_EQ(AllocationsOf([] {
              void* p = memalign(32, 100);
              Escape(p);
              std::free(p);
            }),
            1u)
      << "memalign";
  EXPECT_EQ(AllocationsOf([] {
              void* p = valloc(100);
              Escape(p);
              std::free(p);
            }),
            1u)
      << "valloc";
}

TEST(AllocationCounter, StackWorkAndFreeDoNotCount) {
  if (!testing::AllocationCountingEnabled()) GTEST_SKIP() << "allocation counting unavailable";
  void* p = std::malloc(64);
  Escape(p);
  EXPECT_EQ(AllocationsOf([&] { std::free(p); }), 0u) << "free";
  EXPECT_EQ(AllocationsOf([] {
              Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
              m = m * m + Eigen::Matrix4d::Constant(2.0);
              Escape(m.data());
            }),
            0u)
      << "fixed-size Eigen";
  Eigen::MatrixXd a = Eigen::MatrixXd::Identity(8, 8), b = a;
  EXPECT_EQ(AllocationsOf([&] { b.noalias() = a * a; }), 0u) << "product into a sized matrix";
  EXPECT_GE(AllocationsOf([&] { b = a * a; }), 1u) << "aliased product (a temporary)";
}

}  // namespace
}  // namespace flinq
