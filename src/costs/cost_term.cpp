// SPDX-License-Identifier: BSD-3-Clause
#include "flinq/costs/cost_term.hpp"

#include <cmath>
#include <utility>

#include "flinq/core/check.hpp"

namespace flinq {

CostTerm::CostTerm(std::string name, double weight) : name_(std::move(name)), weight_(weight) {
  FLINQ_THROW_UNLESS(!name_.empty(), "cost term: name must not be empty");
  FLINQ_THROW_UNLESS(
      std::isfinite(weight_) && weight_ >= 0.0,
      "cost term '" << name_ << "': weight must be non-negative and finite, got " << weight_);
}

void CostTerm::CheckFinite(const char* field, double value) const {
  FLINQ_THROW_UNLESS(std::isfinite(value),
                     "cost term '" << name_ << "': " << field << " must be finite, got " << value);
}

void CostTerm::CheckDim(const char* field, int dim) const {
  FLINQ_THROW_UNLESS(dim >= 0,
                     "cost term '" << name_ << "': " << field << " must be >= 0, got " << dim);
}

}  // namespace flinq
