// SPDX-License-Identifier: BSD-3-Clause
// A game assembled player by player, each in its own state and input names.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "flinq/costs/cost_term.hpp"
#include "flinq/costs/geometric_terms.hpp"
#include "flinq/models/control_affine_dynamics.hpp"
#include "flinq/models/discretization.hpp"
#include "flinq/solver/game_problem.hpp"

namespace flinq {

/// One player of a GameBuilder: maps the player's own state indices (its model's, e.g.
/// Car6D::kV) to the joint state's, where cost terms read them.
class PlayerHandle {
 public:
  int index() const { return index_; }
  /// The joint state index of this player's state entry `local`.
  int state(int local) const { return state_offset_ + local; }
  /// The joint indices of this player's position entries (e.g. Unicycle4D::kPx, kPy).
  PositionDims position(int x_local, int y_local) const { return {state(x_local), state(y_local)}; }

 private:
  friend class GameBuilder;
  PlayerHandle(int index, int state_offset) : index_(index), state_offset_(state_offset) {}
  int index_;
  int state_offset_;
};

/// Adds players (model and initial state) and their cost terms, then builds the GameProblem:
///   GameBuilder game({0.1, Integrator::kRk4, 1}, 50);
///   const PlayerHandle car = game.AddPlayer(std::make_shared<Car6D>(), x0);
///   game.AddStateTerm(car, std::make_shared<QuadraticCost>(
///       "speed", 1.0, std::vector<int>{car.state(Car6D::kV)}, 10.0));
///   game.AddControlTerm(car, std::make_shared<QuadraticCost>(
///       "jerk", 1.0, std::vector<int>{Car6D::kJerk}));
///   std::shared_ptr<GameProblem> problem = game.Build();
/// Control terms read inputs in the input's owner's own indices, as PlayerCost does.
class GameBuilder {
 public:
  GameBuilder(Discretization discretization, int horizon, double initial_time = 0.0);

  /// Throws InvalidArgument on a null model or an initial state of the wrong size.
  PlayerHandle AddPlayer(std::shared_ptr<const ControlAffineDynamics> model,
                         const VectorCRef& initial_state);
  /// A term of `player`'s cost on the joint state (charged at every stage and at the end).
  GameBuilder& AddStateTerm(const PlayerHandle& player, std::shared_ptr<const CostTerm> term);
  /// A term of `player`'s cost on its own inputs.
  GameBuilder& AddControlTerm(const PlayerHandle& player, std::shared_ptr<const CostTerm> term);
  /// A term of `player`'s cost on the inputs of `owner`.
  GameBuilder& AddControlTerm(const PlayerHandle& player, const PlayerHandle& owner,
                              std::shared_ptr<const CostTerm> term);

  /// Throws InvalidArgument as PlayerCost and GameProblem::Validate do (a term reading beyond
  /// the joint state or an input, no player, …).
  std::shared_ptr<GameProblem> Build() const;

 private:
  struct Term {
    int player;
    int owner;  // the input's owner for a control term, -1 for a state term
    std::shared_ptr<const CostTerm> term;
  };
  Discretization discretization_;
  int horizon_;
  double initial_time_;
  std::vector<std::shared_ptr<const ControlAffineDynamics>> models_;
  std::vector<double> initial_state_;
  std::vector<Term> terms_;
};

}  // namespace flinq
