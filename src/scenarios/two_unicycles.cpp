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
  using U = Unicycle4D;
  for (int i = 0; i < 2; ++i) {
    const int o = dims.state_offset(i);
    const int other = dims.state_offset(1 - i);
    const PositionDims mine{o + U::kPx, o + U::kPy};
    auto cost = std::make_shared<PlayerCost>(dims);
    cost->AddStateTerm(std::make_shared<FinalTimeCost>(
        std::make_shared<QuadraticCost>("goal", 10.0, std::vector<int>{mine.x, mine.y},
                                        std::vector<double>{goal_x[i], 0.0}),
        final_time - 1.0));
    cost->AddStateTerm(std::make_shared<QuadraticCost>("lane", 1.0, std::vector<int>{mine.y}));
    cost->AddStateTerm(std::make_shared<QuadraticCost>(
        "speed", 1.0, std::vector<int>{o + U::kV}, config.speed));
    cost->AddStateTerm(std::make_shared<ProximityCost>(
        "proximity", 20.0, mine, PositionDims{other + U::kPx, other + U::kPy},
        config.safety_distance));
    cost->AddControlTerm(i, std::make_shared<QuadraticCost>("omega", 10.0,
                                                            std::vector<int>{U::kOmega}));
    cost->AddControlTerm(i, std::make_shared<QuadraticCost>("accel", 1.0,
                                                            std::vector<int>{U::kAccel}));
    problem->costs.push_back(cost);
  }
  problem->initial_state = Vector::Zero(dims.nx());
  for (int i = 0; i < 2; ++i) {
    const int o = dims.state_offset(i);
    problem->initial_state(o + U::kPx) = goal_x[1 - i];
    problem->initial_state(o + U::kPy) = i == 0 ? config.lateral_offset : -config.lateral_offset;
    problem->initial_state(o + U::kTheta) = i == 0 ? 0.0 : kPi;
    problem->initial_state(o + U::kV) = config.speed;
  }
  problem->horizon = config.horizon;
  problem->Validate();
  return problem;
}

}  // namespace flinq
