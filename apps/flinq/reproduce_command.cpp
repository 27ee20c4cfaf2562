// SPDX-License-Identifier: BSD-3-Clause
#include <algorithm>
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
#include "flinq/solver/ilq_results.hpp"

namespace flinq::cli {
namespace {

struct ReproduceArgs {
  std::string directory{"out"};
  int samples{324};
  int jobs{0};
  std::vector<std::string> games;  ///< a subset of the paper's games; empty means all
};

std::string Row(const PaperGame& game, SolverKind kind, const SweepResult& result,
                const SweepOptions& options) {
  const SuccessStatistics stats = Statistics(result, kind);
  int converged = 0, iterations = 0;
  for (const SweepRow& row : result.rows) {
    if (row.solver != kind) continue;
    converged += row.status == SolveStatus::kConverged;
    iterations += row.iterations;
  }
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
  std::snprintf(row, sizeof row,
                "| %s | %s | %s | %d/%d (%.0f%%) | %d | %.1f | %s | %s | %s, %d iterations |\n",
                options.paper_protocol ? "paper" : "stationarity", game.name.c_str(),
                ToString(kind), stats.successes, stats.completed,
                stats.completed > 0 ? 100.0 * stats.successes / stats.completed : 0.0, converged,
                stats.completed > 0 ? static_cast<double>(iterations) / stats.completed : 0.0,
                time, paper_time, ToString(reference.status), reference.iterations);
  return row;
}

int RunReproduce(const ReproduceArgs& args) {
  SweepOptions checked;  // the flags' problems before anything is written
  checked.samples = args.samples;
  checked.jobs = args.jobs;
  checked.Validate();
  std::filesystem::create_directories(args.directory);
  std::ostringstream table;
  table << "| protocol | game | solver | successes | converged | mean iterations | time of "
           "successful runs (ours) | paper | reference equilibrium |\n"
           "|---|---|---|---|---|---|---|---|---|\n";
  std::vector<std::string> sweeps;
  for (const bool paper_protocol : {true, false}) {
    for (const PaperGame& game : PaperGames()) {
      if (!args.games.empty() &&
          std::find(args.games.begin(), args.games.end(), game.name) == args.games.end()) {
        continue;
      }
      const Scenario scenario = LoadScenario(game.name);
      SweepOptions options;
      SetPaperRanges(game.name, options);
      options.samples = args.samples;
      options.jobs = args.jobs;
      options.paper_protocol = paper_protocol;
      const char* protocol = paper_protocol ? "paper" : "stationarity";
      std::fprintf(stderr, "%s, %s protocol: %d pairs x 2 solvers\n", game.name.c_str(), protocol,
                   options.samples);
      const SweepResult result = RunSweep(scenario, options, nullptr, nullptr);
      sweeps.push_back(args.directory + "/" + game.name + (paper_protocol ? "_paper" : ""));
      WriteSweep(sweeps.back(), scenario, options, result);
      for (SolverKind kind : options.solvers) table << Row(game, kind, result, options);
    }
  }
  const std::string report = args.directory + "/report.html";
  WriteHtmlReport(sweeps, report);
  std::ofstream(args.directory + "/RESULTS.md")
      << "# flinq: the paper's sensitivity study, reproduced\n\n"
      << "`flinq reproduce` solved each game for " << args.samples
      << " uniformly random (η0, ε) pairs (seed 0, the paper's ranges) with both algorithms, "
         "under two protocols: the paper's (fixed η0, converged when the trajectory stops "
         "moving) and flinq's default (converged when every player is stationary; adaptive "
         "step; stall detection; docs/algorithm.md). A run succeeds when it converged and its "
         "distance q to that algorithm's reference equilibrium (a stationarity-tested solve) "
         "is at most q* = 1 m. Times are mean ± sd over successful runs.\n\n"
      << table.str() << "\nThe plots are in report.html; each game's runs are in its folder.\n";
  std::printf("%s", table.str().c_str());
  std::printf("wrote %s/RESULTS.md, %s and one sweep folder per game and protocol\n",
              args.directory.c_str(),
              report.c_str());
  return kExitOk;
}

}  // namespace

void AddReproduceCommand(CLI::App& app) {
  auto args = std::make_shared<ReproduceArgs>();
  CLI::App* reproduce = app.add_subcommand(
      "reproduce",
      "Reproduce the paper's study: sweep the three games (intersection, overtaking,\n"
      "roundabout) with both solvers under the paper's protocol and flinq's stationarity\n"
      "test, then write report.html and RESULTS.md.");
  reproduce->add_option("-o,--output", args->directory, "output directory")->capture_default_str();
  // Both are checked by RunReproduce before it writes anything.
  reproduce->add_option("--samples", args->samples, "(eta0, epsilon) pairs per game")
      ->capture_default_str();
  reproduce->add_option("--jobs", args->jobs, "worker threads (0: one per core)")
      ->capture_default_str();
  std::vector<std::string> names;
  for (const PaperGame& game : PaperGames()) names.push_back(game.name);
  reproduce->add_option("--games", args->games, "only these of the paper's games (default: all)")
      ->check(CLI::IsMember(names));
  reproduce->callback([args] { throw CLI::RuntimeError(RunReproduce(*args)); });
}

}  // namespace flinq::cli
