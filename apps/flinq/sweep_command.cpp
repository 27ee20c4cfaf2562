// SPDX-License-Identifier: BSD-3-Clause
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <memory>
#include <string>
#include <tuple>
#include <vector>

#include "commands.hpp"
#include "shared_flags.hpp"
#include "flinq/experiments/monte_carlo.hpp"
#include "flinq/experiments/sweep.hpp"
#include "flinq/scenarios/bundled.hpp"

namespace flinq::cli {
namespace {

std::atomic<bool> interrupt_requested{false};

extern "C" void OnInterrupt(int) { interrupt_requested = true; }

struct SweepArgs {
  std::string game;
  int samples{324};
  unsigned seed{0};
  std::string eta0, epsilon;  // LO:HI, empty for the paper's range
  std::string solvers{"baseline,flat"};
  ScenarioOverrides overrides;
  int jobs{0};
  double q_star{1.0};
  std::string metric{"time_aligned"};
  std::string shard{"0/1"};
  std::string output;
  double perturb{0.0};  // spread σ of the initial states; used when perturb_given
  bool perturb_given{false};
  bool paper_protocol{false};
};

std::pair<double, double> ParseRange(const std::string& text, const char* option) {
  const auto colon = text.find(':');
  FLINQ_THROW_UNLESS(colon != std::string::npos,
                     option << ": must be LO:HI, got \"" << text << "\"");
  try {
    return {std::stod(text.substr(0, colon)), std::stod(text.substr(colon + 1))};
  } catch (const std::exception&) {
    FLINQ_THROW_UNLESS(false, option << ": must be LO:HI with numbers, got \"" << text << "\"");
  }
  return {};
}

/// Progress: a bar with an ETA on a terminal, plain lines every 10% otherwise.
class ProgressPrinter {
 public:
  ProgressPrinter() : tty_(isatty(STDERR_FILENO)), start_(std::chrono::steady_clock::now()) {}
  void operator()(int done, int total) {
    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    const double eta = done > 0 ? elapsed * (total - done) / done : 0.0;
    if (tty_) {
      const int width = 30, filled = width * done / total;
      std::fprintf(stderr, "\r  [%s%s] %d/%d  %.0f s left ", std::string(filled, '#').c_str(),
                   std::string(width - filled, '.').c_str(), done, total, eta);
      if (done == total) std::fprintf(stderr, "\n");
    } else if (done == total || done * 10 / total != (done - 1) * 10 / total) {
      std::fprintf(stderr, "  %d/%d runs done, %.0f s elapsed, about %.0f s left\n", done, total,
                   elapsed, eta);
    }
  }

 private:
  bool tty_;
  std::chrono::steady_clock::time_point start_;
};

std::pair<int, int> ParseShard(const std::string& text) {
  const auto slash = text.find('/');
  FLINQ_THROW_UNLESS(slash != std::string::npos, "--shard: must be I/N, got \"" << text << "\"");
  try {
    return {std::stoi(text.substr(0, slash)), std::stoi(text.substr(slash + 1))};
  } catch (const std::exception&) {
    FLINQ_THROW_UNLESS(false, "--shard: must be I/N with integers, got \"" << text << "\"");
  }
  return {};
}

/// A solve-time percentile for the summary line; a dash without successes.
std::string Seconds(double value) {
  if (!std::isfinite(value)) return "-";
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%.3g s", value);
  return buffer;
}

int RunMonteCarloCommand(const SweepArgs& args) {
  const auto start = std::chrono::steady_clock::now();
  const ScenarioSource game = LoadGame(args.game, args.overrides);
  MonteCarloOptions options;
  options.sigma = args.perturb;
  options.samples = args.samples;
  options.seed = args.seed;
  options.solvers = ParseSolverList(args.solvers);
  options.jobs = args.jobs;
  std::tie(options.shard_index, options.shard_count) = ParseShard(args.shard);
  options.Validate();
  const std::string name = game.nominal.name;
  const std::string directory = args.output.empty() ? "sweep_" + name : args.output;

  std::fprintf(stderr,
               "%s: %d initial states x %zu solvers (shard %d/%d) at the game's default "
               "settings; sd %g m on positions, %g rad on headings, %g m/s on speeds (sigma "
               "%g); solving the nominal game first\n",
               name.c_str(), options.samples, options.solvers.size(), options.shard_index,
               options.shard_count, options.sigma * PerturbationScale::kPositionM,
               options.sigma * PerturbationScale::kHeadingRad,
               options.sigma * PerturbationScale::kSpeedMps, options.sigma);
  std::signal(SIGINT, OnInterrupt);
  ProgressPrinter printer;
  const MonteCarloResult result = RunMonteCarlo(
      game, options, [&](int done, int total) { printer(done, total); }, &interrupt_requested);
  std::signal(SIGINT, SIG_DFL);
  WriteMonteCarlo(directory, game, options, result);
  if (result.interrupted) std::fprintf(stderr, "interrupted: kept the finished runs\n");
  for (SolverKind kind : options.solvers) {
    const MonteCarloStatistics stats = Statistics(result, kind);
    std::string failures;
    for (const auto& [status, count] : stats.statuses) {
      if (status != ToString(SolveStatus::kConverged)) {
        failures += ", " + std::to_string(count) + " " + status;
      }
    }
    std::printf(
        "  %-8s %d/%d successes (%.1f %%, converged with finite costs)%s; solve time "
        "of successes p50 %s, p90 %s, p99 %s\n",
        ToString(kind), stats.successes, stats.completed,
        stats.completed > 0 ? 100.0 * stats.successes / stats.completed : 0.0, failures.c_str(),
        Seconds(stats.time_p50_s).c_str(), Seconds(stats.time_p90_s).c_str(),
        Seconds(stats.time_p99_s).c_str());
  }
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("wrote %s/ (wall time %.1f s)\n", directory.c_str(), wall);
  return result.interrupted ? 130 : kExitOk;
}

int RunSweepCommand(const SweepArgs& args) {
  if (args.perturb_given) return RunMonteCarloCommand(args);
  const Scenario scenario = LoadScenario(args.game, args.overrides);
  SweepOptions options;
  SetPaperRanges(scenario.name, options);
  options.samples = args.samples;
  options.seed = args.seed;
  if (!args.eta0.empty()) options.eta0_range = ParseRange(args.eta0, "--eta0");
  if (!args.epsilon.empty()) options.epsilon_range = ParseRange(args.epsilon, "--epsilon");
  options.solvers = ParseSolverList(args.solvers);
  options.jobs = args.jobs;
  options.q_star = args.q_star;
  options.metric = ParseQualityMetric(args.metric.c_str());
  std::tie(options.shard_index, options.shard_count) = ParseShard(args.shard);
  options.paper_protocol = args.paper_protocol;
  options.Validate();
  const std::string directory = args.output.empty() ? "sweep_" + scenario.name : args.output;

  std::fprintf(stderr,
               "%s: %d pairs x %zu solvers (shard %d/%d), eta0 in [%g, %g], "
               "epsilon in [%g, %g]; computing the reference equilibria first\n",
               scenario.name.c_str(), options.samples, options.solvers.size(), options.shard_index,
               options.shard_count, options.eta0_range.first, options.eta0_range.second,
               options.epsilon_range.first, options.epsilon_range.second);
  std::signal(SIGINT, OnInterrupt);
  ProgressPrinter printer;
  const SweepResult result = RunSweep(
      scenario, options, [&](int done, int total) { printer(done, total); }, &interrupt_requested);
  std::signal(SIGINT, SIG_DFL);
  WriteSweep(directory, scenario, options, result);
  if (result.interrupted) std::fprintf(stderr, "interrupted: kept the finished runs\n");
  for (SolverKind kind : options.solvers) {
    int runs = 0, successes = 0;
    for (const SweepRow& row : result.rows) {
      if (row.solver != kind) continue;
      ++runs;
      successes += row.success;
    }
    std::printf("  %-8s %d/%d successes (q <= %g m and converged)\n", ToString(kind), successes,
                runs, options.q_star);
  }
  std::printf("wrote %s/\n", directory.c_str());
  return result.interrupted ? 130 : kExitOk;
}

}  // namespace

void AddSweepCommand(CLI::App& app) {
  auto args = std::make_shared<SweepArgs>();
  CLI::App* sweep = app.add_subcommand(
      "sweep",
      "The paper's sensitivity study: solve GAME for uniformly random (eta0, epsilon) pairs\n"
      "with each solver, and judge each run by q, its distance to the solver's reference\n"
      "equilibrium. Writes DIR/sweep.csv, summary.json and the trajectories for the report.\n"
      "With --perturb SIGMA instead: robustness over initial states, GAME solved from random\n"
      "initial states around its own at the default settings; writes DIR/monte_carlo.csv and\n"
      "monte_carlo.json (docs/sweep_format.md). The solver flags replace the game's settings\n"
      "for every run; the references keep eta0 0.1, tolerance 0.01 and 5000 iterations.");
  sweep->add_option("game", args->game, "a bundled game or a scenario file")->required();
  sweep
      ->add_option("--samples", args->samples,
                   "number of (eta0, epsilon) pairs, or of initial states with --perturb")
      ->capture_default_str();
  sweep->add_option("--seed", args->seed, "random seed of the pairs or initial states")
      ->capture_default_str();
  CLI::Option* perturb = sweep->add_option(
      "--perturb", args->perturb,
      "SIGMA >= 0: sample initial states with sd SIGMA m on positions, SIGMA*0.05 rad on "
      "headings and SIGMA*0.5 m/s on speeds (at least twice a player's min_speed), and solve "
      "each at the game's own eta0 and epsilon");
  CLI::Option* eta0 =
      sweep->add_option("--eta0", args->eta0,
                        "range LO:HI of eta0 (default: the paper's, 0.1:0.75 for the "
                        "intersection and 0.1:1 otherwise)");
  CLI::Option* epsilon =
      sweep->add_option("--epsilon", args->epsilon,
                        "range LO:HI of epsilon (default: the paper's, 1:10 for the intersection "
                        "and 1:50 otherwise)");
  AddSolverFlag(*sweep, args->solvers, true);
  AddScenarioFlags(*sweep, args->overrides, {"eta0", "epsilon"});
  sweep->add_option("--jobs", args->jobs, "worker threads (0: one per core)")
      ->capture_default_str();
  CLI::Option* q_star = sweep->add_option("--q-star", args->q_star, "success threshold q* on q, m")
                            ->capture_default_str();
  CLI::Option* metric =
      sweep
          ->add_option("--metric", args->metric,
                       "time_aligned (paper eq. quality_metric) or path (the reference scripts')")
          ->check(OneOf({"time_aligned", "path"}))
          ->capture_default_str();
  sweep
      ->add_option("--shard", args->shard,
                   "I/N: run only the pairs with index = I mod N (for job arrays; join the "
                   "shards with flinq merge)")
      ->capture_default_str();
  CLI::Option* paper_protocol = sweep->add_flag(
      "--paper-protocol", args->paper_protocol,
      "solve the runs under the paper's protocol (fixed eta0, converged when the trajectory\n"
      "stops moving); the references keep the stationarity test (docs/algorithm.md)");
  sweep->add_option("-o,--output", args->output, "output directory (default sweep_GAME)");
  // The Monte Carlo runs use the game's own settings and have no reference to measure q by.
  for (CLI::Option* option : {eta0, epsilon, q_star, metric, paper_protocol}) {
    perturb->excludes(option);
  }
  sweep->callback([args, perturb] {
    args->perturb_given = perturb->count() > 0;
    throw CLI::RuntimeError(RunSweepCommand(*args));
  });

  auto merge_args = std::make_shared<std::pair<std::vector<std::string>, std::string>>();
  CLI::App* merge = app.add_subcommand("merge", "Join the shard directories of one sweep");
  merge->add_option("shards", merge_args->first, "shard directories")->required();
  merge->add_option("-o,--output", merge_args->second, "output directory")->required();
  merge->callback([merge_args] {
    MergeSweeps(merge_args->first, merge_args->second);
    std::printf("wrote %s/\n", merge_args->second.c_str());
  });
}

}  // namespace flinq::cli
