// SPDX-License-Identifier: BSD-3-Clause
// Options of the iterative LQ game solver.
#pragma once

#include <limits>
#include <vector>

namespace flinq {

/// Line search and stopping rules. Defaults follow the reference executables (η0 = 0.75,
/// ε = 10, halving) except where noted.
struct IlqOptions {
  int max_iterations{500};
  /// Converged when max_k ‖x_k − x̂_k‖∞ between consecutive iterates is below this (m, m/s, rad).
  double convergence_tolerance{0.1};
  double initial_step{0.75};  ///< η0 ∈ (0, 1]
  double step_decay{0.5};     ///< backtracking factor ∈ (0, 1)
  int max_backtracks{30};     ///< η0·0.5^30 ≈ 1e-9: past that the step is no step
  double trust_region{10.0};  ///< ε: trial accepted iff ‖x_k − x̂_k‖∞ < ε ∀k
  /// State dims the trust region measures; empty means all.
  std::vector<int> trust_region_dims;
  /// Measure the trust region on the nonlinear state x = λ(ξ) instead of the solver's state
  /// (differs only for flat games; headings are compared modulo 2π). The reference code
  /// measured it this way; the paper, and the default, measure it in ξ.
  bool trust_region_in_nonlinear_state{false};
  /// Added to each R_ii (Levenberg–Marquardt damping of the LQ step); 0 is the plain method.
  double control_regularization{0.0};
  /// Wall-clock budget; when exceeded the solve stops with kTimeLimit.
  double max_time_s{std::numeric_limits<double>::infinity()};

  /// Throws InvalidArgument naming the offending option; nx bounds trust_region_dims.
  void Validate(int nx) const;
};

}  // namespace flinq
