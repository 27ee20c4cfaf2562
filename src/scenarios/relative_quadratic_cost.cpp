// SPDX-License-Identifier: BSD-3-Clause
#include "relative_quadratic_cost.hpp"

#include <algorithm>
#include <utility>

#include "flinq/core/check.hpp"

namespace flinq {

RelativeQuadraticCost::RelativeQuadraticCost(std::string name, double weight, std::vector<int> dims,
                                             std::vector<int> other_dims,
                                             std::vector<double> nominal)
    : CostTerm(std::move(name), weight),
      dims_(std::move(dims)),
      other_dims_(std::move(other_dims)),
      nominal_(std::move(nominal)) {
  FLINQ_THROW_UNLESS(
      !dims_.empty() && dims_.size() == other_dims_.size() && dims_.size() == nominal_.size(),
      this->name() << ": dims, other dims and nominal must have the same, "
                      "non-zero length");
  for (std::size_t d = 0; d < dims_.size(); ++d) {
    CheckDim("dims", dims_[d]);
    CheckDim("other dims", other_dims_[d]);
    CheckFinite("nominal", nominal_[d]);
    FLINQ_THROW_UNLESS(dims_[d] != other_dims_[d], this->name()
                                                       << ": a dim cannot be compared with itself");
  }
}

int RelativeQuadraticCost::required_dim() const {
  return 1 + std::max(*std::max_element(dims_.begin(), dims_.end()),
                      *std::max_element(other_dims_.begin(), other_dims_.end()));
}

double RelativeQuadraticCost::Evaluate(double /*t*/, const VectorCRef& v) const {
  double sum = 0.0;
  for (std::size_t d = 0; d < dims_.size(); ++d) {
    const double e = v(dims_[d]) - v(other_dims_[d]) - nominal_[d];
    sum += e * e;
  }
  return 0.5 * weight() * sum;
}

void RelativeQuadraticCost::AddDerivatives(double /*t*/, const VectorCRef& v, VectorRef grad,
                                           MatrixRef hess) const {
  const double w = weight();
  for (std::size_t d = 0; d < dims_.size(); ++d) {  // AddGradient's gradient, with the Hessian
    const int a = dims_[d], b = other_dims_[d];
    const double e = v(a) - v(b) - nominal_[d];
    grad(a) += w * e;
    grad(b) -= w * e;
    hess(a, a) += w;
    hess(b, b) += w;
    hess(a, b) -= w;
    hess(b, a) -= w;
  }
}

void RelativeQuadraticCost::AddGradient(double /*t*/, const VectorCRef& v, VectorRef grad) const {
  const double w = weight();
  for (std::size_t d = 0; d < dims_.size(); ++d) {
    const int a = dims_[d], b = other_dims_[d];
    const double e = v(a) - v(b) - nominal_[d];
    grad(a) += w * e;
    grad(b) -= w * e;
  }
}

}  // namespace flinq
