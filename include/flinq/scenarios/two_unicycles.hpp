// SPDX-License-Identifier: BSD-3-Clause
// A small game for newcomers: two unicycles swap places on a straight road.
#pragma once

#include <memory>

#include "flinq/solver/game_problem.hpp"

namespace flinq {

struct TwoUnicyclesConfig {
  int horizon{50};
  double dt{0.1};
  double distance{10.0};        ///< m between the starts, which are each other's goals
  double lateral_offset{0.5};   ///< m off the axis, so the players know which side to pass on
  double speed{2.0};            ///< initial and nominal speed, m/s
  double safety_distance{2.0};  ///< proximity threshold d0, m
};

/// Each player has a final-time goal at the other's start (last second), a lane cost on
/// y = 0, a nominal speed, a proximity cost to the other, and quadratic control costs.
std::shared_ptr<GameProblem> MakeTwoUnicycles(const TwoUnicyclesConfig& config = {});

}  // namespace flinq
