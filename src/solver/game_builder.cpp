// SPDX-License-Identifier: BSD-3-Clause
#include "flinq/solver/game_builder.hpp"

#include <algorithm>
#include <utility>

#include "flinq/core/check.hpp"
#include "flinq/costs/player_cost.hpp"
#include "flinq/models/joint_dynamics.hpp"

namespace flinq {

GameBuilder::GameBuilder(Discretization discretization, int horizon, double initial_time)
    : discretization_(discretization), horizon_(horizon), initial_time_(initial_time) {}

PlayerHandle GameBuilder::AddPlayer(std::shared_ptr<const ControlAffineDynamics> model,
                                    const VectorCRef& initial_state) {
  const int index = static_cast<int>(models_.size());
  FLINQ_THROW_UNLESS(model != nullptr, "player " << index << ": model is null");
  FLINQ_THROW_UNLESS(initial_state.size() == model->state_dim(),
                     "player " << index << ": initial state has " << initial_state.size()
                               << " entries, its model " << model->name() << " "
                               << model->state_dim());
  const PlayerHandle handle(index, static_cast<int>(initial_state_.size()));
  initial_state_.insert(initial_state_.end(), initial_state.data(),
                        initial_state.data() + initial_state.size());
  models_.push_back(std::move(model));
  return handle;
}

GameBuilder& GameBuilder::AddStateTerm(const PlayerHandle& player,
                                       std::shared_ptr<const CostTerm> term) {
  terms_.push_back({player.index(), -1, std::move(term)});
  return *this;
}

GameBuilder& GameBuilder::AddControlTerm(const PlayerHandle& player,
                                         std::shared_ptr<const CostTerm> term) {
  return AddControlTerm(player, player, std::move(term));
}

GameBuilder& GameBuilder::AddControlTerm(const PlayerHandle& player, const PlayerHandle& owner,
                                         std::shared_ptr<const CostTerm> term) {
  terms_.push_back({player.index(), owner.index(), std::move(term)});
  return *this;
}

std::shared_ptr<GameProblem> GameBuilder::Build() const {
  FLINQ_THROW_UNLESS(!models_.empty(), "the game has no player");
  auto problem = std::make_shared<GameProblem>();
  problem->dynamics = std::make_shared<JointDynamics>(models_, discretization_);
  const GameDims& dims = problem->dims();
  std::vector<std::shared_ptr<PlayerCost>> costs;
  for (int i = 0; i < dims.num_players(); ++i) costs.push_back(std::make_shared<PlayerCost>(dims));
  const int n = dims.num_players();
  for (const Term& entry : terms_) {
    FLINQ_THROW_UNLESS(entry.player < n && entry.owner < n,
                       "player " << std::max(entry.player, entry.owner)
                                 << ": a handle of another builder, this game has " << n
                                 << " players");
    try {
      if (entry.owner < 0) {
        costs[entry.player]->AddStateTerm(entry.term);
      } else {
        costs[entry.player]->AddControlTerm(entry.owner, entry.term);
      }
    } catch (const InvalidArgument& error) {
      FLINQ_THROW_UNLESS(false, "player " << entry.player << ": " << error.what());
    }
  }
  problem->costs.assign(costs.begin(), costs.end());
  problem->initial_state = Eigen::Map<const Vector>(initial_state_.data(),
                                                    static_cast<Eigen::Index>(initial_state_.size()));
  problem->horizon = horizon_;
  problem->initial_time = initial_time_;
  problem->Validate();
  return problem;
}

}  // namespace flinq
