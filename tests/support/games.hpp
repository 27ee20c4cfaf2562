// SPDX-License-Identifier: BSD-3-Clause
// Small games shared by the solver tests.
#pragma once

#include <memory>

#include "flinq/costs/basic_terms.hpp"
#include "flinq/costs/player_cost.hpp"
#include "flinq/models/joint_dynamics.hpp"
#include "flinq/models/linear_dynamics.hpp"
#include "flinq/scenarios/two_unicycles.hpp"
#include "flinq/solver/game_problem.hpp"

namespace flinq::testing {

/// The newcomers' example game with the defaults the solver tests were written for.
inline std::shared_ptr<GameProblem> TwoUnicyclesSwapping() { return MakeTwoUnicycles(); }

/// Two players on a shared linear double integrator per axis (an LQ game once discretized
/// by Euler), each tracking its own nominal state with quadratic costs.
inline std::shared_ptr<GameProblem> LinearQuadraticGame(int horizon = 40) {
  auto problem = std::make_shared<GameProblem>();
  Matrix A(2, 2), B(2, 1);
  A << 0.0, 1.0, 0.0, 0.0;
  B << 0.0, 1.0;
  auto player = std::make_shared<LinearDynamics>(LinearDynamics::Continuous(A, B));
  problem->dynamics = std::make_shared<JointDynamics>(
      std::vector<std::shared_ptr<const ControlAffineDynamics>>{player, player},
      Discretization{0.1, Integrator::kEuler, 1});
  const GameDims& dims = problem->dynamics->dims();
  for (int i = 0; i < 2; ++i) {
    auto cost = std::make_shared<PlayerCost>(dims);
    cost->AddStateTerm(std::make_shared<QuadraticCost>(
        "track", 1.0 + i, std::vector<int>{2 * i, 2 * i + 1}, std::vector<double>{1.0, 0.0}));
    // Couples the players: each cost also reads the other player's position.
    cost->AddStateTerm(
        std::make_shared<QuadraticCost>("other_position", 0.5, std::vector<int>{2 * (1 - i)}, 0.5));
    cost->AddControlTerm(i, std::make_shared<QuadraticCost>("effort", 0.3, std::vector<int>{0}));
    problem->costs.push_back(cost);
  }
  problem->initial_state = Vector(4);
  problem->initial_state << -1.0, 0.5, 2.0, 0.0;
  problem->horizon = horizon;
  return problem;
}

}  // namespace flinq::testing
