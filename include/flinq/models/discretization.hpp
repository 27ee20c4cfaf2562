// SPDX-License-Identifier: BSD-3-Clause
// Zero-order-hold discretization of one player's model by Euler or RK4, with exact Jacobians.
#pragma once

#include "flinq/core/types.hpp"
#include "flinq/models/control_affine_dynamics.hpp"

namespace flinq {

enum class Integrator { kEuler, kRk4 };

/// Time grid and integration scheme of a problem: t_k = k·dt, each step integrated by
/// `substeps` steps of the scheme with the input held constant (zero-order hold).
struct Discretization {
  double dt{0.1};
  Integrator integrator{Integrator::kRk4};
  int substeps{1};

  /// Throws InvalidArgument unless dt is positive and finite and substeps ≥ 1.
  void Validate() const;
};

/// Scratch buffers for one player's step; sized once for that player's dimensions.
struct StepWorkspace {
  StepWorkspace() = default;
  StepWorkspace(int nx, int nu);

  Vector k[4];          // RK stage derivatives
  Vector stage_x;       // state at which a stage is evaluated
  Vector x_sub;         // state after the current substep
  Matrix fx, fu;        // continuous Jacobians at a stage
  Matrix kx[4], ku[4];  // derivatives of the stage derivatives w.r.t. the step's x and u
  Matrix A_sub, B_sub;  // Jacobians of one substep
  Matrix A_tmp, B_tmp;  // products during substep chaining
};

/// x_next = Φ(x, u): the discrete step map of the model's continuous dynamics. (A
/// discrete-time LinearDynamics is stepped by its own pair in JointDynamics, not here.)
void IntegrateStep(const ControlAffineDynamics& model, const Discretization& discretization,
                   const VectorCRef& x, const VectorCRef& u, VectorRef x_next, StepWorkspace& ws);

/// x_next = Φ(x, u) together with its exact Jacobians A = ∂Φ/∂x and B = ∂Φ/∂u, so that the
/// LQ model and the rollout describe the same map.
void LinearizeStep(const ControlAffineDynamics& model, const Discretization& discretization,
                   const VectorCRef& x, const VectorCRef& u, VectorRef x_next, MatrixRef A,
                   MatrixRef B, StepWorkspace& ws);

}  // namespace flinq
