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
  bool certify{false};
};

void PrintSummary(const Scenario& scenario, const SolveOutcome& outcome) {
  const IlqResults& r = outcome.results;
  std::printf("%s (%s): %s after %d iterations in %.1f ms\n", scenario.name.c_str(),
              ToString(outcome.solver), ToString(r.status), r.iterations, 1e3 * r.solve_time_s);
  std::printf("  %s\n", r.message.c_str());
  if (r.returned_iteration != r.iterations) {
    std::printf("  returned iterate %d, the one closest to a fixed point\n", r.returned_iteration);
  }
  const PhaseTimes& t = r.phase_times;
  std::printf("  time by phase (ms): linearize %.2f, quadraticize %.2f, LQ solve %.2f, "
              "line search %.2f, costs %.2f\n",
              1e3 * t.linearize_s, 1e3 * t.quadraticize_s, 1e3 * t.lq_solve_s,
              1e3 * t.line_search_s, 1e3 * t.costs_s);
  for (std::size_t i = 0; i < scenario.players.size(); ++i) {
    std::printf("  %-12s cost %12.3f\n", scenario.players[i].name.c_str(), r.player_costs(i));
  }
  std::printf("  minimum distance between players: %.2f m\n", outcome.minimum_distance);
}

void PrintCertificate(const Scenario& scenario, const CertificateResults& certificate) {
  std::printf("  certificate (%s): largest relative Nash gap %.3g, threshold %.3g, %.1f ms\n",
              certificate.certified ? "certified" : "FAILED", certificate.max_relative_gap,
              certificate.relative_gap_threshold, 1e3 * certificate.time_s);
  for (std::size_t i = 0; i < certificate.players.size(); ++i) {
    const PlayerCertificate& p = certificate.players[i];
    std::printf("  %-12s gap %10.3g (relative %9.3g)  residual %9.3g  %2d iterations  %s\n",
                scenario.players[i].name.c_str(), p.nash_gap, p.relative_nash_gap, p.residual,
                p.iterations, ToString(p.status));
  }
}

/// Why the certificate failed, naming the players, for stderr.
std::string CertificateFailure(const Scenario& scenario, const CertificateResults& certificate) {
  std::string why = "the solution is not certified as a feedback Nash equilibrium:";
  for (std::size_t i = 0; i < certificate.players.size(); ++i) {
    const PlayerCertificate& p = certificate.players[i];
    if (p.certified) continue;
    char line[256];
    std::snprintf(line, sizeof line, "\n  %s could lower its cost by %.3g (relative %.3g): %s",
                  scenario.players[i].name.c_str(), p.nash_gap, p.relative_nash_gap,
                  p.message.c_str());
    why += line;
  }
  return why;
}

int RunSolve(const SolveArgs& args) {
  const Scenario scenario = LoadScenario(args.game);
  const SolverKind kind = ParseSolverKind(args.solver);
  const IlqOptions options = ResolveOptions(scenario, kind, args.overrides);
  SolveOutcome outcome = SolveScenario(scenario, kind, options);
  PrintSummary(scenario, outcome);
  bool certificate_failed = false;
  if (args.certify) {
    if (outcome.results.trajectory.states.allFinite() &&
        outcome.results.trajectory.controls.allFinite()) {
      outcome.certificate = CertifyOutcome(scenario, outcome);
      PrintCertificate(scenario, *outcome.certificate);
      certificate_failed = !outcome.certificate->certified;
      if (certificate_failed)
        std::cerr << CertificateFailure(scenario, *outcome.certificate) << "\n";
    } else {
      std::cerr << "the solution is not finite: nothing to certify\n";
      certificate_failed = true;
    }
  }
  if (!args.output.empty()) {
    std::ofstream file(args.output);
    if (!file) {
      std::cerr << "error: cannot write " << args.output << "\n";
      return kExitInvalidInput;
    }
    file << ResultJson(scenario, outcome);
    std::printf("  wrote %s\n", args.output.c_str());
  }
  return outcome.results.converged() && !certificate_failed ? kExitOk : kExitNotConverged;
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
      "distance between players. Exit code 0 when converged (and certified, with --certify),\n"
      "1 when not, 2 for invalid input.");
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
  solve->add_option_function<double>(
      "--max-time", [args](double v) { args->overrides.max_time_s = v; },
      "wall-clock budget in seconds; when it runs out the solve ends with status time_limit\n"
      "and returns the iterate closest to a fixed point (default: none)");
  solve->add_option("-o,--output", args->output, "write the result as JSON to this file");
  solve->add_flag("--certify", args->certify,
                  "check the solution's feedback-Nash condition: each player's best deviation\n"
                  "with the others' strategies fixed (docs/certificate.md); exit code 1 if a\n"
                  "player gains more than 1e-3 of its cost");
  solve->callback([args] { throw CLI::RuntimeError(RunSolve(*args)); });
}

}  // namespace flinq::cli
