// SPDX-License-Identifier: BSD-3-Clause
#include "flinq/experiments/sweep.hpp"

#include <algorithm>
#include <cmath>
#include <exception>
#include <filesystem>
#include <limits>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>
#include <thread>

#include "campaign.hpp"
#include "flinq/experiments/monte_carlo.hpp"
#include "flinq/io/csv.hpp"
#include "flinq/io/json_file.hpp"

namespace flinq {
namespace {

using detail::Json;
using detail::RowSummary;
using detail::WriteText;

SuccessStatistics Accumulate(const std::vector<RowSummary>& rows, const std::string& solver) {
  SuccessStatistics stats;
  double sum = 0.0;
  for (const RowSummary& row : rows) {
    if (row.solver != solver) continue;
    ++stats.completed;
    if (!row.success) continue;
    ++stats.successes;
    sum += row.solve_time_s;
  }
  const int n = stats.successes;
  if (n > 0) {
    stats.time_mean_s = sum / n;
    // Sample standard deviation, as MATLAB's std (the authors' scripts) computes it. Two
    // passes: Σt² − n·mean² cancels when the times are close (2.5 s ± 0.1 ms lost 7 digits).
    double squares = 0.0;
    for (const RowSummary& row : rows) {
      if (row.solver != solver || !row.success) continue;
      squares += (row.solve_time_s - stats.time_mean_s) * (row.solve_time_s - stats.time_mean_s);
    }
    stats.time_std_s = n > 1 ? std::sqrt(squares / (n - 1)) : 0.0;
  }
  return stats;
}

Json SolverSummary(const std::vector<RowSummary>& rows, const std::string& solver, int samples) {
  const SuccessStatistics stats = Accumulate(rows, solver);
  const bool any = stats.successes > 0;
  Json summary = detail::SuccessCounts(samples, stats.completed, stats.successes);
  summary["time_mean_s"] = any ? Json(stats.time_mean_s) : Json();
  summary["time_std_s"] = any ? Json(stats.time_std_s) : Json();
  return summary;
}

RowSummary Summarize(const SweepRow& row) {
  return {ToString(row.solver), ToString(row.status), row.success, row.solve_time_s};
}

const detail::Study& SweepStudy() {
  // Never destroyed, as static storage must be trivially destructible.
  static const auto* const study = new detail::Study{
      "sweep.csv",
      "summary.json",
      csv::SweepColumns(),
      csv::SweepColumns(),
      {"game", "samples", "seed", "eta0_range", "epsilon_range", "q_star", "metric"},
      "reference",
      SolverSummary};
  return *study;
}

Json ReferenceSummary(const SolveOutcome& reference) {
  return {{"status", ToString(reference.results.status)},
          {"iterations", reference.results.iterations},
          {"solve_time_s", reference.results.solve_time_s},
          {"eta0", reference.options.initial_step},
          {"epsilon", reference.options.trust_region},
          {"tolerance", reference.options.convergence_tolerance},
          {"max_iterations", reference.options.max_iterations}};
}

/// One line of sweep.csv, its fields in the order of csv::SweepColumns().
std::string CsvRow(const std::string& game, const SweepRow& row) {
  std::ostringstream line;
  // Every digit: a row's (eta0, epsilon) re-run with flinq solve must be the same run; the
  // iteration is sensitive to the last bits on some games (docs/RESULTS.md).
  line.precision(std::numeric_limits<double>::max_digits10);
  line << game << ',' << ToString(row.solver) << ',' << row.index << ',' << row.eta0 << ','
       << row.epsilon << ',' << ToString(row.status) << ',' << row.iterations << ','
       << row.solve_time_s << ',';
  if (std::isfinite(row.q)) line << row.q;
  line << ',' << (row.success ? 1 : 0) << '\n';
  return line.str();
}

Json SceneJson(const Scenario& scenario) {
  Json polylines = Json::object();
  for (const auto& [name, polyline] : scenario.polylines) {
    Json points = Json::array();
    for (const Point2& p : polyline->vertices()) points.push_back({p.x(), p.y()});
    polylines[name] = points;
  }
  Json players = Json::array();
  for (const ScenarioPlayer& p : scenario.players) {
    players.push_back({{"name", p.name}, {"model", p.model}, {"lane", p.lane}});
  }
  return {{"game", scenario.name},         {"description", scenario.description},
          {"dt", scenario.baseline->dt()}, {"horizon", scenario.baseline->horizon},
          {"polylines", polylines},        {"players", players}};
}

}  // namespace

void SweepOptions::Validate() const {
  FLINQ_THROW_UNLESS(samples >= 1, "--samples: must be at least 1, got " << samples);
  FLINQ_THROW_UNLESS(
      eta0_range.first > 0.0 && eta0_range.first <= eta0_range.second && eta0_range.second <= 1.0,
      "--eta0: must be a range LO:HI with 0 < LO <= HI <= 1");
  FLINQ_THROW_UNLESS(epsilon_range.first > 0.0 && epsilon_range.first <= epsilon_range.second &&
                         std::isfinite(epsilon_range.second),
                     "--epsilon: must be a range LO:HI with 0 < LO <= HI");
  FLINQ_THROW_UNLESS(!solvers.empty(), "--solver: must name at least one solver");
  FLINQ_THROW_UNLESS(jobs >= 0, "--jobs: must be >= 0, got " << jobs);
  FLINQ_THROW_UNLESS(std::isfinite(q_star) && q_star > 0.0, "--q-star: must be positive");
  FLINQ_THROW_UNLESS(shard_count >= 1 && shard_index >= 0 && shard_index < shard_count,
                     "--shard: must be I/N with 0 <= I < N");
  FLINQ_THROW_UNLESS(trajectory_stride >= 1, "trajectory stride must be at least 1");
}

void SetPaperRanges(const std::string& game, SweepOptions& options) {
  if (game == "intersection") {
    options.eta0_range = {0.1, 0.75};
    options.epsilon_range = {1.0, 10.0};
  } else {
    options.eta0_range = {0.1, 1.0};
    options.epsilon_range = {1.0, 50.0};
  }
}

std::vector<std::pair<double, double>> SamplePairs(const SweepOptions& options) {
  std::mt19937_64 rng(options.seed);
  std::uniform_real_distribution<double> eta0(options.eta0_range.first, options.eta0_range.second);
  std::uniform_real_distribution<double> epsilon(options.epsilon_range.first,
                                                 options.epsilon_range.second);
  std::vector<std::pair<double, double>> pairs(options.samples);
  for (auto& pair : pairs) {
    pair.first = eta0(rng);
    pair.second = epsilon(rng);
  }
  return pairs;
}

IlqOptions ReferenceOptions(const Scenario& scenario, SolverKind kind) {
  OptionOverrides overrides;
  overrides.eta0 = 0.1;
  overrides.tolerance = 1e-2;
  overrides.max_iterations = 5000;
  return ResolveOptions(scenario, kind, overrides);
}

SuccessStatistics Statistics(const SweepResult& result, SolverKind kind) {
  std::vector<RowSummary> rows;
  for (const SweepRow& row : result.rows) rows.push_back(Summarize(row));
  return Accumulate(rows, ToString(kind));
}

SolveOutcome SolveReference(const Scenario& scenario, SolverKind kind) {
  const SolveOutcome start =
      SolveScenario(scenario, kind, ResolveOptions(scenario, kind, OptionOverrides{}));
  if (!start.results.trajectory.states.allFinite()) {
    return SolveScenario(scenario, kind, ReferenceOptions(scenario, kind));
  }
  return SolveScenario(scenario, kind, ReferenceOptions(scenario, kind), &start);
}

std::vector<char> RunTasks(int count, int jobs, const std::function<void(int)>& task,
                           const SweepProgress& progress, const std::atomic<bool>* stop) {
  std::vector<char> done(count, 0);
  std::atomic<int> next{0};
  std::atomic<int> completed{0};
  std::atomic<bool> failed{false};
  std::exception_ptr first_error;
  std::mutex mutex;  // guards first_error and the progress callback
  auto worker = [&] {
    for (int t = next++; t < count; t = next++) {
      if (failed || (stop && stop->load())) return;
      try {
        task(t);
      } catch (...) {
        // An exception must not escape a thread (std::terminate): the caller rethrows it.
        std::lock_guard<std::mutex> lock(mutex);
        if (!first_error) first_error = std::current_exception();
        failed = true;
        return;
      }
      done[t] = 1;
      const int finished = ++completed;
      if (progress) {
        std::lock_guard<std::mutex> lock(mutex);
        progress(finished, count);
      }
    }
  };
  const int threads_wanted = jobs > 0 ? jobs : std::max(1u, std::thread::hardware_concurrency());
  std::vector<std::thread> threads;
  for (int j = 0; j < threads_wanted; ++j) threads.emplace_back(worker);
  for (std::thread& thread : threads) thread.join();
  if (first_error) std::rethrow_exception(first_error);
  return done;
}

SweepResult RunSweep(const Scenario& scenario, const SweepOptions& options,
                     const SweepProgress& progress, const std::atomic<bool>* stop) {
  options.Validate();
  SweepResult result;
  for (SolverKind kind : options.solvers) {
    result.references.push_back(SolveReference(scenario, kind));
  }
  const auto pairs = SamplePairs(options);
  struct Task {
    int solver_slot, index;
  };
  std::vector<Task> tasks;
  for (int s = 0; s < static_cast<int>(options.solvers.size()); ++s) {
    for (int n = 0; n < options.samples; ++n) {
      if (InShard(n, options.shard_index, options.shard_count)) tasks.push_back({s, n});
    }
  }
  const GameDims& dims = scenario.baseline->dims();
  const std::vector<PositionDims> positions = PlayerPositions(*scenario.baseline->dynamics);
  // A player whose model has no position has NaN there, so WriteSweep draws no such run.
  constexpr double kNoPosition = std::numeric_limits<double>::quiet_NaN();
  const int stride = options.trajectory_stride;
  const auto solve = [&](const Task& task) {
    const SolverKind kind = options.solvers[task.solver_slot];
    OptionOverrides overrides;
    overrides.eta0 = pairs[task.index].first;
    overrides.epsilon = pairs[task.index].second;
    overrides.paper_protocol = options.paper_protocol;
    const SolveOutcome outcome =
        SolveScenario(scenario, kind, ResolveOptions(scenario, kind, overrides));
    SweepRow row;
    row.solver = kind;
    row.index = task.index;
    row.eta0 = pairs[task.index].first;
    row.epsilon = pairs[task.index].second;
    row.status = outcome.results.status;
    row.iterations = outcome.results.iterations;
    row.solve_time_s = outcome.results.solve_time_s;
    const Matrix& reference = result.references[task.solver_slot].nonlinear.states;
    row.q = Quality(outcome.nonlinear.states, reference, positions, options.metric);
    row.success = outcome.results.converged() && std::isfinite(row.q) && row.q <= options.q_star;
    const Matrix& x = outcome.nonlinear.states;
    const int steps = static_cast<int>((x.cols() + stride - 1) / stride);
    row.positions.resize(2 * dims.num_players(), steps);
    for (int c = 0; c < steps; ++c) {
      for (int i = 0; i < dims.num_players(); ++i) {
        const std::optional<PositionDims> p = scenario.baseline->dynamics->position(i);
        row.positions(2 * i, c) = p ? x(p->x, c * stride) : kNoPosition;
        row.positions(2 * i + 1, c) = p ? x(p->y, c * stride) : kNoPosition;
      }
    }
    return row;
  };
  result.rows = detail::RunRows<SweepRow, Task>(tasks, options.jobs, solve, progress, stop,
                                                result.interrupted);
  return result;
}

void WriteSweep(const std::string& directory, const Scenario& scenario, const SweepOptions& options,
                const SweepResult& result) {
  std::string lines;
  std::vector<RowSummary> summaries;
  std::map<std::string, Json> trajectories;
  for (const SweepRow& row : result.rows) {
    lines += CsvRow(scenario.name, row);
    summaries.push_back(Summarize(row));
    if (!row.positions.allFinite()) continue;
    Json positions = Json::array();
    for (int c = 0; c < row.positions.cols(); ++c) {
      Json step = Json::array();
      for (int i = 0; i < row.positions.rows() / 2; ++i) {
        step.push_back({row.positions(2 * i, c), row.positions(2 * i + 1, c)});
      }
      positions.push_back(step);
    }
    trajectories[ToString(row.solver)].push_back({{"index", row.index}, {"positions", positions}});
  }
  Json summary = {{"game", scenario.name},
                  {"samples", options.samples},
                  {"seed", options.seed},
                  {"eta0_range", {options.eta0_range.first, options.eta0_range.second}},
                  {"epsilon_range", {options.epsilon_range.first, options.epsilon_range.second}},
                  {"q_star", options.q_star},
                  {"metric", ToString(options.metric)},
                  {"protocol", options.paper_protocol ? "paper" : "stationarity"},
                  {"shard", {options.shard_index, options.shard_count}},
                  {"interrupted", result.interrupted}};
  std::vector<Json> references;
  for (const SolveOutcome& reference : result.references) {
    references.push_back(ReferenceSummary(reference));
  }
  detail::WriteStudy(directory, SweepStudy(), lines, summaries, summary, options.solvers,
                     references, options.samples);
  for (std::size_t s = 0; s < options.solvers.size(); ++s) {
    const std::string name = ToString(options.solvers[s]);
    WriteText(directory + "/reference_" + name + ".json",
              ResultJson(scenario, result.references[s]));
    Json runs = {{"stride", options.trajectory_stride},
                 {"runs", trajectories.count(name) ? trajectories[name] : Json::array()}};
    WriteText(directory + "/trajectories_" + name + ".json", runs.dump() + "\n");
  }
  WriteScene(directory, scenario);
}

void WriteScene(const std::string& directory, const Scenario& scenario) {
  std::filesystem::create_directories(directory);
  WriteText(directory + "/scene.json", SceneJson(scenario).dump(1) + "\n");
}

namespace {

void MergePairSweeps(const std::vector<std::string>& directories, const std::string& output) {
  // The runs' trajectories, by solver, and their stride, beside the campaign's files.
  std::map<std::string, Json> runs;
  Json stride;
  const Json summary = detail::MergeStudy(
      directories, output, SweepStudy(), [&](const std::string& dir, const Json& shard) {
        for (const auto& [name, solver] : shard.at("solvers").items()) {
          const Json traj = io::ReadJsonFile(dir + "/trajectories_" + name + ".json");
          for (const Json& run : traj.at("runs")) runs[name].push_back(run);
          stride = traj.at("stride");
        }
      });
  for (const auto& [name, solver] : summary.at("solvers").items()) {
    const Json traj = {{"stride", stride}, {"runs", runs.count(name) ? runs[name] : Json::array()}};
    WriteText(output + "/trajectories_" + name + ".json", traj.dump() + "\n");
    detail::CopyFromShard(directories.front(), output, "reference_" + name + ".json");
  }
}

}  // namespace

void MergeSweeps(const std::vector<std::string>& directories, const std::string& output) {
  FLINQ_THROW_UNLESS(!directories.empty(), "merge: no shard directories given");
  const std::string& first = directories.front();
  const bool pairs = std::filesystem::exists(first + "/summary.json");
  const bool monte_carlo = std::filesystem::exists(first + "/monte_carlo.json");
  FLINQ_THROW_UNLESS(pairs || monte_carlo,
                     "merge: " << first
                               << " holds neither summary.json nor monte_carlo.json (a "
                                  "directory written by flinq sweep, docs/sweep_format.md)");
  if (pairs) MergePairSweeps(directories, output);
  if (monte_carlo) MergeMonteCarlo(directories, output);
}

}  // namespace flinq
