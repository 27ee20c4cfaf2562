// SPDX-License-Identifier: BSD-3-Clause
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>
#include <string>

#include "commands.hpp"
#include "flinq/experiments/solve.hpp"
#include "flinq/scenarios/bundled.hpp"

namespace flinq::cli {
namespace {

struct SolveArgs {
  std::string game;
  std::string solver{"flat"};
  OptionOverrides overrides;
  std::string output;
};

void PrintSummary(const Scenario& scenario, const SolveOutcome& outcome) {
  const IlqResults& r = outcome.results;
  std::printf("%s (%s): %s after %d iterations in %.1f ms\n", scenario.name.c_str(),
              ToString(outcome.solver), ToString(r.status), r.iterations, 1e3 * r.solve_time_s);
  std::printf("  %s\n", r.message.c_str());
  for (std::size_t i = 0; i < scenario.players.size(); ++i) {
    std::printf("  %-12s cost %12.3f\n", scenario.players[i].name.c_str(), r.player_costs(i));
  }
  std::printf("  minimum distance between players: %.2f m\n", outcome.minimum_distance);
}

int RunSolve(const SolveArgs& args) {
  const Scenario scenario = LoadScenario(args.game);
  const SolverKind kind = ParseSolverKind(args.solver);
  const IlqOptions options = ResolveOptions(scenario, kind, args.overrides);
  const SolveOutcome outcome = SolveScenario(scenario, kind, options);
  PrintSummary(scenario, outcome);
  if (!args.output.empty()) {
    std::ofstream file(args.output);
    if (!file) {
      std::cerr << "error: cannot write " << args.output << "\n";
      return kExitInvalidInput;
    }
    file << ResultJson(scenario, outcome);
    std::printf("  wrote %s\n", args.output.c_str());
  }
  return outcome.results.converged() ? kExitOk : kExitNotConverged;
}

}  // namespace

void AddListCommand(CLI::App& app) {
  CLI::App* list = app.add_subcommand("list", "List the bundled games");
  list->callback([] {
    for (const BundledScenario& bundled : BundledScenarios()) {
      const Scenario scenario = ParseScenario(bundled.text, bundled.name);
      std::printf("%-14s %zu players  %s\n", bundled.name, scenario.players.size(),
                  scenario.description.c_str());
    }
  });
}

void AddSolveCommand(CLI::App& app) {
  auto args = std::make_shared<SolveArgs>();
  CLI::App* solve = app.add_subcommand(
      "solve",
      "Solve one game and print status, iterations, time, per-player cost and the minimum\n"
      "distance between players. Exit code 0 when converged, 1 when not, 2 for invalid input.");
  solve->add_option("game", args->game, "a bundled game (see `flinq list`) or a scenario file")
      ->required();
  solve
      ->add_option("--solver", args->solver,
                   "baseline: iterative LQ games on the nonlinear dynamics; flat: in "
                   "feedback-linearized coordinates (the paper's Algorithm 1)")
      ->check(CLI::IsMember({"baseline", "flat"}))
      ->capture_default_str();
  solve->add_option_function<double>(
      "--eta0", [args](double v) { args->overrides.eta0 = v; },
      "initial step size eta0 in (0, 1] (default: the game's)");
  solve->add_option_function<double>(
      "--epsilon", [args](double v) { args->overrides.epsilon = v; },
      "trust region radius epsilon, L-infinity (default: the game's)");
  solve->add_option_function<double>(
      "--tol", [args](double v) { args->overrides.tolerance = v; },
      "convergence tolerance on the L-infinity state change (default: the game's)");
  solve->add_option_function<int>(
      "--max-iters", [args](int v) { args->overrides.max_iterations = v; },
      "maximum number of iterations (default: the game's)");
  solve->add_option("-o,--output", args->output, "write the result as JSON to this file");
  solve->callback([args] { throw CLI::RuntimeError(RunSolve(*args)); });
}

}  // namespace flinq::cli
