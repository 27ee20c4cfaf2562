// SPDX-License-Identifier: BSD-3-Clause
#include "flinq/flat/flat_game.hpp"

#include <cmath>
#include <string>
#include <utility>

#include "flinq/core/check.hpp"
#include "flinq/flat/flat_models.hpp"
#include "flinq/flat/flat_state_distance.hpp"
#include "flinq/flat/transformed_cost.hpp"
#include "flinq/models/joint_dynamics.hpp"

namespace flinq {

FlatGame MakeFlatGame(std::shared_ptr<const FlatJointDynamics> flat,
                      std::vector<std::shared_ptr<const PlayerCostModel>> flat_costs,
                      const Vector& x0, int horizon, double initial_time) {
  FLINQ_THROW_UNLESS(flat != nullptr, "flat game: the flat system is null");
  FLINQ_THROW_UNLESS(x0.size() == flat->dims().nx(), "flat game: initial state has "
                                                         << x0.size() << " entries, expected "
                                                         << flat->dims().nx());
  FLINQ_THROW_UNLESS(x0.allFinite(), "flat game: initial state is not finite");
  auto problem = std::make_shared<GameProblem>();
  problem->dynamics = flat;
  problem->costs = std::move(flat_costs);
  problem->initial_state = Vector(x0.size());
  flat->ToFlatState(x0, problem->initial_state);
  problem->horizon = horizon;
  problem->initial_time = initial_time;
  problem->state_distance = std::make_shared<FlatStateDistance>(flat);
  problem->Validate();
  std::string reason;
  FLINQ_THROW_UNLESS(flat->IsAdmissible(problem->initial_state, &reason),
                     "flat game: the initial state is singular, " << reason);
  return FlatGame{std::move(flat), std::move(problem), x0};
}

FlatGame MakeTransformedFlatGame(const GameProblem& problem, bool drop_control_state_terms) {
  problem.Validate();
  const auto* joint = dynamic_cast<const JointDynamics*>(problem.dynamics.get());
  FLINQ_THROW_UNLESS(joint != nullptr,
                     "flat game: the problem's dynamics is not a JointDynamics of single players");
  std::vector<std::shared_ptr<const FlatModel>> models;
  for (int i = 0; i < joint->num_players(); ++i) {
    models.push_back(MakeFlatModel(joint->player(i), i));
  }
  auto flat = std::make_shared<FlatJointDynamics>(std::move(models), joint->dt());
  std::vector<std::shared_ptr<const PlayerCostModel>> costs;
  for (const auto& cost : problem.costs) {
    costs.push_back(std::make_shared<TransformedCost>(cost, flat, drop_control_state_terms));
  }
  return MakeFlatGame(std::move(flat), std::move(costs), problem.initial_state, problem.horizon,
                      problem.initial_time);
}

FlatIlqSolver::FlatIlqSolver(FlatGame game, IlqOptions options)
    : game_(std::move(game)),
      solver_(game_.problem, std::move(options)),
      xi0_(game_.problem->initial_state) {
  const GameDims& d = game_.problem->dims();
  results_.nonlinear = Trajectory(d.nx(), d.nu(), game_.problem->horizon);
  FLINQ_THROW_UNLESS(game_.x0.size() == d.nx(),
                     "flat game: x0 has " << game_.x0.size() << " entries, expected " << d.nx());
}

const Vector& FlatIlqSolver::FlatStart(const VectorCRef& x0) {
  const int nx = game_.problem->dims().nx();
  FLINQ_THROW_UNLESS(x0.size() == nx, "x0 has " << x0.size() << " entries, the game's state " << nx);
  FLINQ_THROW_UNLESS(x0.allFinite(), "x0 is not finite");
  game_.flat->ToFlatState(x0, xi0_);
  if (!game_.flat->IsAdmissible(xi0_)) {
    std::string reason;
    game_.flat->IsAdmissible(xi0_, &reason);
    FLINQ_THROW_UNLESS(false, "x0 is singular for the flat game: " << reason);
  }
  return xi0_;
}

const FlatResults& FlatIlqSolver::Solve(const VectorCRef& x0) {
  results_.flat = solver_.Solve(FlatStart(x0));
  return MapBack(x0);
}

const FlatResults& FlatIlqSolver::Solve(const VectorCRef& x0, const Trajectory& initial,
                                        const std::vector<Matrix>& feedback) {
  results_.flat = solver_.Solve(FlatStart(x0), initial, feedback);
  return MapBack(x0);
}

const FlatResults& FlatIlqSolver::Solve() {
  results_.flat = solver_.Solve();
  return MapBack(game_.x0);
}

const FlatResults& FlatIlqSolver::Solve(const Trajectory& initial,
                                        const std::vector<Matrix>& feedback) {
  results_.flat = solver_.Solve(initial, feedback);
  return MapBack(game_.x0);
}

const FlatResults& FlatIlqSolver::MapBack(const VectorCRef& start) {
  const Trajectory& t = results_.flat.trajectory;
  const FlatJointDynamics& flat = *game_.flat;
  Matrix& x = results_.nonlinear.states;
  for (int k = 0; k < t.states.cols(); ++k) flat.FromFlatState(t.states.col(k), x.col(k));
  // λ returns headings in [−π, π]; a heading that crosses ±π, or a start beyond it, would
  // jump by 2π in the result (and its first state differ from x0).
  for (int h : game_.flat->heading_rows()) {
    double previous = start(h);
    for (int k = 0; k < x.cols(); ++k) {
      x(h, k) = previous + std::remainder(x(h, k) - previous, 2.0 * kPi);
      previous = x(h, k);
    }
  }
  for (int k = 0; k < t.controls.cols(); ++k) {
    flat.LinearizingControls(t.states.col(k), t.controls.col(k),
                             results_.nonlinear.controls.col(k));
  }
  return results_;
}

}  // namespace flinq
