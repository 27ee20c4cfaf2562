// SPDX-License-Identifier: BSD-3-Clause
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "commands.hpp"
#include "flinq/experiments/sweep.hpp"
#include "flinq/report/html_report.hpp"
#include "flinq/report/paper.hpp"
#include "flinq/scenarios/bundled.hpp"

namespace flinq::cli {
namespace {

struct ReproduceArgs {
  std::string directory{"out"};
  int samples{324};
  int jobs{0};
};

std::string Row(const PaperGame& game, SolverKind kind, const SweepResult& result,
                const SweepOptions& options) {
  const SuccessStatistics stats = Statistics(result, kind);
  char time[64] = "—";
  if (stats.successes > 0) {
    std::snprintf(time, sizeof time, "%.4f ± %.4f s", stats.time_mean_s, stats.time_std_s);
  }
  // The paper's mean ± sd solve time of successful runs (assets/report/paper.json).
  const PaperSolveTime& paper = game.solve_time.at(ToString(kind));
  char paper_time[64];
  std::snprintf(paper_time, sizeof paper_time, "%.4f ± %.4f s", paper.mean_s, paper.sd_s);
  const int slot = kind == options.solvers.front() ? 0 : 1;
  const IlqResults& reference = result.references[slot].results;
  char row[512];
  std::snprintf(row, sizeof row, "| %s | %s | %d/%d (%.0f%%) | %s | %s | %s, %d iterations |\n",
                game.name.c_str(), ToString(kind), stats.successes, stats.completed,
                stats.completed > 0 ? 100.0 * stats.successes / stats.completed : 0.0, time,
                paper_time,
                ToString(reference.status), reference.iterations);
  return row;
}

int RunReproduce(const ReproduceArgs& args) {
  std::filesystem::create_directories(args.directory);
  std::ostringstream table;
  table << "| game | solver | successes | time of successful runs (ours) | paper | reference "
           "equilibrium |\n|---|---|---|---|---|---|\n";
  std::vector<std::string> sweeps;
  for (const PaperGame& game : PaperGames()) {
    const Scenario scenario = LoadScenario(game.name);
    SweepOptions options;
    SetPaperRanges(game.name, options);
    options.samples = args.samples;
    options.jobs = args.jobs;
    std::fprintf(stderr, "%s: %d pairs x 2 solvers\n", game.name.c_str(), options.samples);
    const SweepResult result = RunSweep(scenario, options, nullptr, nullptr);
    sweeps.push_back(args.directory + "/" + game.name);
    WriteSweep(sweeps.back(), scenario, options, result);
    for (SolverKind kind : options.solvers) table << Row(game, kind, result, options);
  }
  const std::string report = args.directory + "/report.html";
  WriteHtmlReport(sweeps, report);
  std::ofstream(args.directory + "/RESULTS.md")
      << "# flinq: the paper's sensitivity study, reproduced\n\n"
      << "`flinq reproduce` solved each game for " << args.samples
      << " uniformly random (η0, ε) pairs (seed 0, the paper's ranges) with both algorithms. "
         "A run succeeds when it converged and its distance q to that algorithm's reference "
         "equilibrium is at most q* = 1 m. Times are mean ± sd over successful runs.\n\n"
      << table.str() << "\nThe plots are in report.html; each game's runs are in its folder.\n";
  std::printf("%s", table.str().c_str());
  std::printf("wrote %s/RESULTS.md, %s and one sweep folder per game\n", args.directory.c_str(),
              report.c_str());
  return kExitOk;
}

}  // namespace

void AddReproduceCommand(CLI::App& app) {
  auto args = std::make_shared<ReproduceArgs>();
  CLI::App* reproduce = app.add_subcommand(
      "reproduce",
      "Reproduce the paper's study: sweep the three games (intersection, overtaking,\n"
      "roundabout) with both solvers, then write report.html and RESULTS.md.");
  reproduce->add_option("-o,--output", args->directory, "output directory")->capture_default_str();
  reproduce->add_option("--samples", args->samples, "(eta0, epsilon) pairs per game")
      ->capture_default_str();
  reproduce->add_option("--jobs", args->jobs, "worker threads (0: one per core)")
      ->capture_default_str();
  reproduce->callback([args] { throw CLI::RuntimeError(RunReproduce(*args)); });
}

}  // namespace flinq::cli
