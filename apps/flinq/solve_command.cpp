// SPDX-License-Identifier: BSD-3-Clause
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>

#include "commands.hpp"
#include "result_output.hpp"
#include "shared_flags.hpp"
#include "flinq/experiments/solve.hpp"
#include "flinq/scenarios/bundled.hpp"

namespace flinq::cli {
namespace {

/// `--certify` ran out of its time budget before reaching a verdict; the solve converged.
/// (3 is main's internal error.)
constexpr int kExitCertificateInconclusive = 4;

struct SolveArgs {
  std::string game;
  std::string solver{"flat"};
  ScenarioOverrides overrides;
  bool paper_protocol{false};
  std::string output;
  bool certify{false};
  double certify_time_s{10.0};
};

void PrintSummary(std::FILE* out, const Scenario& scenario, const SolveOutcome& outcome) {
  const IlqResults& r = outcome.results;
  std::fprintf(out, "%s (%s): %s after %d iterations in %.1f ms\n", scenario.name.c_str(),
               ToString(outcome.solver), ToString(r.status), r.iterations, 1e3 * r.solve_time_s);
  std::fprintf(out, "  %s\n", r.message.c_str());
  if (r.returned_iteration != r.iterations) {
    std::fprintf(out, "  returned iterate %d, the one closest to stationarity\n",
                 r.returned_iteration);
  }
  const PhaseTimes& t = r.phase_times;
  std::fprintf(out,
               "  time by phase (ms): linearize %.2f, quadraticize %.2f, LQ solve %.2f, "
               "line search %.2f, costs %.2f\n",
               1e3 * t.linearize_s, 1e3 * t.quadraticize_s, 1e3 * t.lq_solve_s,
               1e3 * t.line_search_s, 1e3 * t.costs_s);
  const bool flat = outcome.solver == SolverKind::kFlat;
  for (std::size_t i = 0; i < scenario.players.size(); ++i) {
    std::fprintf(out, "  %-12s cost J_i %12.3f", scenario.players[i].name.c_str(),
                 outcome.game_costs(i));
    if (flat) std::fprintf(out, "  (flat game's own cost %.3f)", r.player_costs(i));
    if (!std::isnan(outcome.max_lane_deviation(i))) {
      std::fprintf(out, "  lane deviation up to %.2f m", outcome.max_lane_deviation(i));
    }
    std::fprintf(out, "  stationarity %.2g\n", r.stationarity(i));
  }
  std::fprintf(out, "  minimum distance between players: %.2f m\n", outcome.minimum_distance);
  std::fprintf(out, "  convergence test: %s (stationarity tolerance %.2g)\n",
               ToString(outcome.options.convergence_test), outcome.options.stationarity_tolerance);
}

const char* CertificateWord(CertificateStatus status) {
  switch (status) {
    case CertificateStatus::kCertified:
      return "certified";
    case CertificateStatus::kInconclusive:
      return "INCONCLUSIVE";
    case CertificateStatus::kNotCertified:
      break;
  }
  return "FAILED";
}

void PrintCertificate(std::FILE* out, const Scenario& scenario,
                      const CertificateResults& certificate) {
  std::fprintf(out, "  certificate (%s): largest relative Nash gap %.3g, threshold %.3g, %.1f ms\n",
               CertificateWord(certificate.status), certificate.max_relative_gap,
               certificate.relative_gap_threshold, 1e3 * certificate.time_s);
  for (std::size_t i = 0; i < certificate.players.size(); ++i) {
    const PlayerCertificate& p = certificate.players[i];
    std::fprintf(out, "  %-12s gap %10.3g (relative %9.3g)  residual %9.3g  %2d iterations  %s\n",
                 scenario.players[i].name.c_str(), p.nash_gap, p.relative_nash_gap, p.residual,
                 p.iterations, ToString(p.status));
  }
}

/// Why the certificate failed or is inconclusive, naming the players, for stderr.
std::string CertificateFailure(const Scenario& scenario, const CertificateResults& certificate) {
  std::string why =
      certificate.status == CertificateStatus::kInconclusive
          ? "the certificate is inconclusive: its time budget ran out before a verdict "
            "(raise --certify-time):"
          : "the solution is not certified as a feedback Nash equilibrium:";
  for (std::size_t i = 0; i < certificate.players.size(); ++i) {
    const PlayerCertificate& p = certificate.players[i];
    if (p.certified) continue;
    // Within the threshold, only the best response's own status fails the player (it ran out of
    // iterations, its line search failed, its model stayed indefinite): the gap is a lower bound.
    char verdict[160];
    if (p.status == BestResponseStatus::kInconclusive) {
      std::snprintf(verdict, sizeof verdict, "has no verdict; its best deviation so far gains");
    } else if (p.relative_nash_gap <= certificate.relative_gap_threshold) {
      std::snprintf(verdict, sizeof verdict,
                    "has no verdict: its best response ended %s, its deviation so far gains",
                    ToString(p.status));
    } else {
      std::snprintf(verdict, sizeof verdict, "could lower its cost by");
    }
    char line[480];
    std::snprintf(line, sizeof line, "\n  %s %s %.3g (relative %.3g): %s",
                  scenario.players[i].name.c_str(), verdict, p.nash_gap, p.relative_nash_gap,
                  p.message.c_str());
    why += line;
  }
  return why;
}

/// One line on stderr per finished player, and at most one a second in between, once the
/// certificate has run for a second.
NashCertifier::ProgressCallback ProgressPrinter(const Scenario& scenario) {
  return [&scenario, next_line_s = 1.0](const CertificateProgress& p) mutable {
    if (p.elapsed_s < next_line_s && !(p.finished && p.elapsed_s >= 1.0)) return;
    next_line_s = p.elapsed_s + 1.0;
    std::fprintf(stderr, "certificate: %.1f s, %s (player %d of %d): %d iterations, gap %.3g%s\n",
                 p.elapsed_s, scenario.players[p.player].name.c_str(), p.player + 1, p.num_players,
                 p.iterations, p.cost - p.best_response_cost, p.finished ? ", done" : "");
  };
}

int RunSolve(const SolveArgs& args) {
  const SolverKind kind = ParseSolver(args.solver);
  const Scenario scenario = LoadScenario(args.game, args.overrides);
  OptionOverrides protocol;
  protocol.paper_protocol = args.paper_protocol;
  const IlqOptions options = ResolveOptions(scenario, kind, protocol);
  CertificateOptions certificate_options;
  certificate_options.max_time_s = args.certify_time_s;
  ResultOutput output;
  if (!output.Open(args.output)) return kExitInvalidInput;
  std::FILE* summary = output.summary();

  SolveOutcome outcome = SolveScenario(scenario, kind, options);
  PrintSummary(summary, scenario, outcome);
  int exit_code = outcome.results.converged() ? kExitOk : kExitNotConverged;
  if (args.certify) {
    if (outcome.results.trajectory.states.allFinite() &&
        outcome.results.trajectory.controls.allFinite()) {
      outcome.certificate =
          CertifyOutcome(scenario, outcome, certificate_options, ProgressPrinter(scenario));
      PrintCertificate(summary, scenario, *outcome.certificate);
      const CertificateStatus status = outcome.certificate->status;
      if (status != CertificateStatus::kCertified) {
        std::cerr << CertificateFailure(scenario, *outcome.certificate) << "\n";
      }
      if (status == CertificateStatus::kNotCertified) exit_code = kExitNotConverged;
      if (status == CertificateStatus::kInconclusive && exit_code == kExitOk) {
        exit_code = kExitCertificateInconclusive;
      }
    } else {
      std::cerr << "the solution is not finite: nothing to certify\n";
      exit_code = kExitNotConverged;
    }
  }
  if (!output.Write(ResultJson(scenario, outcome))) return kExitInvalidInput;
  return exit_code;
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
      "1 when not, 2 for invalid input, 4 when converged but the certificate ran out of time.");
  solve->add_option("game", args->game, "a bundled game (see `flinq list`) or a scenario file")
      ->required();
  AddSolverFlag(*solve, args->solver, false);
  AddScenarioFlags(*solve, args->overrides);
  solve->add_flag("--paper-protocol", args->paper_protocol,
                  "the paper's protocol: fixed eta0 and converged when the trajectory stops\n"
                  "moving, without the stationarity test, adaptive step and stall detection\n"
                  "(docs/algorithm.md); it wins over --convergence-test, --step-growth and\n"
                  "--stall-window");
  solve->add_option("-o,--output", args->output,
                    "write the result as JSON (docs/results.md) to this file; - for stdout,\n"
                    "which sends the summary to stderr");
  solve->add_flag("--certify", args->certify,
                  "check the solution's feedback-Nash condition: each player's best deviation\n"
                  "with the others' strategies fixed (docs/certificate.md); exit code 1 if a\n"
                  "player gains more than 1e-3 of its cost, 4 if the time budget ran out first");
  solve
      ->add_option("--certify-time", args->certify_time_s,
                   "wall-clock budget of --certify in seconds (inf for none)")
      ->check(PositiveValue())
      ->capture_default_str();
  solve->callback([args] { throw CLI::RuntimeError(RunSolve(*args)); });
}

}  // namespace flinq::cli
