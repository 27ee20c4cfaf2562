// SPDX-License-Identifier: BSD-3-Clause
#include "flinq/solver/ilq_options.hpp"

#include <algorithm>
#include <cmath>

#include "flinq/core/check.hpp"

namespace flinq {

IlqOptions& IlqOptions::UsePaperProtocol() {
  convergence_test = ConvergenceTest::kTrajectoryChange;
  step_growth = 1.0;
  stationarity_backtracks = 0;
  stall_window = 0;
  stall_damping = 0;
  saddle_escapes = 0;
  adaptive_damping = false;
  convexify_steps = false;
  damp_overlong_steps = false;
  return *this;
}

double OverlongStepDamping::Next(double damping, int overlong, int backtracks, bool progress) {
  if (overlong >= kOverlongTrials && !progress) {
    return std::min(DampingLadder::kLast,
                    std::max(DampingLadder::kFirst, damping * DampingLadder::kFactor));
  }
  if (backtracks > 0) return damping;
  damping /= DampingLadder::kFactor;
  return damping < DampingLadder::kFirst ? 0.0 : damping;
}

const char* ToString(ConvergenceTest test) {
  return test == ConvergenceTest::kStationarity ? "stationarity" : "trajectory_change";
}

void IlqOptions::Validate(int nx) const {
  FLINQ_THROW_UNLESS(max_iterations >= 1,
                     "max_iterations must be at least 1, got " << max_iterations);
  FLINQ_THROW_UNLESS(
      std::isfinite(convergence_tolerance) && convergence_tolerance > 0.0,
      "convergence_tolerance must be positive and finite, got " << convergence_tolerance);
  FLINQ_THROW_UNLESS(
      std::isfinite(stationarity_tolerance) && stationarity_tolerance > 0.0,
      "stationarity_tolerance must be positive and finite, got " << stationarity_tolerance);
  FLINQ_THROW_UNLESS(std::isfinite(step_growth) && step_growth >= 1.0,
                     "step_growth must be finite and >= 1, got " << step_growth);
  FLINQ_THROW_UNLESS(stall_window >= 0, "stall_window must be >= 0, got " << stall_window);
  FLINQ_THROW_UNLESS(saddle_escapes >= 0 && saddle_escapes <= kMaxSaddleEscapes,
                     "saddle_escapes must lie in [0, " << kMaxSaddleEscapes << "], got "
                                                       << saddle_escapes);
  FLINQ_THROW_UNLESS(stall_damping >= 0 && stall_damping <= kMaxStallDamping,
                     "stall_damping must lie in [0, " << kMaxStallDamping << "], got "
                                                      << stall_damping);
  FLINQ_THROW_UNLESS(stationarity_backtracks >= 0,
                     "stationarity_backtracks must be >= 0, got " << stationarity_backtracks);
  FLINQ_THROW_UNLESS(stall_decrease > 0.0 && stall_decrease < 1.0,
                     "stall_decrease must lie in (0, 1), got " << stall_decrease);
  FLINQ_THROW_UNLESS(initial_step > 0.0 && initial_step <= 1.0,
                     "initial_step (eta0) must lie in (0, 1], got " << initial_step);
  FLINQ_THROW_UNLESS(step_decay > 0.0 && step_decay < 1.0,
                     "step_decay must lie in (0, 1), got " << step_decay);
  FLINQ_THROW_UNLESS(max_backtracks >= 0, "max_backtracks must be >= 0, got " << max_backtracks);
  FLINQ_THROW_UNLESS(trust_region > 0.0 && !std::isnan(trust_region),
                     "trust_region (epsilon) must be positive, got " << trust_region);
  std::vector<int> sorted = trust_region_dims;
  std::sort(sorted.begin(), sorted.end());
  FLINQ_THROW_UNLESS(std::adjacent_find(sorted.begin(), sorted.end()) == sorted.end(),
                     "trust_region_dims lists a dimension twice");
  for (int d : trust_region_dims) {
    FLINQ_THROW_UNLESS(d >= 0 && d < nx,
                       "trust_region_dims entry " << d << " is outside [0, " << nx << ")");
  }
  FLINQ_THROW_UNLESS(
      std::isfinite(control_regularization) && control_regularization >= 0.0,
      "control_regularization must be non-negative and finite, got " << control_regularization);
  FLINQ_THROW_UNLESS(max_time_s > 0.0 && !std::isnan(max_time_s),
                     "max_time_s must be positive, got " << max_time_s);
}

}  // namespace flinq
