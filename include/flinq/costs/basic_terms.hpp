// SPDX-License-Identifier: BSD-3-Clause
// Quadratic and one-sided (semiquadratic) terms on chosen entries and on the norm of two entries.
#pragma once

#include <vector>

#include "flinq/costs/cost_term.hpp"

namespace flinq {

/// ½w Σ_d (v_d − n_d)² over the chosen dims with nominal values n_d.
class QuadraticCost final : public CostTerm {
 public:
  /// Throws InvalidArgument on empty or negative dims or a nominal list of another length.
  QuadraticCost(std::string name, double weight, std::vector<int> dims,
                std::vector<double> nominal);
  /// The same nominal value for every dim.
  QuadraticCost(std::string name, double weight, std::vector<int> dims, double nominal = 0.0);

  int required_dim() const override;
  bool Reads(int entry) const override;
  double Evaluate(double t, const VectorCRef& v) const override;
  void AddDerivatives(double t, const VectorCRef& v, VectorRef grad, MatrixRef hess) const override;
  void AddGradient(double t, const VectorCRef& v, VectorRef grad) const override;

 private:
  std::vector<int> dims_;
  std::vector<double> nominal_;
};

/// ½w (v_d − τ)² where v_d is beyond the threshold τ on the penalized side, else 0.
/// At v_d = τ the term is C¹; its Hessian there is taken as 0 (inactive side).
class SemiquadraticCost final : public CostTerm {
 public:
  SemiquadraticCost(std::string name, double weight, int dim, double threshold, Side side);

  int required_dim() const override { return dim_ + 1; }
  bool Reads(int entry) const override { return entry == dim_; }
  double Evaluate(double t, const VectorCRef& v) const override;
  void AddDerivatives(double t, const VectorCRef& v, VectorRef grad, MatrixRef hess) const override;
  void AddGradient(double t, const VectorCRef& v, VectorRef grad) const override;

 private:
  int dim_;
  double threshold_;
  Side side_;
};

/// ½w (ρ − ρ̄)² with ρ = ‖(v_a, v_b)‖, e.g. a nominal speed on the flat velocities.
/// Exact Hessian w[eeᵀ + (1 − ρ̄/ρ)(I − eeᵀ)] with e = v/ρ; for ρ < 1e-9 (where
/// ρ is not differentiable) the gradient is 0 and the Hessian w·I.
class QuadraticNormCost final : public CostTerm {
 public:
  QuadraticNormCost(std::string name, double weight, int dim_a, int dim_b, double nominal);

  int required_dim() const override;
  bool Reads(int entry) const override { return entry == dim_a_ || entry == dim_b_; }
  double Evaluate(double t, const VectorCRef& v) const override;
  void AddDerivatives(double t, const VectorCRef& v, VectorRef grad, MatrixRef hess) const override;
  void AddGradient(double t, const VectorCRef& v, VectorRef grad) const override;

 private:
  int dim_a_, dim_b_;
  double nominal_;
};

/// ½w (ρ − τ)² when ρ = ‖(v_a, v_b)‖ is beyond τ on the penalized side, else 0 (speed bounds).
/// Same conventions as QuadraticNormCost at ρ → 0 and as SemiquadraticCost at ρ = τ.
class SemiquadraticNormCost final : public CostTerm {
 public:
  SemiquadraticNormCost(std::string name, double weight, int dim_a, int dim_b, double threshold,
                        Side side);

  int required_dim() const override;
  bool Reads(int entry) const override { return entry == dim_a_ || entry == dim_b_; }
  double Evaluate(double t, const VectorCRef& v) const override;
  void AddDerivatives(double t, const VectorCRef& v, VectorRef grad, MatrixRef hess) const override;
  void AddGradient(double t, const VectorCRef& v, VectorRef grad) const override;

 private:
  int dim_a_, dim_b_;
  double threshold_;
  Side side_;
};

}  // namespace flinq
