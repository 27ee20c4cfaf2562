// SPDX-License-Identifier: BSD-3-Clause
// The closed loop's step on the true dynamics, shared by `flinq mpc` (replanned strategies) and
// `flinq simulate` (a solve's saved strategies and open-loop controls): x_{k+1} = Φ(x_k, u_k) +
// w_k, with u_k chosen by the caller from x_k, and what is measured of the realized path.
#pragma once

#include <functional>
#include <memory>
#include <string>

#include "flinq/flat/flat_joint_dynamics.hpp"
#include "flinq/models/discrete_dynamics.hpp"
#include "flinq/scenarios/scenario.hpp"

namespace flinq::mpc {

/// Process noise w_k ~ N(0, σ_w² diag(scales)) added after every step, drawn from a generator
/// seeded with (seed, run): a run's noise is the same whatever steers it.
struct ProcessNoise {
  double sigma{0.0};
  Vector scales;  ///< per state entry, the sd of one unit of sigma
  unsigned seed{0};
  int run{0};
};

/// Per entry of the scenario's joint state x, the sd of one unit of σ: PerturbationScale's
/// units for p_x, p_y (1 m), θ (0.05 rad) and v (0.5 m/s); 0 (no noise) for other states.
Vector ProcessNoiseScales(const Scenario& scenario);

/// Writes u_k for state x_k at step k; returns false, with `reason`, to stop the rollout.
using StepControl =
    std::function<bool(int k, const VectorCRef& x, VectorRef u, std::string& reason)>;

/// x_{k+1} = Φ(x_k, u_k) + w_k from x0 for `steps` steps of `dynamics`, u_k from `control`.
/// Stops early when `control` refuses or a state is not finite; `realized` then keeps the
/// finite prefix x_0 … x_k, u_0 … u_{k−1}. Returns "" or why it stopped. Allocates nothing per
/// step beyond what `control` does.
std::string Rollout(const DiscreteDynamics& dynamics, const ProcessNoise& noise,
                    const VectorCRef& x0, int steps, const StepControl& control,
                    Trajectory& realized);

/// The input u that a flat strategy's z_k applies over one step of the true dynamics, which
/// hold u where the flat model holds z: the mean of the linearizing inputs at the step's start,
/// u(ξ_k, z_k), and at its end as the flat model predicts it, u(ξ⁺, z_k) with ξ⁺ its step from
/// ξ_k: the trapezoid rule for the mean of the continuous linearizing input over the step. Where
/// ξ⁺ is singular for the flat model, u(ξ_k, z_k) alone (docs/mpc.md, "The loop"). Allocates
/// nothing after construction.
class FlatInputHold {
 public:
  explicit FlatInputHold(const FlatJointDynamics& flat);
  void Input(const VectorCRef& xi, const VectorCRef& z, VectorRef u);

 private:
  const FlatJointDynamics& flat_;
  std::unique_ptr<DiscreteDynamicsData> data_;
  Vector xi_next_, u_end_;
};

/// max over players and the steps both have of ‖p_k − p̂_k‖ between the positions (p_x, p_y,
/// where each player's model has them) of two state trajectories of the scenario, m.
double MaxPositionDeviation(const Scenario& scenario, const Matrix& a, const Matrix& b);

/// J_i = Σ_{k<M} ℓ_i(t_k, x_k, u_k) + ℓ_i^K(t_M, x_M) of the scenario's (x, u) game along a
/// realized prefix of M ≥ 1 steps at absolute times; NaN for every player when M = 0.
Vector RealizedCosts(const Scenario& scenario, const Trajectory& realized);

}  // namespace flinq::mpc
