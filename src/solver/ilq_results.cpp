// SPDX-License-Identifier: BSD-3-Clause
#include "flinq/solver/ilq_results.hpp"

namespace flinq {

const char* ToString(SolveStatus status) {
  switch (status) {
    case SolveStatus::kConverged:
      return "converged";
    case SolveStatus::kMaxIterations:
      return "max_iterations";
    case SolveStatus::kLineSearchFailed:
      return "line_search_failed";
    case SolveStatus::kNumericalFailure:
      return "numerical_failure";
    case SolveStatus::kSingular:
      return "singular";
    case SolveStatus::kTimeLimit:
      return "time_limit";
    case SolveStatus::kStalled:
      return "stalled";
    case SolveStatus::kSaddlePoint:
      return "saddle_point";
  }
  return "unknown";
}

}  // namespace flinq
