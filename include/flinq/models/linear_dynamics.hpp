// SPDX-License-Identifier: BSD-3-Clause
// A linear time-invariant player, given in continuous time or as an exact discrete map.
#pragma once

#include "flinq/models/control_affine_dynamics.hpp"

namespace flinq {

/// ẋ = A x + B u, built with Continuous(A, B); or a discrete-time player x_{k+1} = Ad x_k + Bd u_k
/// built with Discrete(Ad, Bd, dt). A discrete player is stepped by (Ad, Bd) whatever the
/// problem's integrator (the problem's dt must equal its dt); its continuous-time view, used
/// only for inspection, is the Euler-equivalent Ac = (Ad − I)/dt, Bc = Bd/dt.
class LinearDynamics final : public ControlAffineDynamics {
 public:
  /// Throws InvalidArgument on non-square A, mismatched B, empty or non-finite entries.
  static LinearDynamics Continuous(const Matrix& A, const Matrix& B);
  /// Throws as Continuous, and unless dt is positive and finite.
  static LinearDynamics Discrete(const Matrix& A, const Matrix& B, double dt);
  /// This model with its states `position` declared the planar position (a point mass's
  /// p_x, p_y). Throws InvalidArgument unless they are two distinct states.
  LinearDynamics WithPosition(PositionDims position) const;

  const Matrix& A() const { return A_; }  ///< continuous-time A
  const Matrix& B() const { return B_; }  ///< continuous-time B
  bool is_discrete() const { return discrete_dt_ > 0.0; }
  double discrete_dt() const { return discrete_dt_; }  ///< 0 for a continuous-time player
  const Matrix& discrete_A() const { return Ad_; }
  const Matrix& discrete_B() const { return Bd_; }
  std::string name() const override { return "Linear"; }
  std::optional<PositionDims> position() const override { return position_; }
  std::vector<std::string> state_names() const override;
  std::vector<std::string> input_names() const override;
  void Drift(const VectorCRef& x, VectorRef f) const override;
  void InputMatrix(const VectorCRef& x, MatrixRef g) const override;
  void Evaluate(const VectorCRef& x, const VectorCRef& u, VectorRef xdot) const override;
  void Linearize(const VectorCRef& x, const VectorCRef& u, MatrixRef fx,
                 MatrixRef fu) const override;

 private:
  LinearDynamics(Matrix A, Matrix B);
  Matrix A_, B_;
  Matrix Ad_, Bd_;
  double discrete_dt_{0.0};
  std::optional<PositionDims> position_;
};

}  // namespace flinq
