// SPDX-License-Identifier: BSD-3-Clause
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>

#include "commands.hpp"
#include "flinq/scenarios/two_unicycles.hpp"
#include "flinq/solver/ilq_solver.hpp"

namespace flinq::cli {
namespace {

struct DemoArgs {
  IlqOptions options;
};

/// Smallest distance between the two players' positions over the horizon.
double MinimumDistance(const Trajectory& trajectory) {
  double closest = std::numeric_limits<double>::infinity();
  for (int k = 0; k < trajectory.states.cols(); ++k) {
    const auto x = trajectory.states.col(k);
    closest = std::min(closest, std::hypot(x(0) - x(4), x(1) - x(5)));
  }
  return closest;
}

int RunDemo(const DemoArgs& args) {
  IlqSolver solver(MakeTwoUnicycles(), args.options);
  const IlqResults& r = solver.Solve();
  std::printf("two_unicycles (baseline ILQ): %s after %d iterations in %.2f ms\n",
              ToString(r.status), r.iterations, 1e3 * r.solve_time_s);
  std::printf("  %s\n", r.message.c_str());
  std::printf("  costs: P1 %.3f, P2 %.3f; minimum distance %.2f m\n", r.player_costs(0),
              r.player_costs(1), MinimumDistance(r.trajectory));
  return r.converged() ? 0 : 1;
}

}  // namespace

void AddDemoCommand(CLI::App& app) {
  auto args = std::make_shared<DemoArgs>();
  CLI::App* demo = app.add_subcommand("demo", "Solve the two-unicycle example game");
  demo->add_option("--eta0", args->options.initial_step, "initial step size eta0 in (0, 1]")
      ->capture_default_str();
  demo->add_option("--epsilon", args->options.trust_region, "trust region radius epsilon")
      ->capture_default_str();
  demo->add_option("--tol", args->options.convergence_tolerance,
                   "convergence tolerance on the state change")
      ->capture_default_str();
  demo->add_option("--max-iters", args->options.max_iterations, "maximum number of iterations")
      ->capture_default_str();
  demo->callback([args] { throw CLI::RuntimeError(RunDemo(*args)); });
}

}  // namespace flinq::cli
