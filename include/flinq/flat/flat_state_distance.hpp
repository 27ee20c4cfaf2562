// SPDX-License-Identifier: BSD-3-Clause
// The trust region's distance of a flat game: measured on the nonlinear state x = λ(ξ).
#pragma once

#include <memory>
#include <vector>

#include "flinq/flat/flat_joint_dynamics.hpp"
#include "flinq/solver/state_distance.hpp"

namespace flinq {

/// a ⊖ b = λ(a) − λ(b) for flat states a and b, with every player's heading
/// (ControlAffineDynamics::heading_index) taken modulo 2π into [−π, π]: the distance the
/// reference code's trust region measured (IlqOptions::trust_region_in_nonlinear_state).
class FlatStateDistance final : public StateDistance {
 public:
  /// Throws InvalidArgument on a null flat system.
  explicit FlatStateDistance(std::shared_ptr<const FlatJointDynamics> flat);

  std::unique_ptr<StateDistanceData> CreateData() const override;
  void Difference(const VectorCRef& a, const VectorCRef& b, VectorRef difference,
                  StateDistanceData& data) const override;

 private:
  std::shared_ptr<const FlatJointDynamics> flat_;
};

}  // namespace flinq
