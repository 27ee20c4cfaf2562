// SPDX-License-Identifier: BSD-3-Clause
// Games posed in feedback-linearized coordinates, and the solver that returns both x and ξ.
#pragma once

#include <memory>
#include <vector>

#include "flinq/flat/flat_joint_dynamics.hpp"
#include "flinq/solver/game_problem.hpp"
#include "flinq/solver/ilq_solver.hpp"

namespace flinq {

/// A game on the flat system: `problem` has the FlatJointDynamics `flat`, costs in (ξ, z),
/// initial state ξ0 = ξ(x0) and the FlatStateDistance of `flat` (a trust region in x).
struct FlatGame {
  std::shared_ptr<const FlatJointDynamics> flat;
  std::shared_ptr<const GameProblem> problem;
  Vector x0;  ///< the start in x: λ(ξ0) but for its headings' branch, which ξ0 does not keep
};

/// Builds a flat game from costs already written on (ξ, z) (paper §VI-C) and x0 in x
/// coordinates. Throws InvalidArgument, naming the player, if ξ(x0) is singular.
FlatGame MakeFlatGame(std::shared_ptr<const FlatJointDynamics> flat,
                      std::vector<std::shared_ptr<const PlayerCostModel>> flat_costs,
                      const Vector& x0, int horizon, double initial_time = 0.0);

/// The flat game of an (x, u) problem whose dynamics is a JointDynamics of flat-capable
/// players: same dt and horizon, every cost wrapped in a TransformedCost. Throws
/// InvalidArgument naming the player whose model is not feedback linearizable, or whose
/// initial state is singular.
FlatGame MakeTransformedFlatGame(const GameProblem& problem, bool drop_control_state_terms);

/// The feedback-linearized solve's result in both coordinate sets.
struct FlatResults {
  IlqResults flat;       ///< ξ (states), z (controls), strategies in ξ, costs
  Trajectory nonlinear;  ///< x = λ(ξ) and u = u(x, z) at every step
};

/// Algorithm 1 of the paper: IlqSolver on the flat game (its linear dynamics are
/// linearized once), then the trajectory mapped back to (x, u).
class FlatIlqSolver {
 public:
  FlatIlqSolver(FlatGame game, IlqOptions options);

  /// From the flat game's initial state.
  const FlatResults& Solve();
  /// From ξ0 = ξ(x0), x0 a nonlinear state, as IlqSolver::Solve(ξ0): one solver serves any
  /// number of starts, allocating nothing after the first. Throws InvalidArgument, naming the
  /// player, where ξ0 is singular.
  const FlatResults& Solve(const VectorCRef& x0);
  /// Warm start from a trajectory in (ξ, z) and its gains, as IlqSolver::Solve.
  const FlatResults& Solve(const Trajectory& initial, const std::vector<Matrix>& feedback);
  const FlatResults& Solve(const VectorCRef& x0, const Trajectory& initial,
                           const std::vector<Matrix>& feedback);
  const FlatGame& game() const { return game_; }
  IlqSolver& solver() { return solver_; }

 private:
  /// x = λ(ξ) and u = u(x, z) along the solution, every heading continuous from `start`'s.
  const FlatResults& MapBack(const VectorCRef& start);
  /// ξ0 = ξ(x0), checked.
  const Vector& FlatStart(const VectorCRef& x0);
  FlatGame game_;
  IlqSolver solver_;
  FlatResults results_;
  Vector xi0_;
};

}  // namespace flinq
