// SPDX-License-Identifier: BSD-3-Clause
// RAII guard that makes Eigen abort on heap allocation inside hot loops (FLINQ_CHECK_MALLOC).
#pragma once

#include <Eigen/Core>

namespace flinq {

/// While alive, any Eigen heap allocation triggers an assertion, when the build defines
/// EIGEN_RUNTIME_NO_MALLOC (CMake option FLINQ_CHECK_MALLOC). Otherwise it does nothing.
class NoMallocScope {
 public:
#ifdef EIGEN_RUNTIME_NO_MALLOC
  NoMallocScope() : previous_(Eigen::internal::is_malloc_allowed()) {
    Eigen::internal::set_is_malloc_allowed(false);
  }
  ~NoMallocScope() { Eigen::internal::set_is_malloc_allowed(previous_); }

 private:
  bool previous_;
#else
  // User-provided so that an unused guard does not warn in builds without the check.
  NoMallocScope() {}
  ~NoMallocScope() {}
#endif
 public:
  NoMallocScope(const NoMallocScope&) = delete;
  NoMallocScope& operator=(const NoMallocScope&) = delete;
};

}  // namespace flinq
