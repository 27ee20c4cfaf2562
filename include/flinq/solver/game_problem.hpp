// SPDX-License-Identifier: BSD-3-Clause
// An N-player finite-horizon game and its operations over the horizon: rollout, the players'
// costs, the LQ approximation, admissibility (Crocoddyl's ShootingProblem in shape).
#pragma once

#include <memory>
#include <string>
#include <tuple>
#include <vector>

#include "flinq/core/trajectory.hpp"
#include "flinq/costs/player_cost_model.hpp"
#include "flinq/lq/lq_game.hpp"
#include "flinq/models/discrete_dynamics.hpp"
#include "flinq/solver/state_distance.hpp"

namespace flinq {

/// Scratch of a GameProblem's operations, made once by GameProblem::CreateData and reused;
/// one per thread that evaluates the problem.
struct GameData {
  std::unique_ptr<DiscreteDynamicsData> dynamics;
  std::vector<std::unique_ptr<CostData>> costs;  ///< one per player
  Vector dx, u;                                  ///< one step's x − x̄ and input
  /// Linear dynamics: the Jacobians were written once (GameProblem::Linearize).
  bool linearized{false};
};

/// Immutable description of a game on the grid t_k = initial_time + k·dt, k = 0 … K, with
/// the operations every algorithm performs on it. dt (and the integrator) belong to
/// `dynamics`. `initial_state` is the default x0; every operation takes its x0 as an argument,
/// so that one problem serves any number of starts. Costs that depend on the start (a route's
/// initial arc length left to the start) read it from `data`, where Start puts it. The
/// operations write into caller storage and `data`, and allocate nothing.
struct GameProblem {
  std::shared_ptr<const DiscreteDynamics> dynamics;
  std::vector<std::shared_ptr<const PlayerCostModel>> costs;  ///< one per player
  Vector initial_state;
  int horizon{0};  ///< K, the number of steps
  double initial_time{0.0};
  /// What a trust region measured in the problem's own distance
  /// (IlqOptions::trust_region_in_nonlinear_state) measures; null: the states' difference.
  std::shared_ptr<const StateDistance> state_distance;

  /// Throws InvalidArgument naming the field at fault: null dynamics or cost, a cost per
  /// player, matching dims, initial_state size and finiteness, horizon ≥ 1.
  void Validate() const;
  const GameDims& dims() const { return dynamics->dims(); }
  double dt() const { return dynamics->dt(); }
  double time(int k) const { return initial_time + k * dt(); }

  /// Scratch for the operations, its costs started at initial_state.
  GameData CreateData() const;
  /// Starts every player's cost at x0 in `data` (PlayerCostModel::Start): the costs that
  /// depend on the start measure from x0 until the next Start. No allocation.
  void Start(const VectorCRef& x0, GameData& data) const;

  /// x_0 = x0, x_{k+1} = f(x_k, u_k) with u_k written by `control(k, x_k, u_k)` (u_k a
  /// Vector of size nu, x_k a column of out.states). True if every state and input is finite.
  template <class ControlLaw>
  bool Rollout(const VectorCRef& x0, ControlLaw&& control, Trajectory& out, GameData& data) const;
  /// The rollout of the feedback strategy u_k = ū_k − P_k (x_k − x̄_k) − η α_k about
  /// `reference` (x̄, ū) with step η = `step`.
  bool Rollout(const VectorCRef& x0, const Trajectory& reference, const FeedbackStrategy& strategy,
               double step, Trajectory& out, GameData& data) const;

  /// J_i = ℓ_i^K(t_K, x_K) + Σ_{k<K} ℓ_i(t_k, x_k, u_k) of player i along the trajectory.
  double Cost(int player, const Trajectory& trajectory, GameData& data) const;
  /// Every player's J_i into `costs` (size N).
  void Costs(const Trajectory& trajectory, VectorRef costs, GameData& data) const;

  /// Writes A_k, B_k of the dynamics along the trajectory into the matrices that
  /// `jacobians(k)` returns (a tuple of two Matrix references, zeroed once by the caller).
  /// Linear dynamics are linearized once per `data`: later calls write nothing and return
  /// false, so the caller keeps its matrices between calls.
  template <class StageJacobians>
  bool Linearize(const Trajectory& trajectory, StageJacobians&& jacobians, GameData& data) const;
  /// Linearize into the stages of an LQ game.
  bool Linearize(const Trajectory& trajectory, LqGame& game, GameData& data) const;
  /// Player i's stage quadratic at (t_k, x_k, u_k), and its terminal Hessian and gradient at
  /// x_K (PlayerCostModel::QuadraticizeStage and QuadraticizeTerminal).
  void QuadraticizeStage(int player, int k, const Trajectory& trajectory, StageQuadratic& out,
                         GameData& data) const;
  void QuadraticizeTerminal(int player, const Trajectory& trajectory, MatrixRef Q, VectorRef l,
                            GameData& data) const;
  /// Every player's stage and terminal quadratics into an LQ game.
  void Quadraticize(const Trajectory& trajectory, LqGame& game, GameData& data) const;
  /// What the stationarity measure reads of the LQ game's costs (StationarityEvaluator): every
  /// player's stage gradients and own-input Hessians (PlayerCostModel::QuadraticizeStageGradient)
  /// and terminal quadratics, equal to Quadraticize's; the other Hessians are left stale until
  /// Quadraticize completes the game.
  void QuadraticizeGradients(const Trajectory& trajectory, LqGame& game, GameData& data) const;

  /// Whether every state is one where the dynamics are defined; if not, `reason` (when
  /// given) becomes "step k, <why>" for the first such step (this allocates).
  bool Admissible(const Trajectory& trajectory, std::string* reason = nullptr) const;
};

template <class ControlLaw>
bool GameProblem::Rollout(const VectorCRef& x0, ControlLaw&& control, Trajectory& out,
                          GameData& data) const {
  out.states.col(0) = x0;
  for (int k = 0; k < horizon; ++k) {
    control(k, out.states.col(k), data.u);
    out.controls.col(k) = data.u;
    dynamics->Step(out.states.col(k), data.u, out.states.col(k + 1), *data.dynamics);
  }
  return out.states.allFinite() && out.controls.allFinite();
}

template <class StageJacobians>
bool GameProblem::Linearize(const Trajectory& trajectory, StageJacobians&& jacobians,
                            GameData& data) const {
  const bool linear = dynamics->is_linear();
  if (linear && data.linearized) return false;
  for (int k = 0; k < horizon; ++k) {
    auto [A, B] = jacobians(k);
    if (linear && k > 0) {
      auto [A0, B0] = jacobians(0);
      A = A0;
      B = B0;
    } else {
      dynamics->Linearize(trajectory.states.col(k), trajectory.controls.col(k), A, B,
                          *data.dynamics);
    }
  }
  data.linearized = true;
  return true;
}

}  // namespace flinq
