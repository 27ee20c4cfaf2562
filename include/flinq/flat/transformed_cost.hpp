// SPDX-License-Identifier: BSD-3-Clause
// A cost written on (x, u), evaluated and differentiated in flat coordinates (ξ, z).
#pragma once

#include <memory>
#include <vector>

#include "flinq/costs/player_cost_model.hpp"
#include "flinq/flat/flat_joint_dynamics.hpp"

namespace flinq {

/// How the transformed cost's Hessian treats the curvature of the maps (docs/transform.md).
enum class TransformCurvature {
  /// The exact Hessian of ℓ̃, including (∇ℓ)·∇²λ and (∇_u ℓ)·∇²u: indefinite wherever the
  /// cost's gradient is not zero, and growing like 1/v⁴ as the speed v → 0.
  kExact,
  /// Gauss–Newton: Jᵀ ∇²ℓ J with J the Jacobian of (ξ, z) ↦ (x, u); the terms in the maps'
  /// second derivatives are dropped, the gradient stays exact. Positive semidefinite wherever
  /// ∇²ℓ is, so a convex x-space cost stays convex in ξ.
  kGaussNewton,
};

/// ℓ̃(t, ξ, z) = ℓ(t, λ(ξ), u(λ(ξ), z)) (paper eq. transformed_cost), with the exact gradient
/// by the chain rule (eq. dldxi) through ∂λ/∂ξ, ∂u/∂ξ and ∂u/∂z = M⁻¹, and a Hessian chosen by
/// TransformCurvature: Gauss–Newton (default) or exact, the latter adding ∇²λ, ∇²_ξξ u and
/// ∂²u/∂z∂ξ (docs/transform.md). Either way u's ξ-dependence makes a ξ–z cross term H_ij. With
/// `drop_control_state_terms` the state dependence of u is ignored, as the paper suggests: then
/// R̃ = M⁻ᵀRM⁻¹, r̃ = M⁻ᵀr, and no control term reaches Q̃, l̃ or H̃. Values are unchanged
/// either way. The x-space quadratic is transformed in place in the output, on the mapped
/// players' non-position rows and columns only; its Q must be symmetric (a Hessian), as a
/// player whose columns there are zero is taken to have zero rows too and is not mapped.
class TransformedCost final : public PlayerCostModel {
 public:
  /// Throws InvalidArgument on null arguments or dims that differ from the flat system's.
  TransformedCost(std::shared_ptr<const PlayerCostModel> cost,
                  std::shared_ptr<const FlatJointDynamics> flat, bool drop_control_state_terms,
                  TransformCurvature curvature = TransformCurvature::kGaussNewton);

  const GameDims& dims() const override { return flat_->dims(); }
  bool ReadsInput(int j) const override { return reads_input_[j]; }
  std::unique_ptr<CostData> CreateData() const override;
  /// Shares the map evaluations with `other` if it is a TransformedCost's data with the same
  /// flat system and curvature: a stage's costs then evaluate each player's maps once.
  void ShareScratch(CostData& data, CostData& other) const override;
  /// Starts the x-space cost at x0 = λ(ξ0).
  void Start(const VectorCRef& xi0, CostData& data) const override;

  double StageCost(double t, const VectorCRef& xi, const VectorCRef& z,
                   CostData& data) const override;
  double TerminalCost(double t, const VectorCRef& xi, CostData& data) const override;
  void QuadraticizeStage(double t, const VectorCRef& xi, const VectorCRef& z, StageQuadratic& out,
                         CostData& data) const override;
  void QuadraticizeTerminal(double t, const VectorCRef& xi, MatrixRef Q, VectorRef l,
                            CostData& data) const override;

 private:
  std::shared_ptr<const PlayerCostModel> cost_;
  std::shared_ptr<const FlatJointDynamics> flat_;
  bool drop_control_state_terms_;
  TransformCurvature curvature_;
  std::vector<char> reads_input_;  // cost_->ReadsInput(j), asked once
  std::vector<char> reads_tail_;   // cost_->ReadsState of one of player j's non-positions
};

}  // namespace flinq
