// SPDX-License-Identifier: BSD-3-Clause
// An N-player finite-horizon game: joint discrete dynamics, player costs, x0 and horizon.
#pragma once

#include <memory>
#include <vector>

#include "flinq/costs/player_cost_model.hpp"
#include "flinq/models/discrete_dynamics.hpp"

namespace flinq {

/// Immutable description of a game on the grid t_k = initial_time + k·dt, k = 0 … K.
/// dt (and the integrator) belong to `dynamics`.
struct GameProblem {
  std::shared_ptr<const DiscreteDynamics> dynamics;
  std::vector<std::shared_ptr<const PlayerCostModel>> costs;  ///< one per player
  Vector initial_state;
  int horizon{0};  ///< K, the number of steps
  double initial_time{0.0};

  /// Throws InvalidArgument naming the field at fault: null dynamics or cost, a cost per
  /// player, matching dims, initial_state size and finiteness, horizon ≥ 1.
  void Validate() const;
  const GameDims& dims() const { return dynamics->dims(); }
  double dt() const { return dynamics->dt(); }
  double time(int k) const { return initial_time + k * dt(); }
};

}  // namespace flinq
