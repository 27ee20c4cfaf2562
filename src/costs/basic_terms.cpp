// SPDX-License-Identifier: BSD-3-Clause
#include "flinq/costs/basic_terms.hpp"

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <utility>

#include "flinq/core/check.hpp"

namespace flinq {

namespace {

// Below this norm the direction of (v_a, v_b) is undefined.
constexpr double kMinNorm = 1e-9;

void CheckDistinct(const std::string& name, int dim_a, int dim_b) {
  FLINQ_THROW_UNLESS(dim_a != dim_b,
                     "cost term '" << name << "': dim_a and dim_b must differ, both are " << dim_a);
}

// Adds the 2×2 block h to the (a, b) rows and columns of hess.
void AddPlanarBlock(int a, int b, const Eigen::Matrix2d& h, MatrixRef hess) {
  hess(a, a) += h(0, 0);
  hess(a, b) += h(0, 1);
  hess(b, a) += h(1, 0);
  hess(b, b) += h(1, 1);
}

// Derivatives of ½w(ρ − c)² with ρ = ‖(v_a, v_b)‖, for a centre c (nominal or threshold); the
// Hessian only when `hess` is given.
void AddNormDerivatives(double weight, double center, int dim_a, int dim_b, const VectorCRef& v,
                        VectorRef grad, MatrixRef* hess) {
  const Eigen::Vector2d planar(v(dim_a), v(dim_b));
  const double rho = planar.norm();
  if (rho < kMinNorm) {
    if (hess) AddPlanarBlock(dim_a, dim_b, weight * Eigen::Matrix2d::Identity(), *hess);
    return;
  }
  const Eigen::Vector2d e = planar / rho;
  grad(dim_a) += weight * (rho - center) * e(0);
  grad(dim_b) += weight * (rho - center) * e(1);
  if (!hess) return;
  const Eigen::Matrix2d eet = e * e.transpose();
  AddPlanarBlock(dim_a, dim_b,
                 weight * (eet + ((rho - center) / rho) * (Eigen::Matrix2d::Identity() - eet)),
                 *hess);
}

}  // namespace

QuadraticCost::QuadraticCost(std::string name, double weight, std::vector<int> dims,
                             std::vector<double> nominal)
    : CostTerm(std::move(name), weight), dims_(std::move(dims)), nominal_(std::move(nominal)) {
  FLINQ_THROW_UNLESS(!dims_.empty(), "cost term '" << this->name() << "': dims must not be empty");
  FLINQ_THROW_UNLESS(nominal_.size() == dims_.size(),
                     "cost term '" << this->name() << "': " << dims_.size() << " dims but "
                                   << nominal_.size() << " nominal values");
  for (std::size_t i = 0; i < dims_.size(); ++i) {
    CheckDim("dim", dims_[i]);
    CheckFinite("nominal", nominal_[i]);
  }
}

QuadraticCost::QuadraticCost(std::string name, double weight, std::vector<int> dims, double nominal)
    : QuadraticCost(std::move(name), weight, dims, std::vector<double>(dims.size(), nominal)) {}

int QuadraticCost::required_dim() const {
  return *std::max_element(dims_.begin(), dims_.end()) + 1;
}

bool QuadraticCost::Reads(int entry) const {
  return std::find(dims_.begin(), dims_.end(), entry) != dims_.end();
}

double QuadraticCost::Evaluate(double /*t*/, const VectorCRef& v) const {
  double sum = 0.0;
  for (std::size_t i = 0; i < dims_.size(); ++i) {
    const double delta = v(dims_[i]) - nominal_[i];
    sum += delta * delta;
  }
  return 0.5 * weight() * sum;
}

void QuadraticCost::AddDerivatives(double /*t*/, const VectorCRef& v, VectorRef grad,
                                   MatrixRef hess) const {
  for (std::size_t i = 0; i < dims_.size(); ++i) {  // AddGradient's gradient, with the Hessian
    const int d = dims_[i];
    grad(d) += weight() * (v(d) - nominal_[i]);
    hess(d, d) += weight();
  }
}

void QuadraticCost::AddGradient(double /*t*/, const VectorCRef& v, VectorRef grad) const {
  for (std::size_t i = 0; i < dims_.size(); ++i) {
    const int d = dims_[i];
    grad(d) += weight() * (v(d) - nominal_[i]);
  }
}

SemiquadraticCost::SemiquadraticCost(std::string name, double weight, int dim, double threshold,
                                     Side side)
    : CostTerm(std::move(name), weight), dim_(dim), threshold_(threshold), side_(side) {
  CheckDim("dim", dim_);
  CheckFinite("threshold", threshold_);
}

double SemiquadraticCost::Evaluate(double /*t*/, const VectorCRef& v) const {
  const double value = v(dim_);
  if (!IsBeyond(value, threshold_, side_)) return 0.0;
  const double excess = value - threshold_;
  return 0.5 * weight() * excess * excess;
}

void SemiquadraticCost::AddDerivatives(double /*t*/, const VectorCRef& v, VectorRef grad,
                                       MatrixRef hess) const {
  if (!IsBeyond(v(dim_), threshold_, side_)) return;
  AddGradient(0.0, v, grad);
  hess(dim_, dim_) += weight();
}

void SemiquadraticCost::AddGradient(double /*t*/, const VectorCRef& v, VectorRef grad) const {
  const double value = v(dim_);
  if (IsBeyond(value, threshold_, side_)) grad(dim_) += weight() * (value - threshold_);
}

QuadraticNormCost::QuadraticNormCost(std::string name, double weight, int dim_a, int dim_b,
                                     double nominal)
    : CostTerm(std::move(name), weight), dim_a_(dim_a), dim_b_(dim_b), nominal_(nominal) {
  CheckDim("dim_a", dim_a_);
  CheckDim("dim_b", dim_b_);
  CheckDistinct(this->name(), dim_a_, dim_b_);
  CheckFinite("nominal", nominal_);
}

int QuadraticNormCost::required_dim() const { return std::max(dim_a_, dim_b_) + 1; }

double QuadraticNormCost::Evaluate(double /*t*/, const VectorCRef& v) const {
  const double rho = Eigen::Vector2d(v(dim_a_), v(dim_b_)).norm();
  return 0.5 * weight() * (rho - nominal_) * (rho - nominal_);
}

void QuadraticNormCost::AddDerivatives(double /*t*/, const VectorCRef& v, VectorRef grad,
                                       MatrixRef hess) const {
  AddNormDerivatives(weight(), nominal_, dim_a_, dim_b_, v, grad, &hess);
}

void QuadraticNormCost::AddGradient(double /*t*/, const VectorCRef& v, VectorRef grad) const {
  AddNormDerivatives(weight(), nominal_, dim_a_, dim_b_, v, grad, nullptr);
}

SemiquadraticNormCost::SemiquadraticNormCost(std::string name, double weight, int dim_a, int dim_b,
                                             double threshold, Side side)
    : CostTerm(std::move(name), weight),
      dim_a_(dim_a),
      dim_b_(dim_b),
      threshold_(threshold),
      side_(side) {
  CheckDim("dim_a", dim_a_);
  CheckDim("dim_b", dim_b_);
  CheckDistinct(this->name(), dim_a_, dim_b_);
  CheckFinite("threshold", threshold_);
}

int SemiquadraticNormCost::required_dim() const { return std::max(dim_a_, dim_b_) + 1; }

double SemiquadraticNormCost::Evaluate(double /*t*/, const VectorCRef& v) const {
  const double rho = Eigen::Vector2d(v(dim_a_), v(dim_b_)).norm();
  if (!IsBeyond(rho, threshold_, side_)) return 0.0;
  return 0.5 * weight() * (rho - threshold_) * (rho - threshold_);
}

void SemiquadraticNormCost::AddDerivatives(double /*t*/, const VectorCRef& v, VectorRef grad,
                                           MatrixRef hess) const {
  const double rho = Eigen::Vector2d(v(dim_a_), v(dim_b_)).norm();
  if (!IsBeyond(rho, threshold_, side_)) return;
  AddNormDerivatives(weight(), threshold_, dim_a_, dim_b_, v, grad, &hess);
}

void SemiquadraticNormCost::AddGradient(double /*t*/, const VectorCRef& v, VectorRef grad) const {
  const double rho = Eigen::Vector2d(v(dim_a_), v(dim_b_)).norm();
  if (!IsBeyond(rho, threshold_, side_)) return;
  AddNormDerivatives(weight(), threshold_, dim_a_, dim_b_, v, grad, nullptr);
}

}  // namespace flinq
