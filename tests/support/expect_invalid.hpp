// SPDX-License-Identifier: BSD-3-Clause
// Checks that invalid input is refused with a message that says what is wrong.
#pragma once

#include <gtest/gtest.h>

#include <functional>
#include <string>
#include <vector>

#include "flinq/core/check.hpp"

namespace flinq::testing {

/// what() of the InvalidArgument thrown by `action`, or "" when nothing is thrown.
inline std::string ThrownMessage(const std::function<void()>& action) {
  try {
    action();
  } catch (const InvalidArgument& e) {
    return e.what();
  }
  return "";
}

/// Expects `action` to throw InvalidArgument whose message contains every needle.
inline void ExpectInvalid(const std::function<void()>& action,
                          const std::vector<std::string>& needles) {
  const std::string message = ThrownMessage(action);
  if (message.empty()) {
    ADD_FAILURE() << "expected InvalidArgument mentioning '" << needles.front() << "'";
    return;
  }
  for (const std::string& needle : needles) {
    EXPECT_NE(message.find(needle), std::string::npos) << "'" << needle << "' not in: " << message;
  }
}

inline void ExpectInvalid(const std::function<void()>& action, const std::string& needle) {
  ExpectInvalid(action, std::vector<std::string>{needle});
}

}  // namespace flinq::testing
