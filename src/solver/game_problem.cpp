// SPDX-License-Identifier: BSD-3-Clause
#include "flinq/solver/game_problem.hpp"

#include <cmath>

#include "flinq/core/check.hpp"

namespace flinq {

void GameProblem::Validate() const {
  FLINQ_THROW_UNLESS(dynamics != nullptr, "problem.dynamics is null");
  const GameDims& d = dynamics->dims();
  FLINQ_THROW_UNLESS(static_cast<int>(costs.size()) == d.num_players(),
                     "problem.costs has " << costs.size() << " entries but the game has "
                                          << d.num_players() << " players");
  for (int i = 0; i < d.num_players(); ++i) {
    FLINQ_THROW_UNLESS(costs[i] != nullptr, "problem.costs[" << i << "] is null");
    FLINQ_THROW_UNLESS(costs[i]->dims() == d,
                       "problem.costs[" << i << "] was built for other game dimensions");
  }
  FLINQ_THROW_UNLESS(initial_state.size() == d.nx(), "problem.initial_state has "
                                                         << initial_state.size()
                                                         << " entries, expected nx = " << d.nx());
  FLINQ_THROW_UNLESS(initial_state.allFinite(), "problem.initial_state is not finite");
  FLINQ_THROW_UNLESS(horizon >= 1, "problem.horizon must be at least 1 step, got " << horizon);
  FLINQ_THROW_UNLESS(std::isfinite(initial_time),
                     "problem.initial_time must be finite, got " << initial_time);
}

}  // namespace flinq
