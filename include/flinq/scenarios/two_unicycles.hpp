// SPDX-License-Identifier: BSD-3-Clause
// A small game for newcomers: two unicycles meet in the two lanes of a straight road.
#pragma once

#include <memory>

#include "flinq/solver/game_problem.hpp"

namespace flinq {

struct TwoUnicyclesConfig {
  int horizon{50};
  double dt{0.1};
  double distance{10.0};        ///< m between the starts, each the other's finish line
  double lateral_offset{0.5};   ///< m off the axis at the start, inside the player's own lane
  double lane_center{1.0};      ///< m of each lane's centre off the axis: lanes 2 m wide
  double speed{2.0};            ///< initial and nominal speed, m/s
  double safety_distance{2.0};  ///< proximity threshold d0, m
};

/// Each player has a goal to be past the other's start in the last second (a semiquadratic
/// cost on p_x, so that it never asks a player to stop), a lane cost on its own lane's centre
/// (the left player's at +lane_center, the right's at −lane_center), a nominal speed, a
/// proximity cost to the other, and quadratic control costs.
std::shared_ptr<GameProblem> MakeTwoUnicycles(const TwoUnicyclesConfig& config = {});

}  // namespace flinq
