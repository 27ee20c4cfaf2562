// SPDX-License-Identifier: BSD-3-Clause
// Kinematic bicycle with steering and acceleration states: x = (px, py, θ, φ, v, a), u = (ω, j).
#pragma once

#include "flinq/models/control_affine_dynamics.hpp"

namespace flinq {

/// ṗx = v cosθ, ṗy = v sinθ, θ̇ = (v/L) tanφ, φ̇ = ω, v̇ = a, ȧ = j (paper eq. bicycle_dyn,
/// with inter-axle length L and the jerk input called κ there).
class Car6D final : public ControlAffineDynamics {
 public:
  enum StateIndex { kPx = 0, kPy = 1, kTheta = 2, kPhi = 3, kV = 4, kAccel = 5 };
  enum InputIndex { kOmega = 0, kJerk = 1 };

  /// Throws InvalidArgument unless inter_axle_length is positive and finite.
  explicit Car6D(double inter_axle_length = 4.0);

  double inter_axle_length() const { return length_; }
  std::string name() const override { return "Car6D"; }
  int heading_index() const override { return kTheta; }
  std::optional<PositionDims> position() const override { return PositionDims{kPx, kPy}; }
  std::optional<FlatCounterpart> flat_counterpart() const override {
    return FlatCounterpart{"FlatCar6D", {{"inter_axle_length", length_}}};
  }
  std::vector<std::string> state_names() const override;
  std::vector<std::string> input_names() const override;
  void Drift(const VectorCRef& x, VectorRef f) const override;
  void InputMatrix(const VectorCRef& x, MatrixRef g) const override;
  void Evaluate(const VectorCRef& x, const VectorCRef& u, VectorRef xdot) const override;
  void Linearize(const VectorCRef& x, const VectorCRef& u, MatrixRef fx,
                 MatrixRef fu) const override;
  void EvaluateAndLinearize(const VectorCRef& x, const VectorCRef& u, VectorRef xdot, MatrixRef fx,
                            MatrixRef fu) const override;
  bool MultiplyStateJacobian(const double* fx, const double* m, int cols,
                             double* out) const override;

 private:
  double length_;
};

}  // namespace flinq
