// SPDX-License-Identifier: BSD-3-Clause
// Receding-horizon game planning on a bundled game: every few steps, replan the equilibrium
// from the current state (warm-started from the previous plan); in between, each player
// applies its own feedback strategy and the true dynamics step the state (docs/mpc.md).
// Usage: receding_horizon [game], a bundled game (default overtaking) or a scenario file;
// exit code 0 when every replan converged.
#include "flinq/mpc/receding_horizon.hpp"

#include <iomanip>
#include <iostream>
#include <string>

#include "flinq/models/car_6d.hpp"
#include "flinq/models/unicycle_4d.hpp"
#include "flinq/scenarios/bundled.hpp"

// The bundled games' players are cars and unicycles, whose states both start with (px, py).
static_assert(int{flinq::Car6D::kPx} == int{flinq::Unicycle4D::kPx} &&
              int{flinq::Car6D::kPy} == int{flinq::Unicycle4D::kPy});

int main(int argc, char** argv) {
  const std::string name = argc > 1 ? argv[1] : "overtaking";
  const flinq::Scenario scenario = flinq::LoadScenario(name);
  const flinq::GameProblem& game = *scenario.baseline;  // the true (x, u) dynamics
  constexpr int kReplanEvery = 5;                       // steps

  flinq::mpc::PlannerOptions options;  // the feedback-linearized solver, a receding horizon
  // options.budget_s = 0.05 would cap each warm replan at 50 ms of wall-clock time.
  flinq::mpc::RecedingHorizonPlanner planner(scenario, options, scenario.flat_options);

  const flinq::GameDims& dims = game.dims();
  flinq::Vector x = game.initial_state, u(dims.nu()), x_next(dims.nx());
  const auto step_data = game.dynamics->CreateData();
  bool all_converged = true;
  for (int k = 0; k < game.horizon; ++k) {
    const double t = game.time(k);
    if (k % kReplanEvery == 0) {
      const flinq::mpc::Plan& plan = planner.Replan(t, x);
      all_converged = all_converged && plan.status == flinq::mpc::PlanStatus::kConverged;
      std::cout << "t = " << std::fixed << std::setprecision(1) << std::setw(4) << t << " s: plan "
                << flinq::mpc::ToString(plan.status) << " (" << flinq::ToString(plan.solve_status)
                << "), " << plan.iterations << " iterations, " << std::setprecision(2)
                << 1e3 * plan.latency_s << " ms\n";
      if (plan.status == flinq::mpc::PlanStatus::kFailed) return 1;
    }
    planner.Control(t, x, u);
    game.dynamics->Step(x, u, x_next, *step_data);
    x = x_next;
  }
  for (int i = 0; i < dims.num_players(); ++i) {
    const int o = dims.state_offset(i);
    std::cout << "  " << std::setw(10) << scenario.players[i].name << " ends at ("
              << std::setprecision(1) << x(o + flinq::Car6D::kPx) << ", "
              << x(o + flinq::Car6D::kPy) << ") m\n";
  }
  std::cout << (all_converged ? "every plan converged\n" : "some plan did not converge\n");
  return all_converged ? 0 : 1;
}
