// SPDX-License-Identifier: BSD-3-Clause
// Feedback linearization of Unicycle4D in the outputs (p_x, p_y): ξ = (p_x, p_y, v_x, v_y).
#pragma once

#include "flinq/flat/flat_model.hpp"
#include "flinq/models/unicycle_4d.hpp"

namespace flinq {

/// λ(ξ) = (p_x, p_y, atan2(v_y, v_x), ‖(v_x, v_y)‖); z = (p̈_x, p̈_y);
/// M⁻¹ = [[−sinθ/v, cosθ/v], [cosθ, sinθ]] (rows ω, a), m = 0 (paper eq. unicycle_decoupling).
/// Singular where the speed ‖(v_x, v_y)‖ is below `min_speed`.
class FlatUnicycle4D final : public FlatModel {
 public:
  enum FlatIndex { kPx = 0, kPy = 1, kVx = 2, kVy = 3 };

  /// Throws InvalidArgument unless min_speed is positive and finite.
  explicit FlatUnicycle4D(double min_speed = 1e-2);

  const ControlAffineDynamics& dynamics() const override { return model_; }
  std::string name() const override { return "FlatUnicycle4D"; }
  int relative_degree() const override { return 2; }
  void ToFlatState(const VectorCRef& x, VectorRef xi) const override;
  void FromFlatState(const VectorCRef& xi, VectorRef x) const override;
  void Decoupling(const VectorCRef& x, MatrixRef M, VectorRef m) const override;
  void LinearizingControl(const VectorCRef& x, const VectorCRef& z, VectorRef u) const override;
  bool IsSingular(const VectorCRef& xi, std::string* reason = nullptr) const override;
  void MapDerivatives(const VectorCRef& xi, const VectorCRef& z,
                      FlatMapDerivatives& out) const override;
  void MapJacobians(const VectorCRef& xi, const VectorCRef& z,
                    FlatMapDerivatives& out) const override;

 private:
  Unicycle4D model_;
  double min_speed_;
};

}  // namespace flinq
