// SPDX-License-Identifier: BSD-3-Clause
// The term of a "quadratic" with "other": a quadratic in the difference of two players'
// states, which couples an LQ game (separable quadratics leave each player its own LQR).
// It is the loader's only term of its own; it would sit in flinq::costs if more than scenario
// files used it.
#pragma once

#include <vector>

#include "flinq/costs/cost_term.hpp"

namespace flinq {

/// ½w Σ_d (v_{a_d} − v_{b_d} − n_d)² over pairs of joint-state dims (a_d, b_d).
class RelativeQuadraticCost final : public CostTerm {
 public:
  /// Throws InvalidArgument unless dims and other_dims are non-empty, non-negative, of the same
  /// length as nominal, and a_d ≠ b_d.
  RelativeQuadraticCost(std::string name, double weight, std::vector<int> dims,
                        std::vector<int> other_dims, std::vector<double> nominal);

  int required_dim() const override;
  double Evaluate(double t, const VectorCRef& v) const override;
  void AddDerivatives(double t, const VectorCRef& v, VectorRef grad, MatrixRef hess) const override;
  void AddGradient(double t, const VectorCRef& v, VectorRef grad) const override;

 private:
  std::vector<int> dims_, other_dims_;
  std::vector<double> nominal_;
};

}  // namespace flinq
