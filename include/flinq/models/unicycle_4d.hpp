// SPDX-License-Identifier: BSD-3-Clause
// Kinematic unicycle with speed state: x = (px, py, θ, v), u = (ω, a).
#pragma once

#include "flinq/models/control_affine_dynamics.hpp"

namespace flinq {

/// ṗx = v cosθ, ṗy = v sinθ, θ̇ = ω, v̇ = a (paper eq. unicycle_dyn).
class Unicycle4D final : public ControlAffineDynamics {
 public:
  enum StateIndex { kPx = 0, kPy = 1, kTheta = 2, kV = 3 };
  enum InputIndex { kOmega = 0, kAccel = 1 };

  Unicycle4D() : ControlAffineDynamics(4, 2) {}

  std::string name() const override { return "Unicycle4D"; }
  int heading_index() const override { return kTheta; }
  std::optional<PositionDims> position() const override { return PositionDims{kPx, kPy}; }
  std::optional<FlatCounterpart> flat_counterpart() const override {
    return FlatCounterpart{"FlatUnicycle4D", {}};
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
};

}  // namespace flinq
