// SPDX-License-Identifier: BSD-3-Clause
#include "flinq/flat/flat_state_distance.hpp"

#include <cmath>
#include <utility>

#include "flinq/core/check.hpp"

namespace flinq {
namespace {

struct FlatStateDistanceData final : StateDistanceData {
  Vector x_a, x_b;  // λ(a), λ(b)
};

}  // namespace

FlatStateDistance::FlatStateDistance(std::shared_ptr<const FlatJointDynamics> flat)
    : flat_(std::move(flat)) {
  FLINQ_THROW_UNLESS(flat_ != nullptr, "flat state distance: the flat system is null");
}

std::unique_ptr<StateDistanceData> FlatStateDistance::CreateData() const {
  auto data = std::make_unique<FlatStateDistanceData>();
  data->x_a = Vector::Zero(flat_->dims().nx());
  data->x_b = data->x_a;
  return data;
}

void FlatStateDistance::Difference(const VectorCRef& a, const VectorCRef& b, VectorRef difference,
                                   StateDistanceData& data) const {
  // data comes from CreateData(); a checked cast would cost a lookup on every step.
  auto& x = static_cast<FlatStateDistanceData&>(data);
  flat_->FromFlatState(a, x.x_a);
  flat_->FromFlatState(b, x.x_b);
  difference = x.x_a - x.x_b;
  for (int h : flat_->heading_rows()) difference(h) = std::remainder(difference(h), 2.0 * kPi);
}

}  // namespace flinq
