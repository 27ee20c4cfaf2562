// SPDX-License-Identifier: BSD-3-Clause
#include "flinq/scenarios/two_unicycles.hpp"

#include "flinq/costs/basic_terms.hpp"
#include "flinq/costs/geometric_terms.hpp"
#include "flinq/models/unicycle_4d.hpp"
#include "flinq/solver/game_builder.hpp"

namespace flinq {

std::shared_ptr<GameProblem> MakeTwoUnicycles(const TwoUnicyclesConfig& config) {
  using U = Unicycle4D;
  GameBuilder game(Discretization{config.dt, Integrator::kRk4, 1}, config.horizon);
  auto unicycle = std::make_shared<U>();
  const double start_x[2] = {0.0, config.distance};
  const double lateral[2] = {config.lateral_offset, -config.lateral_offset};
  const double lane_y[2] = {config.lane_center, -config.lane_center};
  const double heading[2] = {0.0, kPi};
  std::vector<PlayerHandle> players;
  for (int i = 0; i < 2; ++i) {
    Vector x0(unicycle->state_dim());
    x0(U::kPx) = start_x[i];
    x0(U::kPy) = lateral[i];
    x0(U::kTheta) = heading[i];
    x0(U::kV) = config.speed;
    players.push_back(game.AddPlayer(unicycle, x0));
  }
  const double final_time = config.horizon * config.dt;
  for (int i = 0; i < 2; ++i) {
    const PlayerHandle& me = players[i];
    const PositionDims position = me.position(U::kPx, U::kPy);
    // Heading +x, the goal costs p_x below the other's start; heading −x, above it.
    game.AddStateTerm(me, std::make_shared<FinalTimeCost>(
                              std::make_shared<SemiquadraticCost>(
                                  "goal", 10.0, position.x, start_x[1 - i],
                                  i == 0 ? Side::kBelow : Side::kAbove),
                              final_time - 1.0));
    game.AddStateTerm(me, std::make_shared<QuadraticCost>(
                              "lane", 5.0, std::vector<int>{position.y}, lane_y[i]));
    game.AddStateTerm(me, std::make_shared<QuadraticCost>(
                              "speed", 1.0, std::vector<int>{me.state(U::kV)}, config.speed));
    game.AddStateTerm(me, std::make_shared<ProximityCost>(
                              "proximity", 20.0, position,
                              players[1 - i].position(U::kPx, U::kPy), config.safety_distance));
    game.AddControlTerm(me, std::make_shared<QuadraticCost>("omega", 10.0,
                                                            std::vector<int>{U::kOmega}));
    game.AddControlTerm(me, std::make_shared<QuadraticCost>("accel", 1.0,
                                                            std::vector<int>{U::kAccel}));
  }
  return game.Build();
}

}  // namespace flinq
