// SPDX-License-Identifier: BSD-3-Clause
// A generated game of any size: N unicycles on a circle, each driving to the antipodal point.
#pragma once

#include <Eigen/Core>

#include "flinq/scenarios/scenario.hpp"

namespace flinq {

/// Player i starts at angle 2πi/N on the circle and must reach the opposite point, so every
/// player crosses the centre at about the same time and the proximity costs make them
/// negotiate it. The defaults suit K·dt = 5 s: 2·radius is speed · K·dt.
struct CircleCrossingConfig {
  int num_players{4};  ///< N ≥ 2
  int horizon{50};     ///< K ≥ 1
  double dt{0.1};      ///< s
  double radius{5.0};  ///< m
  double speed{2.0};   ///< initial and nominal speed, m/s
  /// rad left of the centre at the start. The circle's mirror symmetry would otherwise leave
  /// the players no side to pass on; with it every player swerves the same way.
  double heading_offset{0.1};
  double safety_distance{2.0};  ///< proximity threshold d0, m
  double goal_time{1.0};        ///< s before the end from which the goal cost applies
  double goal_weight{10.0};
  double speed_weight{1.0};
  double proximity_weight{20.0};
  double turn_rate_weight{10.0};    ///< on ω (baseline)
  double acceleration_weight{1.0};  ///< on a (baseline)
  double flat_input_weight{2.0};    ///< on z = (p̈x, p̈y) (flat)

  /// Throws InvalidArgument naming the first field that is out of range: N ≥ 2, K ≥ 1,
  /// positive dt, radius, speed, safety_distance and goal_time (at most K·dt), finite
  /// heading_offset, non-negative weights.
  void Validate() const;
};

/// Where player i starts (and, mirrored through the centre, where player (i + N/2) would).
Eigen::Vector2d CircleCrossingStart(const CircleCrossingConfig& config, int player);
/// The antipode of player i's start.
Eigen::Vector2d CircleCrossingGoal(const CircleCrossingConfig& config, int player);

/// The game for both solvers. Baseline costs on x = (px, py, θ, v), u = (ω, a): a final-time
/// goal, a nominal speed, a proximity cost to every other player, and quadratic ω and a.
/// The flat game is posed directly on ξ = (px, py, vx, vy), z = (p̈x, p̈y) (formulation
/// "direct"): the same goal and proximity, a nominal speed on ‖(vx, vy)‖ and a quadratic z.
/// Direct costs, as in every bundled game: they are simpler to differentiate than
/// transformed ones and converge for N = 2 … 6 at K = 50 and 100. Both solvers use
/// η0 = 0.5. Throws InvalidArgument on a bad config.
Scenario MakeCircleCrossing(const CircleCrossingConfig& config = {});

}  // namespace flinq
