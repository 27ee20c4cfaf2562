// SPDX-License-Identifier: BSD-3-Clause
// Small games shared by the solver tests.
#pragma once

#include <memory>
#include <utility>
#include <vector>

#include "flinq/costs/basic_terms.hpp"
#include "flinq/costs/player_cost.hpp"
#include "flinq/models/joint_dynamics.hpp"
#include "flinq/models/linear_dynamics.hpp"
#include "flinq/scenarios/circle_crossing.hpp"
#include "flinq/scenarios/two_unicycles.hpp"
#include "flinq/solver/game_problem.hpp"

namespace flinq::testing {

/// The newcomers' example game with the defaults the solver tests were written for.
inline std::shared_ptr<GameProblem> TwoUnicyclesSwapping() { return MakeTwoUnicycles(); }

/// Three unicycles swapping places on a circle; with heading offset 0 the start is exactly
/// symmetric and every gradient vanishes where all drive through the centre, a saddle.
inline Scenario ThreeUnicyclesOnACircle(double heading_offset) {
  CircleCrossingConfig config;
  config.num_players = 3;
  config.heading_offset = heading_offset;
  return MakeCircleCrossing(config);
}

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

/// ℓ_i = ½u_i² per stage and ℓ_i^K = −¼(x_1 + x_2)²: each player's own problem is convex
/// (input Hessian 1 − ½ > 0) but with one step of x⁺ = x + u the players' joint first-order
/// system [[½, −½], [−½, ½]] is singular.
class SharedTargetCost final : public PlayerCostModel {
 public:
  SharedTargetCost(GameDims dims, int player) : dims_(std::move(dims)), player_(player) {}
  const GameDims& dims() const override { return dims_; }
  bool ReadsInput(int j) const override { return j == player_; }
  double StageCost(double, const VectorCRef&, const VectorCRef& u, CostData&) const override {
    return 0.5 * u(player_) * u(player_);
  }
  double TerminalCost(double, const VectorCRef& x, CostData&) const override {
    return -0.25 * (x(0) + x(1)) * (x(0) + x(1));
  }
  void QuadraticizeStage(double, const VectorCRef&, const VectorCRef& u, StageQuadratic& out,
                         CostData&) const override {
    out.SetZero();
    out.R[player_](0, 0) = 1.0;
    out.r[player_](0) = u(player_);
  }
  void QuadraticizeTerminal(double, const VectorCRef& x, MatrixRef Q, VectorRef l,
                            CostData&) const override {
    Q.setConstant(-0.5);
    l.setConstant(-0.5 * (x(0) + x(1)));
  }

 private:
  GameDims dims_;
  int player_;
};

/// Two players on x⁺ = x + u for one step with SharedTargetCost: the undamped LQ game at zero
/// inputs is singular; damped by d = 0.1 it solves.
inline std::shared_ptr<GameProblem> SingularLqGame() {
  auto integrator = std::make_shared<LinearDynamics>(
      LinearDynamics::Continuous(Matrix::Zero(1, 1), Matrix::Ones(1, 1)));
  auto problem = std::make_shared<GameProblem>();
  problem->dynamics = std::make_shared<JointDynamics>(
      std::vector<std::shared_ptr<const ControlAffineDynamics>>{integrator, integrator},
      Discretization{1.0, Integrator::kEuler, 1});
  for (int i = 0; i < 2; ++i) {
    problem->costs.push_back(std::make_shared<SharedTargetCost>(problem->dynamics->dims(), i));
  }
  problem->initial_state = Vector::Zero(2);
  problem->initial_state(0) = 1.0;  // not stationary at zero inputs: a step is needed
  problem->horizon = 1;
  return problem;
}

}  // namespace flinq::testing
