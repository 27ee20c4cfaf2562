// SPDX-License-Identifier: BSD-3-Clause
#include "flinq/scenarios/two_unicycles.hpp"

#include "flinq/costs/basic_terms.hpp"
#include "flinq/costs/geometric_terms.hpp"
#include "flinq/costs/player_cost.hpp"
#include "flinq/models/joint_dynamics.hpp"
#include "flinq/models/unicycle_4d.hpp"

namespace flinq {

std::shared_ptr<GameProblem> MakeTwoUnicycles(const TwoUnicyclesConfig& config) {
  auto problem = std::make_shared<GameProblem>();
  auto unicycle = std::make_shared<Unicycle4D>();
  problem->dynamics = std::make_shared<JointDynamics>(
      std::vector<std::shared_ptr<const ControlAffineDynamics>>{unicycle, unicycle},
      Discretization{config.dt, Integrator::kRk4, 1});
  const GameDims& dims = problem->dynamics->dims();
  const double goal_x[2] = {config.distance, 0.0};
  const double final_time = config.horizon * config.dt;
  for (int i = 0; i < 2; ++i) {
    const int o = dims.state_offset(i);
    const int other = dims.state_offset(1 - i);
    auto cost = std::make_shared<PlayerCost>(dims);
    cost->AddStateTerm(std::make_shared<FinalTimeCost>(
        std::make_shared<QuadraticCost>("goal", 10.0, std::vector<int>{o, o + 1},
                                        std::vector<double>{goal_x[i], 0.0}),
        final_time - 1.0));
    cost->AddStateTerm(std::make_shared<QuadraticCost>("lane", 1.0, std::vector<int>{o + 1}));
    cost->AddStateTerm(
        std::make_shared<QuadraticCost>("speed", 1.0, std::vector<int>{o + 3}, config.speed));
    cost->AddStateTerm(std::make_shared<ProximityCost>("proximity", 20.0, PositionDims{o, o + 1},
                                                       PositionDims{other, other + 1},
                                                       config.safety_distance));
    cost->AddControlTerm(i, std::make_shared<QuadraticCost>("omega", 10.0, std::vector<int>{0}));
    cost->AddControlTerm(i, std::make_shared<QuadraticCost>("accel", 1.0, std::vector<int>{1}));
    problem->costs.push_back(cost);
  }
  problem->initial_state = Vector(8);
  problem->initial_state << 0.0, config.lateral_offset, 0.0, config.speed, config.distance,
      -config.lateral_offset, kPi, config.speed;
  problem->horizon = config.horizon;
  problem->Validate();
  return problem;
}

}  // namespace flinq
