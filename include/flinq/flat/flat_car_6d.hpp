// SPDX-License-Identifier: BSD-3-Clause
// Feedback linearization of Car6D in (p_x, p_y): ξ = (p_x, p_y, v_x, v_y, a_x, a_y).
#pragma once

#include "flinq/flat/flat_model.hpp"
#include "flinq/models/car_6d.hpp"

namespace flinq {

/// v_x = v cosθ, v_y = v sinθ, a_x = a cosθ − (v²/L) sinθ tanφ, a_y = a sinθ + (v²/L) cosθ tanφ;
/// z = (d³p_x/dt³, d³p_y/dt³). Inverse: θ = atan2(v_y, v_x), v = ‖(v_x, v_y)‖,
/// a = (v_x a_x + v_y a_y)/v and the regular form φ = atan(L (v_x a_y − v_y a_x)/v³), which
/// is defined at every heading (the reference's formula divides by sinθ). Singular where the
/// speed is below `min_speed` (M⁻¹ scales with 1/v² and λ with 1/v³).
class FlatCar6D final : public FlatModel {
 public:
  enum FlatIndex { kPx = 0, kPy = 1, kVx = 2, kVy = 3, kAx = 4, kAy = 5 };

  /// Throws InvalidArgument unless the length and min_speed are positive and finite.
  explicit FlatCar6D(double inter_axle_length = 4.0, double min_speed = 1e-2);

  const ControlAffineDynamics& dynamics() const override { return model_; }
  std::string name() const override { return "FlatCar6D"; }
  int relative_degree() const override { return 3; }
  double inter_axle_length() const { return model_.inter_axle_length(); }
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
  Car6D model_;
  double min_speed_;
};

}  // namespace flinq
