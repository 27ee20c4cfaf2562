// SPDX-License-Identifier: BSD-3-Clause
#include "flinq/solver/game_problem.hpp"

#include <cmath>
#include <cstddef>
#include <tuple>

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

GameData GameProblem::CreateData() const {
  GameData data;
  data.dynamics = dynamics->CreateData();
  for (const auto& cost : costs) {
    data.costs.push_back(cost->CreateData());
    for (std::size_t p = 0; p + 1 < data.costs.size(); ++p) {
      cost->ShareScratch(*data.costs.back(), *data.costs[p]);
    }
  }
  data.dx = Vector::Zero(dims().nx());
  data.u = Vector::Zero(dims().nu());
  Start(initial_state, data);
  return data;
}

void GameProblem::Start(const VectorCRef& x0, GameData& data) const {
  for (int i = 0; i < dims().num_players(); ++i) costs[i]->Start(x0, *data.costs[i]);
}

bool GameProblem::Rollout(const VectorCRef& x0, const Trajectory& reference,
                          const FeedbackStrategy& strategy, double step, Trajectory& out,
                          GameData& data) const {
  Vector& dx = data.dx;
  return Rollout(
      x0,
      [&](int k, const auto& x, Vector& u) {
        dx = x - reference.states.col(k);
        u = reference.controls.col(k) - step * strategy.alpha.col(k);
        u.noalias() -= strategy.P[k] * dx;
      },
      out, data);
}

double GameProblem::Cost(int player, const Trajectory& trajectory, GameData& data) const {
  const PlayerCostModel& cost = *costs[player];
  CostData& cost_data = *data.costs[player];
  double total = cost.TerminalCost(time(horizon), trajectory.states.col(horizon), cost_data);
  for (int k = 0; k < horizon; ++k) {
    total += cost.StageCost(time(k), trajectory.states.col(k), trajectory.controls.col(k),
                            cost_data);
  }
  return total;
}

void GameProblem::Costs(const Trajectory& trajectory, VectorRef out, GameData& data) const {
  for (int i = 0; i < dims().num_players(); ++i) out(i) = Cost(i, trajectory, data);
}

bool GameProblem::Linearize(const Trajectory& trajectory, LqGame& game, GameData& data) const {
  return Linearize(
      trajectory, [&](int k) { return std::tie(game.stages[k].A, game.stages[k].B); }, data);
}

void GameProblem::QuadraticizeStage(int player, int k, const Trajectory& trajectory,
                                    StageQuadratic& out, GameData& data) const {
  costs[player]->QuadraticizeStage(time(k), trajectory.states.col(k), trajectory.controls.col(k),
                                   out, *data.costs[player]);
}

void GameProblem::QuadraticizeTerminal(int player, const Trajectory& trajectory, MatrixRef Q,
                                       VectorRef l, GameData& data) const {
  costs[player]->QuadraticizeTerminal(time(horizon), trajectory.states.col(horizon), Q, l,
                                      *data.costs[player]);
}

void GameProblem::Quadraticize(const Trajectory& trajectory, LqGame& game, GameData& data) const {
  const int n = dims().num_players();
  for (int k = 0; k < horizon; ++k) {
    for (int i = 0; i < n; ++i) QuadraticizeStage(i, k, trajectory, game.stages[k].costs[i], data);
  }
  for (int i = 0; i < n; ++i) {
    QuadraticizeTerminal(i, trajectory, game.terminal[i].Q, game.terminal[i].l, data);
  }
}

void GameProblem::QuadraticizeGradients(const Trajectory& trajectory, LqGame& game,
                                        GameData& data) const {
  const int n = dims().num_players();
  for (int k = 0; k < horizon; ++k) {
    for (int i = 0; i < n; ++i) {
      costs[i]->QuadraticizeStageGradient(time(k), trajectory.states.col(k),
                                          trajectory.controls.col(k), i, game.stages[k].costs[i],
                                          *data.costs[i]);
    }
  }
  for (int i = 0; i < n; ++i) {
    QuadraticizeTerminal(i, trajectory, game.terminal[i].Q, game.terminal[i].l, data);
  }
}

bool GameProblem::Admissible(const Trajectory& trajectory, std::string* reason) const {
  for (int k = 0; k <= horizon; ++k) {
    if (!dynamics->IsAdmissible(trajectory.states.col(k), reason)) {
      if (reason != nullptr) *reason = "step " + std::to_string(k) + ", " + *reason;
      return false;
    }
  }
  return true;
}

}  // namespace flinq
