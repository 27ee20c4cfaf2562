// SPDX-License-Identifier: BSD-3-Clause
// Terms on a player's position: lane centre, lane boundaries, route progress, proximity.
#pragma once

#include <memory>
#include <optional>

#include "flinq/core/position_dims.hpp"
#include "flinq/costs/cost_term.hpp"
#include "flinq/costs/polyline.hpp"

namespace flinq {

/// ½w d² with d the distance from the position to the polyline. Its gradient is
/// w(p − closest) everywhere; the Hessian is w·nnᵀ (n the segment normal) against a segment
/// interior and w·I against a vertex. Where two segments are equally close the lower index
/// is used.
class LaneCenterCost final : public CostTerm {
 public:
  LaneCenterCost(std::string name, double weight, std::shared_ptr<const Polyline2> lane,
                 PositionDims position);

  int required_dim() const override;
  bool Reads(int entry) const override;
  double Evaluate(double t, const VectorCRef& v) const override;
  void AddDerivatives(double t, const VectorCRef& v, VectorRef grad, MatrixRef hess) const override;
  void AddGradient(double t, const VectorCRef& v, VectorRef grad) const override;

 private:
  std::shared_ptr<const Polyline2> lane_;
  PositionDims position_;
};

/// One-sided lane boundary: ½w (s − τ)² when the signed distance s (positive to the right of
/// travel) is beyond the offset τ on the penalized side. A right boundary at 2.5 m is
/// (τ = 2.5, kAbove); a left one is (τ = −2.5, kBelow). C¹ at s = τ (Hessian 0 there).
class LaneBoundaryCost final : public CostTerm {
 public:
  LaneBoundaryCost(std::string name, double weight, std::shared_ptr<const Polyline2> lane,
                   PositionDims position, double offset, Side side);

  int required_dim() const override;
  bool Reads(int entry) const override;
  double Evaluate(double t, const VectorCRef& v) const override;
  void AddDerivatives(double t, const VectorCRef& v, VectorRef grad, MatrixRef hess) const override;
  void AddGradient(double t, const VectorCRef& v, VectorRef grad) const override;

 private:
  // AddDerivatives (kHessian) and AddGradient in one body: the same gradient bits.
  template <bool kHessian>
  void Accumulate(const VectorCRef& v, VectorRef grad, MatrixRef* hess) const;
  std::shared_ptr<const Polyline2> lane_;
  PositionDims position_;
  double offset_;
  Side side_;
};

/// ½w ‖p − γ(s0 + v̄(t − t0))‖² with γ the route's arc-length parametrization (paper eq.
/// route_progress_cost): a target point that moves along the route at speed v̄. Without an
/// initial arc length s0 is the projection of the game's start onto the route, so the term
/// depends on the start (CostTerm::depends_on_start).
class RouteProgressCost final : public CostTerm {
 public:
  RouteProgressCost(std::string name, double weight, std::shared_ptr<const Polyline2> route,
                    PositionDims position, double speed,
                    std::optional<double> initial_arc_length = 0.0, double initial_time = 0.0);

  int required_dim() const override;
  bool Reads(int entry) const override;
  double Evaluate(double t, const VectorCRef& v) const override;
  void AddDerivatives(double t, const VectorCRef& v, VectorRef grad, MatrixRef hess) const override;
  void AddGradient(double t, const VectorCRef& v, VectorRef grad) const override;
  bool depends_on_start() const override { return !initial_arc_length_; }
  /// s0: the arc length of the start's position projected onto the route.
  double StartParameter(const VectorCRef& x0) const override;
  double EvaluateAtStart(double start, double t, const VectorCRef& v) const override;
  void AddDerivativesAtStart(double start, double t, const VectorCRef& v, VectorRef grad,
                             MatrixRef hess) const override;
  void AddGradientAtStart(double start, double t, const VectorCRef& v,
                          VectorRef grad) const override;
  /// The target at time t for the initial arc length s0.
  Point2 TargetAt(double s0, double t) const;

 private:
  std::shared_ptr<const Polyline2> route_;
  PositionDims position_;
  double speed_;
  std::optional<double> initial_arc_length_;  // nullopt: the start's projection
  double initial_time_;
};

/// ½w (d0 − δ)² when δ = ‖p − q‖ < d0, else 0, for two positions p and q of the joint state
/// (players i and j). C¹ at δ = d0 (Hessian 0 there). At δ < 1e-9 the direction is undefined:
/// the gradient is 0 and the Hessian 0.
class ProximityCost final : public CostTerm {
 public:
  ProximityCost(std::string name, double weight, PositionDims p, PositionDims q, double threshold);

  int required_dim() const override;
  bool Reads(int entry) const override;
  double Evaluate(double t, const VectorCRef& v) const override;
  void AddDerivatives(double t, const VectorCRef& v, VectorRef grad, MatrixRef hess) const override;
  void AddGradient(double t, const VectorCRef& v, VectorRef grad) const override;

 private:
  // AddDerivatives (kHessian) and AddGradient in one body: the same gradient bits.
  template <bool kHessian>
  void Accumulate(const VectorCRef& v, VectorRef grad, MatrixRef* hess) const;
  PositionDims p_, q_;
  double threshold_;
};

/// Wraps a term so that it applies only from `start_time` on (a final-time goal); the
/// comparison allows 1e-9 s of rounding in t_k = k·dt.
class FinalTimeCost final : public CostTerm {
 public:
  FinalTimeCost(std::shared_ptr<const CostTerm> term, double start_time);

  int required_dim() const override { return term_->required_dim(); }
  bool Reads(int entry) const override { return term_->Reads(entry); }
  double Evaluate(double t, const VectorCRef& v) const override;
  void AddDerivatives(double t, const VectorCRef& v, VectorRef grad, MatrixRef hess) const override;
  void AddGradient(double t, const VectorCRef& v, VectorRef grad) const override;
  bool depends_on_start() const override { return term_->depends_on_start(); }
  double StartParameter(const VectorCRef& x0) const override {
    return term_->StartParameter(x0);
  }
  double EvaluateAtStart(double start, double t, const VectorCRef& v) const override;
  void AddDerivativesAtStart(double start, double t, const VectorCRef& v, VectorRef grad,
                             MatrixRef hess) const override;
  void AddGradientAtStart(double start, double t, const VectorCRef& v,
                          VectorRef grad) const override;

 private:
  bool Active(double t) const { return t >= start_time_ - 1e-9; }
  std::shared_ptr<const CostTerm> term_;
  double start_time_;
};

}  // namespace flinq
