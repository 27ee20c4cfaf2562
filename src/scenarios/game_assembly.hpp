// SPDX-License-Identifier: BSD-3-Clause
// Building both games of a scenario file once every part of it has been read without problems.
#pragma once

#include <vector>

#include "flinq/models/discretization.hpp"
#include "flinq/scenarios/scenario.hpp"
#include "registry.hpp"

namespace flinq::scenario_detail {

/// What the reader collected from a file in which it found no problem.
struct ReadGame {
  double dt;
  Integrator integrator;
  int substeps;
  int horizon;
  bool direct;  ///< flat.formulation "direct": flat_costs as written; else costs transformed
  bool drop_control_state_terms;
  int nx;
  const std::vector<PlayerSpec>* players;  ///< every one with a model
};

/// Fills scenario.players, .baseline and .flat (or .flat_unavailable, naming the player and
/// why); problems that only assembly finds are recorded in `r`.
void AssembleGames(Reader& r, const ReadGame& game, Scenario& scenario);

}  // namespace flinq::scenario_detail
