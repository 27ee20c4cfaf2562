// SPDX-License-Identifier: BSD-3-Clause
// Argument validation that throws a message naming the failed condition.
#pragma once

#include <sstream>
#include <stdexcept>
#include <string>

namespace flinq {

/// Thrown for invalid user input (dimensions, options, model parameters).
class InvalidArgument : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

namespace detail {
[[noreturn]] inline void ThrowInvalid(const std::string& message) {
  throw InvalidArgument(message);
}
}  // namespace detail

}  // namespace flinq

/// Throws flinq::InvalidArgument with the streamed message unless `condition` holds.
/// Usage: FLINQ_THROW_UNLESS(dt > 0, "dt must be positive, got " << dt);
#define FLINQ_THROW_UNLESS(condition, message)                   \
  do {                                                           \
    if (!(condition)) {                                          \
      std::ostringstream flinq_message_stream;                   \
      flinq_message_stream << message;                           \
      ::flinq::detail::ThrowInvalid(flinq_message_stream.str()); \
    }                                                            \
  } while (false)
