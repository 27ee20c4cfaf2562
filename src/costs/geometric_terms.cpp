// SPDX-License-Identifier: BSD-3-Clause
#include "flinq/costs/geometric_terms.hpp"

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "flinq/core/check.hpp"

namespace flinq {

namespace {

// Below this distance a direction (point to vertex, p to q) is undefined.
constexpr double kMinDistance = 1e-9;
// The start a term that depends on it sees when it is evaluated without one.
constexpr double kNoStart = std::numeric_limits<double>::quiet_NaN();

void CheckPosition(const std::string& name, const char* field, const PositionDims& position) {
  FLINQ_THROW_UNLESS(position.x >= 0 && position.y >= 0,
                     "cost term '" << name << "': " << field << " dims must be >= 0, got ("
                                   << position.x << ", " << position.y << ")");
  FLINQ_THROW_UNLESS(position.x != position.y,
                     "cost term '" << name << "': " << field
                                   << " x and y dims must differ, both are " << position.x);
}

void CheckPolyline(const std::string& name, const char* field,
                   const std::shared_ptr<const Polyline2>& polyline) {
  FLINQ_THROW_UNLESS(polyline != nullptr,
                     "cost term '" << name << "': " << field << " polyline must not be null");
}

int RequiredDim(const PositionDims& position) { return std::max(position.x, position.y) + 1; }

bool IsPosition(int entry, const PositionDims& position) {
  return entry == position.x || entry == position.y;
}

Point2 PositionOf(const VectorCRef& v, const PositionDims& position) {
  return Point2(v(position.x), v(position.y));
}

void AddPositionGradient(const PositionDims& position, const Eigen::Vector2d& g, VectorRef grad) {
  grad(position.x) += g(0);
  grad(position.y) += g(1);
}

// Adds h to the rows of `rows` and the columns of `cols`.
void AddBlock(const PositionDims& rows, const PositionDims& cols, const Eigen::Matrix2d& h,
              MatrixRef hess) {
  hess(rows.x, cols.x) += h(0, 0);
  hess(rows.x, cols.y) += h(0, 1);
  hess(rows.y, cols.x) += h(1, 0);
  hess(rows.y, cols.y) += h(1, 1);
}

// The FinalTimeCost base needs the wrapped term's name and weight before the body can check
// it; every dereference in the initializer goes through here, whatever the argument order.
const CostTerm& NonNull(const std::shared_ptr<const CostTerm>& term) {
  FLINQ_THROW_UNLESS(term != nullptr, "FinalTimeCost: wrapped term must not be null");
  return *term;
}

}  // namespace

LaneCenterCost::LaneCenterCost(std::string name, double weight,
                               std::shared_ptr<const Polyline2> lane, PositionDims position)
    : CostTerm(std::move(name), weight), lane_(std::move(lane)), position_(position) {
  CheckPolyline(this->name(), "lane", lane_);
  CheckPosition(this->name(), "position", position_);
}

int LaneCenterCost::required_dim() const { return RequiredDim(position_); }
bool LaneCenterCost::Reads(int entry) const { return IsPosition(entry, position_); }

double LaneCenterCost::Evaluate(double /*t*/, const VectorCRef& v) const {
  const double d = lane_->Project(PositionOf(v, position_)).distance;
  return 0.5 * weight() * d * d;
}

void LaneCenterCost::AddDerivatives(double /*t*/, const VectorCRef& v, VectorRef grad,
                                    MatrixRef hess) const {
  const Point2 p = PositionOf(v, position_);
  const PolylineProjection proj = lane_->Project(p);
  AddPositionGradient(position_, weight() * (p - proj.closest), grad);
  // Against an interior the distance grows only along the normal: nnᵀ = I − ttᵀ.
  Eigen::Matrix2d h = Eigen::Matrix2d::Identity();
  if (!proj.at_vertex) h -= proj.tangent * proj.tangent.transpose();
  AddBlock(position_, position_, weight() * h, hess);
}

void LaneCenterCost::AddGradient(double /*t*/, const VectorCRef& v, VectorRef grad) const {
  const Point2 p = PositionOf(v, position_);
  AddPositionGradient(position_, weight() * (p - lane_->Project(p).closest), grad);
}

LaneBoundaryCost::LaneBoundaryCost(std::string name, double weight,
                                   std::shared_ptr<const Polyline2> lane, PositionDims position,
                                   double offset, Side side)
    : CostTerm(std::move(name), weight),
      lane_(std::move(lane)),
      position_(position),
      offset_(offset),
      side_(side) {
  CheckPolyline(this->name(), "lane", lane_);
  CheckPosition(this->name(), "position", position_);
  CheckFinite("offset", offset_);
}

int LaneBoundaryCost::required_dim() const { return RequiredDim(position_); }
bool LaneBoundaryCost::Reads(int entry) const { return IsPosition(entry, position_); }

double LaneBoundaryCost::Evaluate(double /*t*/, const VectorCRef& v) const {
  const double s = lane_->Project(PositionOf(v, position_)).signed_distance;
  if (!IsBeyond(s, offset_, side_)) return 0.0;
  return 0.5 * weight() * (s - offset_) * (s - offset_);
}

// Inlined into both callers, so that AddDerivatives costs what it did before AddGradient.
template <bool kHessian>
EIGEN_ALWAYS_INLINE void LaneBoundaryCost::Accumulate(const VectorCRef& v, VectorRef grad,
                                                      MatrixRef* hess) const {
  const Point2 p = PositionOf(v, position_);
  const PolylineProjection proj = lane_->Project(p);
  const double s = proj.signed_distance;
  if (!IsBeyond(s, offset_, side_)) return;
  // Right normal of the segment: s = n_r·(p − a) against its interior. It also stands in for
  // the direction when p sits on a vertex, where σ(p − v)/‖p − v‖ is undefined.
  Eigen::Vector2d grad_s(proj.tangent.y(), -proj.tangent.x());
  Eigen::Matrix2d hess_s = Eigen::Matrix2d::Zero();
  if (proj.at_vertex && proj.distance >= kMinDistance) {
    // s = σ‖p − v‖: the signed point distance to the vertex.
    const double sigma = s >= 0.0 ? 1.0 : -1.0;
    const Eigen::Vector2d e = (p - proj.closest) / proj.distance;
    grad_s = sigma * e;
    hess_s = (sigma / proj.distance) * (Eigen::Matrix2d::Identity() - e * e.transpose());
  }
  const double excess = s - offset_;
  AddPositionGradient(position_, weight() * excess * grad_s, grad);
  if constexpr (kHessian) {
    AddBlock(position_, position_, weight() * (grad_s * grad_s.transpose() + excess * hess_s),
             *hess);
  }
}

void LaneBoundaryCost::AddDerivatives(double /*t*/, const VectorCRef& v, VectorRef grad,
                                      MatrixRef hess) const {
  Accumulate<true>(v, grad, &hess);
}

void LaneBoundaryCost::AddGradient(double /*t*/, const VectorCRef& v, VectorRef grad) const {
  Accumulate<false>(v, grad, nullptr);
}

RouteProgressCost::RouteProgressCost(std::string name, double weight,
                                     std::shared_ptr<const Polyline2> route, PositionDims position,
                                     double speed, std::optional<double> initial_arc_length,
                                     double initial_time)
    : CostTerm(std::move(name), weight),
      route_(std::move(route)),
      position_(position),
      speed_(speed),
      initial_arc_length_(initial_arc_length),
      initial_time_(initial_time) {
  CheckPolyline(this->name(), "route", route_);
  CheckPosition(this->name(), "position", position_);
  CheckFinite("speed", speed_);
  if (initial_arc_length_) CheckFinite("initial_arc_length", *initial_arc_length_);
  CheckFinite("initial_time", initial_time_);
}

int RouteProgressCost::required_dim() const { return RequiredDim(position_); }
bool RouteProgressCost::Reads(int entry) const { return IsPosition(entry, position_); }

Point2 RouteProgressCost::TargetAt(double s0, double t) const {
  return route_->PointAt(s0 + speed_ * (t - initial_time_));
}

double RouteProgressCost::StartParameter(const VectorCRef& x0) const {
  return route_->Project(PositionOf(x0, position_)).arc_length;
}

double RouteProgressCost::Evaluate(double t, const VectorCRef& v) const {
  return EvaluateAtStart(initial_arc_length_.value_or(kNoStart), t, v);
}

void RouteProgressCost::AddDerivatives(double t, const VectorCRef& v, VectorRef grad,
                                       MatrixRef hess) const {
  AddDerivativesAtStart(initial_arc_length_.value_or(kNoStart), t, v, grad, hess);
}

void RouteProgressCost::AddGradient(double t, const VectorCRef& v, VectorRef grad) const {
  AddGradientAtStart(initial_arc_length_.value_or(kNoStart), t, v, grad);
}

double RouteProgressCost::EvaluateAtStart(double start, double t, const VectorCRef& v) const {
  const double s0 = initial_arc_length_.value_or(start);
  return 0.5 * weight() * (PositionOf(v, position_) - TargetAt(s0, t)).squaredNorm();
}

void RouteProgressCost::AddDerivativesAtStart(double start, double t, const VectorCRef& v,
                                              VectorRef grad, MatrixRef hess) const {
  AddGradientAtStart(start, t, v, grad);
  AddBlock(position_, position_, weight() * Eigen::Matrix2d::Identity(), hess);
}

void RouteProgressCost::AddGradientAtStart(double start, double t, const VectorCRef& v,
                                           VectorRef grad) const {
  const double s0 = initial_arc_length_.value_or(start);
  AddPositionGradient(position_, weight() * (PositionOf(v, position_) - TargetAt(s0, t)), grad);
}

ProximityCost::ProximityCost(std::string name, double weight, PositionDims p, PositionDims q,
                             double threshold)
    : CostTerm(std::move(name), weight), p_(p), q_(q), threshold_(threshold) {
  CheckPosition(this->name(), "p", p_);
  CheckPosition(this->name(), "q", q_);
  FLINQ_THROW_UNLESS(p_.x != q_.x && p_.x != q_.y && p_.y != q_.x && p_.y != q_.y,
                     "cost term '" << this->name() << "': positions p (" << p_.x << ", " << p_.y
                                   << ") and q (" << q_.x << ", " << q_.y
                                   << ") must use distinct dims");
  FLINQ_THROW_UNLESS(std::isfinite(threshold_) && threshold_ > 0.0,
                     "cost term '" << this->name()
                                   << "': threshold must be positive and finite, got "
                                   << threshold_);
}

int ProximityCost::required_dim() const { return std::max(RequiredDim(p_), RequiredDim(q_)); }
bool ProximityCost::Reads(int entry) const {
  return IsPosition(entry, p_) || IsPosition(entry, q_);
}

double ProximityCost::Evaluate(double /*t*/, const VectorCRef& v) const {
  const double delta = (PositionOf(v, p_) - PositionOf(v, q_)).norm();
  if (delta >= threshold_) return 0.0;
  return 0.5 * weight() * (threshold_ - delta) * (threshold_ - delta);
}

template <bool kHessian>
EIGEN_ALWAYS_INLINE void ProximityCost::Accumulate(const VectorCRef& v, VectorRef grad,
                                                   MatrixRef* hess) const {
  const Eigen::Vector2d diff = PositionOf(v, p_) - PositionOf(v, q_);
  const double delta = diff.norm();
  if (delta >= threshold_ || delta < kMinDistance) return;
  const Eigen::Vector2d e = diff / delta;
  const double gap = threshold_ - delta;
  const Eigen::Vector2d grad_p = -weight() * gap * e;
  AddPositionGradient(p_, grad_p, grad);
  AddPositionGradient(q_, -grad_p, grad);
  if constexpr (kHessian) {
    const Eigen::Matrix2d eet = e * e.transpose();
    const Eigen::Matrix2d h_pp =
        weight() * (eet - (gap / delta) * (Eigen::Matrix2d::Identity() - eet));
    AddBlock(p_, p_, h_pp, *hess);
    AddBlock(q_, q_, h_pp, *hess);
    AddBlock(p_, q_, -h_pp, *hess);
    AddBlock(q_, p_, -h_pp, *hess);
  }
}

void ProximityCost::AddDerivatives(double /*t*/, const VectorCRef& v, VectorRef grad,
                                   MatrixRef hess) const {
  Accumulate<true>(v, grad, &hess);
}

void ProximityCost::AddGradient(double /*t*/, const VectorCRef& v, VectorRef grad) const {
  Accumulate<false>(v, grad, nullptr);
}

FinalTimeCost::FinalTimeCost(std::shared_ptr<const CostTerm> term, double start_time)
    : CostTerm(NonNull(term).name(), NonNull(term).weight()),
      term_(std::move(term)),
      start_time_(start_time) {
  CheckFinite("start_time", start_time_);
}

double FinalTimeCost::Evaluate(double t, const VectorCRef& v) const {
  return Active(t) ? term_->Evaluate(t, v) : 0.0;
}

void FinalTimeCost::AddDerivatives(double t, const VectorCRef& v, VectorRef grad,
                                   MatrixRef hess) const {
  if (Active(t)) term_->AddDerivatives(t, v, grad, hess);
}

void FinalTimeCost::AddGradient(double t, const VectorCRef& v, VectorRef grad) const {
  if (Active(t)) term_->AddGradient(t, v, grad);
}

double FinalTimeCost::EvaluateAtStart(double start, double t, const VectorCRef& v) const {
  return Active(t) ? term_->EvaluateAtStart(start, t, v) : 0.0;
}

void FinalTimeCost::AddDerivativesAtStart(double start, double t, const VectorCRef& v,
                                          VectorRef grad, MatrixRef hess) const {
  if (Active(t)) term_->AddDerivativesAtStart(start, t, v, grad, hess);
}

void FinalTimeCost::AddGradientAtStart(double start, double t, const VectorCRef& v,
                                       VectorRef grad) const {
  if (Active(t)) term_->AddGradientAtStart(start, t, v, grad);
}

}  // namespace flinq
