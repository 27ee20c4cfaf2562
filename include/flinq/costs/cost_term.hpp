// SPDX-License-Identifier: BSD-3-Clause
// A named, weighted, twice-differentiable scalar function of one vector at time t.
#pragma once

#include <string>

#include "flinq/core/types.hpp"

namespace flinq {

/// Which side of a threshold a one-sided term penalizes.
enum class Side { kAbove, kBelow };

/// One-sided activity; exactly at the threshold a term counts as inactive.
inline bool IsBeyond(double value, double threshold, Side side) {
  return side == Side::kAbove ? value > threshold : value < threshold;
}

/// One term ℓ(t, v) of a player's cost; `v` is the joint state x for a state term or one
/// player's input u_j for a control term (PlayerCost decides). The weight is part of the
/// value. Derivatives are exact where the term is smooth; each term states its convention
/// at kinks. Implementations touch only the entries of v they read and never allocate.
class CostTerm {
 public:
  virtual ~CostTerm() = default;

  const std::string& name() const { return name_; }
  double weight() const { return weight_; }
  /// The term reads v(0 … required_dim()−1) at most; PlayerCost checks this against v.
  virtual int required_dim() const = 0;
  /// Whether the term reads v(entry); its derivatives in the entries it does not read are zero
  /// everywhere. The default: every entry below required_dim().
  virtual bool Reads(int entry) const { return entry >= 0 && entry < required_dim(); }

  virtual double Evaluate(double t, const VectorCRef& v) const = 0;
  /// Adds ∇ℓ to grad and ∇²ℓ to hess.
  virtual void AddDerivatives(double t, const VectorCRef& v, VectorRef grad,
                              MatrixRef hess) const = 0;
  /// Adds ∇ℓ to grad, bit for bit AddDerivatives's gradient, without the Hessian (what the
  /// line search's trials read).
  virtual void AddGradient(double t, const VectorCRef& v, VectorRef grad) const = 0;

  /// True for a state term that depends on where the game starts (route progress whose
  /// initial arc length is the start's projection). Such a term reads one number of the start,
  /// StartParameter(x0), which PlayerCost::Start computes once per solve, through the
  /// *AtStart methods; Evaluate and AddDerivatives give it no start (NaN). The defaults
  /// ignore the start.
  virtual bool depends_on_start() const { return false; }
  virtual double StartParameter(const VectorCRef& /*x0*/) const { return 0.0; }
  virtual double EvaluateAtStart(double /*start*/, double t, const VectorCRef& v) const {
    return Evaluate(t, v);
  }
  virtual void AddDerivativesAtStart(double /*start*/, double t, const VectorCRef& v,
                                     VectorRef grad, MatrixRef hess) const {
    AddDerivatives(t, v, grad, hess);
  }
  virtual void AddGradientAtStart(double /*start*/, double t, const VectorCRef& v,
                                  VectorRef grad) const {
    AddGradient(t, v, grad);
  }

 protected:
  /// Throws InvalidArgument on an empty name or a negative or non-finite weight.
  CostTerm(std::string name, double weight);
  /// Constructor checks of derived terms; messages name the term and the field.
  void CheckFinite(const char* field, double value) const;
  void CheckDim(const char* field, int dim) const;

 private:
  std::string name_;
  double weight_;
};

}  // namespace flinq
