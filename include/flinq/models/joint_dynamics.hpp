// SPDX-License-Identifier: BSD-3-Clause
// Stacks single-player models into the joint step map of a game.
#pragma once

#include <memory>
#include <vector>

#include "flinq/models/control_affine_dynamics.hpp"
#include "flinq/models/discrete_dynamics.hpp"
#include "flinq/models/discretization.hpp"

namespace flinq {

/// Players with independent dynamics: x = (x_1, …, x_N), u = (u_1, …, u_N). A is block
/// diagonal and player j's input enters only player j's rows of B. Each player is stepped by
/// the problem's discretization (a discrete-time LinearDynamics player by its own pair).
class JointDynamics final : public DiscreteDynamics {
 public:
  /// Throws InvalidArgument on an empty player list, a null model, an invalid
  /// discretization, or a discrete-time player whose dt differs from the problem's.
  JointDynamics(std::vector<std::shared_ptr<const ControlAffineDynamics>> players,
                Discretization discretization);

  int num_players() const { return static_cast<int>(players_.size()); }
  const ControlAffineDynamics& player(int i) const { return *players_[i]; }
  const Discretization& discretization() const { return discretization_; }

  std::unique_ptr<DiscreteDynamicsData> CreateData() const override;
  void Step(const VectorCRef& x, const VectorCRef& u, VectorRef x_next,
            DiscreteDynamicsData& data) const override;
  void Linearize(const VectorCRef& x, const VectorCRef& u, MatrixRef A, MatrixRef B,
                 DiscreteDynamicsData& data) const override;
  /// True when every player is a LinearDynamics.
  bool is_linear() const override { return all_linear_; }
  JacobianSparsity sparsity() const override { return JacobianSparsity::PerPlayer(dims()); }
  /// Player i's model's position, shifted to the joint state.
  std::optional<PositionDims> position(int player) const override;

 private:
  std::vector<std::shared_ptr<const ControlAffineDynamics>> players_;
  Discretization discretization_;
  bool all_linear_{true};
};

}  // namespace flinq
