// SPDX-License-Identifier: BSD-3-Clause
// `flinq simulate RESULT.json`: a solve's saved feedback strategies in closed loop on the true
// dynamics from perturbed starts, beside its open-loop controls (docs/mpc.md).
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include "commands.hpp"
#include "flinq/core/check.hpp"
#include "flinq/mpc/simulate.hpp"
#include "result_output.hpp"

namespace flinq::cli {
namespace {

constexpr const char* kBundledPrefix = "<bundled>/";

struct SimulateArgs {
  std::string result, game, output;
  mpc::SimulationOptions options;
};

/// The game the result names in "source" (a bundled game or a scenario file), or --game.
ScenarioSource LoadSavedGame(const mpc::SavedSolve& saved, const std::string& game) {
  if (!game.empty()) return LoadScenarioSource(game);
  if (saved.source.rfind(kBundledPrefix, 0) == 0) {
    return LoadScenarioSource(saved.source.substr(std::string(kBundledPrefix).size()));
  }
  std::error_code error;
  FLINQ_THROW_UNLESS(std::filesystem::is_regular_file(saved.source, error),
                     saved.path << ": source: the scenario file \"" << saved.source
                                << "\" is not found (name the game with --game)");
  return LoadScenarioSource(saved.source);
}

/// Costs with 3 decimals; distances to 3 significant digits (a re-execution's are ~1e-15).
void PrintRow(std::FILE* out, const char* what, double feedback, double open_loop,
              bool cost = false) {
  std::fprintf(out, cost ? "  %-34s %12.3f %12.3f\n" : "  %-34s %12.3g %12.3g\n", what, feedback,
               open_loop);
}

void PrintSummary(std::FILE* out, const mpc::SavedSolve& saved,
                  const mpc::SimulationOptions& options, const mpc::Simulation& simulation) {
  const mpc::PolicySummary fb = mpc::Summarize(simulation, true);
  const mpc::PolicySummary ol = mpc::Summarize(simulation, false);
  std::fprintf(out, "%s (%s solve of %s): %d run(s), perturb %g, disturbance %g, seed %u\n",
               saved.scenario.c_str(), ToString(saved.solver), saved.path.c_str(), options.runs,
               options.perturb_sigma, options.disturbance_sigma, options.seed);
  std::fprintf(out,
               "  re-execution of the saved strategies on the solver's dynamics: max error %.2e\n",
               simulation.reexecution_error);
  std::fprintf(out, "  %-34s %12s %12s\n", options.runs > 1 ? "(mean over runs)" : "", "feedback",
               "open loop");
  for (std::size_t i = 0; i < saved.players.size(); ++i) {
    const std::string label = saved.players[i] + " realized cost";
    PrintRow(out, label.c_str(), fb.mean_costs(int(i)), ol.mean_costs(int(i)), true);
  }
  PrintRow(out, "max deviation from the saved path m", fb.mean_max_deviation,
           ol.mean_max_deviation);
  PrintRow(out, "minimum distance between players m", fb.mean_minimum_distance,
           ol.mean_minimum_distance);
  if (options.runs > 1) {
    PrintRow(out, "worst max deviation m", fb.max_deviation, ol.max_deviation);
    PrintRow(out, "smallest minimum distance m", fb.minimum_distance, ol.minimum_distance);
  }
  if (fb.aborted_runs + ol.aborted_runs > 0) {
    std::fprintf(out, "  aborted runs: feedback %d, open loop %d\n", fb.aborted_runs,
                 ol.aborted_runs);
  }
}

int RunSimulate(const SimulateArgs& args) {
  args.options.Validate();
  const mpc::SavedSolve saved = mpc::ReadSavedSolve(args.result);
  const ScenarioSource game = LoadSavedGame(saved, args.game);
  ResultOutput output;
  if (!output.Open(args.output)) return kExitInvalidInput;
  const mpc::Simulation simulation = mpc::Simulate(game, saved, args.options);
  PrintSummary(output.summary(), saved, args.options, simulation);
  if (!output.Write(mpc::SimulationJson(game.nominal, saved, args.options, simulation))) {
    return kExitInvalidInput;
  }
  const bool aborted = mpc::Summarize(simulation, true).aborted_runs > 0 ||
                       mpc::Summarize(simulation, false).aborted_runs > 0;
  return aborted ? kExitNotConverged : kExitOk;
}

}  // namespace

void AddSimulateCommand(CLI::App& app) {
  auto args = std::make_shared<SimulateArgs>();
  CLI::App* simulate = app.add_subcommand(
      "simulate",
      "Execute a solve's saved feedback strategies (a result file of `flinq solve -o`) in\n"
      "closed loop on the true nonlinear dynamics from perturbed starts, beside its open-loop\n"
      "controls from the same starts: realized costs, deviation from the saved path, minimum\n"
      "distance (docs/mpc.md). Exit code 0, 1 when a run aborted, 2 for invalid input.");
  simulate->add_option("result", args->result, "a result file of `flinq solve -o`")->required();
  simulate->add_option("--game", args->game,
                       "the solved game (bundled name or scenario file); default: the result's "
                       "source");
  simulate
      ->add_option("--perturb", args->options.perturb_sigma,
                   "initial-state spread sigma in the Monte Carlo study's units (1 m,\n"
                   "0.05 rad, 0.5 m/s)")
      ->capture_default_str();
  simulate
      ->add_option("--disturbance", args->options.disturbance_sigma,
                   "process noise per step, sigma_w in the same units")
      ->capture_default_str();
  simulate->add_option("--runs", args->options.runs, "runs (starts)")->capture_default_str();
  simulate->add_option("--seed", args->options.seed, "seed of the starts and the noise")
      ->capture_default_str();
  simulate->add_option("-o,--output", args->output,
                       "write the runs as JSON (docs/mpc.md) to this file; - for stdout");
  simulate->callback([args] { throw CLI::RuntimeError(RunSimulate(*args)); });
}

}  // namespace flinq::cli
