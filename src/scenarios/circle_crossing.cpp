// SPDX-License-Identifier: BSD-3-Clause
#include "flinq/scenarios/circle_crossing.hpp"

#include <cmath>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "flinq/core/check.hpp"
#include "flinq/costs/basic_terms.hpp"
#include "flinq/costs/geometric_terms.hpp"
#include "flinq/costs/player_cost.hpp"
#include "flinq/flat/flat_unicycle_4d.hpp"
#include "flinq/models/joint_dynamics.hpp"
#include "flinq/models/unicycle_4d.hpp"

namespace flinq {
namespace {

void RequirePositive(double value, const char* field) {
  FLINQ_THROW_UNLESS(std::isfinite(value) && value > 0.0,
                     "circle crossing: " << field << " must be positive and finite, got " << value);
}

void RequireWeight(double value, const char* field) {
  FLINQ_THROW_UNLESS(
      std::isfinite(value) && value >= 0.0,
      "circle crossing: " << field << " must be non-negative and finite, got " << value);
}

double StartAngle(const CircleCrossingConfig& config, int player) {
  return 2.0 * kPi * player / config.num_players;
}

// The terms both formulations share: they read only positions, which sit at the same
// entries in x and in ξ (FlatModel), so the x dynamics' positions serve both.
void AddPositionTerms(const CircleCrossingConfig& config, const DiscreteDynamics& dynamics,
                      int player, PlayerCost& cost) {
  const PositionDims own = dynamics.position(player).value();
  const Eigen::Vector2d goal = CircleCrossingGoal(config, player);
  const double final_time = config.horizon * config.dt;
  cost.AddStateTerm(std::make_shared<FinalTimeCost>(
      std::make_shared<QuadraticCost>("goal", config.goal_weight, std::vector<int>{own.x, own.y},
                                      std::vector<double>{goal.x(), goal.y()}),
      final_time - config.goal_time));
  for (int other = 0; other < config.num_players; ++other) {
    if (other == player) continue;
    cost.AddStateTerm(std::make_shared<ProximityCost>(
        "proximity_" + std::to_string(other), config.proximity_weight, own,
        dynamics.position(other).value(), config.safety_distance));
  }
}

}  // namespace

void CircleCrossingConfig::Validate() const {
  FLINQ_THROW_UNLESS(num_players >= 2,
                     "circle crossing: num_players must be at least 2, got " << num_players);
  FLINQ_THROW_UNLESS(horizon >= 1, "circle crossing: horizon must be at least 1, got " << horizon);
  RequirePositive(dt, "dt");
  RequirePositive(radius, "radius");
  RequirePositive(speed, "speed");
  FLINQ_THROW_UNLESS(std::isfinite(heading_offset),
                     "circle crossing: heading_offset must be finite, got " << heading_offset);
  RequirePositive(safety_distance, "safety_distance");
  RequirePositive(goal_time, "goal_time");
  FLINQ_THROW_UNLESS(goal_time <= horizon * dt,
                     "circle crossing: goal_time must not exceed the "
                     "horizon's duration "
                         << horizon * dt << " s, got " << goal_time);
  RequireWeight(goal_weight, "goal_weight");
  RequireWeight(speed_weight, "speed_weight");
  RequireWeight(proximity_weight, "proximity_weight");
  RequireWeight(turn_rate_weight, "turn_rate_weight");
  RequireWeight(acceleration_weight, "acceleration_weight");
  RequireWeight(flat_input_weight, "flat_input_weight");
}

Eigen::Vector2d CircleCrossingStart(const CircleCrossingConfig& config, int player) {
  FLINQ_THROW_UNLESS(player >= 0 && player < config.num_players, "circle crossing: player "
                                                                     << player << " is outside [0, "
                                                                     << config.num_players << ")");
  const double angle = StartAngle(config, player);
  return config.radius * Eigen::Vector2d(std::cos(angle), std::sin(angle));
}

Eigen::Vector2d CircleCrossingGoal(const CircleCrossingConfig& config, int player) {
  return -CircleCrossingStart(config, player);
}

Scenario MakeCircleCrossing(const CircleCrossingConfig& config) {
  config.Validate();
  const int n = config.num_players;
  Scenario scenario;
  scenario.name = "circle_crossing";
  scenario.description = std::to_string(n) +
                         " unicycles on a circle drive to the antipodal points and negotiate the "
                         "centre (generated).";
  scenario.source = "<generated>/circle_crossing";

  auto unicycle = std::make_shared<Unicycle4D>();
  const std::vector<std::shared_ptr<const ControlAffineDynamics>> models(n, unicycle);
  auto dynamics =
      std::make_shared<JointDynamics>(models, Discretization{config.dt, Integrator::kRk4, 1});
  const GameDims& dims = dynamics->dims();
  const std::vector<std::shared_ptr<const FlatModel>> flat_models(
      n, std::make_shared<FlatUnicycle4D>());
  auto flat = std::make_shared<FlatJointDynamics>(flat_models, config.dt);

  Vector x0(dims.nx());
  std::vector<std::shared_ptr<const PlayerCostModel>> costs, flat_costs;
  for (int i = 0; i < n; ++i) {
    scenario.players.push_back(ScenarioPlayer{"player" + std::to_string(i),
                                              unicycle->name(),
                                              unicycle->state_names(),
                                              unicycle->input_names(),
                                              {"px", "py", "vx", "vy"},
                                              {"zx", "zy"},
                                              ""});
    const int o = dims.state_offset(i);
    const Eigen::Vector2d start = CircleCrossingStart(config, i);
    x0.segment<4>(o) << start.x(), start.y(), StartAngle(config, i) + kPi + config.heading_offset,
        config.speed;

    auto cost = std::make_shared<PlayerCost>(dims);
    AddPositionTerms(config, *dynamics, i, *cost);
    cost->AddStateTerm(std::make_shared<QuadraticCost>(
        "speed", config.speed_weight, std::vector<int>{o + Unicycle4D::kV}, config.speed));
    cost->AddControlTerm(i, std::make_shared<QuadraticCost>("turn_rate", config.turn_rate_weight,
                                                            std::vector<int>{Unicycle4D::kOmega}));
    cost->AddControlTerm(i,
                         std::make_shared<QuadraticCost>("acceleration", config.acceleration_weight,
                                                         std::vector<int>{Unicycle4D::kAccel}));
    costs.push_back(std::move(cost));

    auto flat_cost = std::make_shared<PlayerCost>(dims);
    AddPositionTerms(config, *dynamics, i, *flat_cost);
    flat_cost->AddStateTerm(
        std::make_shared<QuadraticNormCost>("speed", config.speed_weight, o + FlatUnicycle4D::kVx,
                                            o + FlatUnicycle4D::kVy, config.speed));
    flat_cost->AddControlTerm(
        i, std::make_shared<QuadraticCost>("flat_input", config.flat_input_weight,
                                           std::vector<int>{0, 1}));
    flat_costs.push_back(std::move(flat_cost));
  }

  auto baseline = std::make_shared<GameProblem>();
  baseline->dynamics = dynamics;
  baseline->costs = std::move(costs);
  baseline->initial_state = x0;
  baseline->horizon = config.horizon;
  baseline->Validate();
  scenario.baseline = std::move(baseline);
  scenario.flat = MakeFlatGame(std::move(flat), std::move(flat_costs), x0, config.horizon);
  scenario.flat_formulation = "direct";
  // With the default η0 = 0.75 the baseline's N = 4, K = 50 solve converges to players
  // 0.2 m apart; 0.5 keeps them at the proximity threshold's scale for N = 2 … 6.
  scenario.baseline_options.initial_step = 0.5;
  scenario.flat_options.initial_step = 0.5;
  return scenario;
}

}  // namespace flinq
