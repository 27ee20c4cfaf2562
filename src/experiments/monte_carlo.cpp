// SPDX-License-Identifier: BSD-3-Clause
#include "flinq/experiments/monte_carlo.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>

#include "campaign.hpp"
#include "flinq/io/csv.hpp"
#include "flinq/io/json_file.hpp"
#include "flinq/scenarios/bundled.hpp"

namespace flinq {
namespace {

using detail::Json;
using detail::RowSummary;
using detail::WriteText;

/// The loader's default min_speed (docs/scenarios.md), for players whose file omits it.
constexpr double kDefaultMinSpeed = 0.01;

/// The perturbed states of a player, in the order the generator draws them.
using csv::kPerturbedStates;

double Scale(const std::string& state) {
  if (state == "theta") return PerturbationScale::kHeadingRad;
  if (state == "v") return PerturbationScale::kSpeedMps;
  return PerturbationScale::kPositionM;
}

/// Index of `state` in player i's state, or -1 for a model without it.
int StateIndex(const ScenarioPlayer& player, const std::string& state) {
  const auto it = std::find(player.state_names.begin(), player.state_names.end(), state);
  return it == player.state_names.end() ? -1 : static_cast<int>(it - player.state_names.begin());
}

Json ParseText(const ScenarioSource& game) {
  try {
    return Json::parse(game.text);
  } catch (const Json::exception& e) {
    throw ScenarioError(game.source + ": " + e.what());
  }
}

Json NumberOrNull(double value) { return std::isfinite(value) ? Json(value) : Json(); }

MonteCarloStatistics Accumulate(const std::vector<RowSummary>& rows, const std::string& solver) {
  MonteCarloStatistics stats;
  std::vector<double> times;
  for (const RowSummary& row : rows) {
    if (row.solver != solver) continue;
    ++stats.completed;
    ++stats.statuses[row.status];
    if (!row.success) continue;
    ++stats.successes;
    times.push_back(row.solve_time_s);
  }
  stats.time_p50_s = Percentile(times, 0.5);
  stats.time_p90_s = Percentile(times, 0.9);
  stats.time_p99_s = Percentile(times, 0.99);
  return stats;
}

Json SolverSummary(const std::vector<RowSummary>& rows, const std::string& solver, int samples) {
  const MonteCarloStatistics stats = Accumulate(rows, solver);
  Json summary = detail::SuccessCounts(samples, stats.completed, stats.successes);
  summary["time_p50_s"] = NumberOrNull(stats.time_p50_s);
  summary["time_p90_s"] = NumberOrNull(stats.time_p90_s);
  summary["time_p99_s"] = NumberOrNull(stats.time_p99_s);
  summary["statuses"] = stats.statuses;
  return summary;
}

RowSummary Summarize(const MonteCarloRow& row) {
  return {ToString(row.solver), ToString(row.status), row.success, row.solve_time_s};
}

/// The study of `players` players' perturbed starts.
detail::Study MonteCarloStudy(int players) {
  return {"monte_carlo.csv",
          "monte_carlo.json",
          csv::MonteCarloColumns(players),
          {"solver", "index", "status", "solve_time_s", "success"},
          {"game", "samples", "seed", "sigma", "spread", "players"},
          "nominal",
          SolverSummary};
}

/// One line of monte_carlo.csv, its fields in the order of csv::MonteCarloColumns().
std::string CsvRow(const Scenario& scenario, const MonteCarloRow& row) {
  const GameDims& dims = scenario.baseline->dims();
  std::ostringstream line;
  // Every digit, so that a row's start re-runs exactly.
  line.precision(std::numeric_limits<double>::max_digits10);
  line << scenario.name << ',' << ToString(row.solver) << ',' << row.index;
  for (int i = 0; i < dims.num_players(); ++i) {
    for (const char* state : kPerturbedStates) {
      const int index = StateIndex(scenario.players[i], state);
      line << ',';
      if (index >= 0) line << row.initial_offset(dims.state_offset(i) + index);
    }
  }
  line << ',' << ToString(row.status) << ',' << row.iterations << ',' << row.solve_time_s;
  for (int i = 0; i < dims.num_players(); ++i) {
    line << ',';
    if (std::isfinite(row.costs(i))) line << row.costs(i);
  }
  line << ',';
  if (std::isfinite(row.minimum_distance)) line << row.minimum_distance;
  line << ',' << (row.success ? 1 : 0) << '\n';
  return line.str();
}

Json NominalSummary(const Scenario& scenario, const MonteCarloRow& row) {
  const IlqOptions options = ResolveOptions(scenario, row.solver, OptionOverrides{});
  Json costs = Json::array();
  for (int i = 0; i < row.costs.size(); ++i) costs.push_back(NumberOrNull(row.costs(i)));
  return {{"status", ToString(row.status)},
          {"iterations", row.iterations},
          {"solve_time_s", row.solve_time_s},
          {"costs", costs},
          {"min_distance_m", NumberOrNull(row.minimum_distance)},
          {"eta0", options.initial_step},
          {"epsilon", options.trust_region},
          {"tolerance", options.convergence_tolerance},
          {"max_iterations", options.max_iterations}};
}

MonteCarloRow SolveRow(const Scenario& nominal, ScenarioSolver& solver, SolverKind kind,
                       const Vector& x0, int index) {
  const SolveOutcome outcome = solver.Solve(x0);
  MonteCarloRow row;
  row.solver = kind;
  row.index = index;
  row.initial_offset = x0 - nominal.baseline->initial_state;
  row.status = outcome.results.status;
  row.iterations = outcome.results.iterations;
  row.solve_time_s = outcome.results.solve_time_s;
  const Trajectory& trajectory = outcome.nonlinear;
  const bool finite = trajectory.states.allFinite() && trajectory.controls.allFinite();
  // NaN where a cost is not finite, and everywhere when the trajectory is not.
  row.costs = outcome.game_costs.unaryExpr([finite](double cost) {
    return finite && std::isfinite(cost) ? cost : std::numeric_limits<double>::quiet_NaN();
  });
  row.minimum_distance =
      finite ? outcome.minimum_distance : std::numeric_limits<double>::quiet_NaN();
  row.success = outcome.results.converged() && finite && row.costs.allFinite();
  return row;
}

/// The workers' solvers of the nominal game: a task takes a free one of its kind, made on
/// first need, and gives it back, so that each worker builds each solver once.
class SolverPool {
 public:
  SolverPool(const Scenario& scenario, const std::vector<SolverKind>& kinds)
      : scenario_(scenario) {
    for (SolverKind kind : kinds) {
      options_[Slot(kind)] = ResolveOptions(scenario, kind, OptionOverrides{});
    }
  }

  MonteCarloRow Solve(SolverKind kind, const Vector& x0, int index) {
    std::unique_ptr<ScenarioSolver> solver;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      std::vector<std::unique_ptr<ScenarioSolver>>& free = free_[Slot(kind)];
      if (!free.empty()) {
        solver = std::move(free.back());
        free.pop_back();
      }
    }
    if (solver == nullptr) {
      solver = std::make_unique<ScenarioSolver>(scenario_, kind, options_[Slot(kind)]);
    }
    MonteCarloRow row = SolveRow(scenario_, *solver, kind, x0, index);
    std::lock_guard<std::mutex> lock(mutex_);
    free_[Slot(kind)].push_back(std::move(solver));
    return row;
  }

 private:
  static int Slot(SolverKind kind) { return kind == SolverKind::kBaseline ? 0 : 1; }
  const Scenario& scenario_;
  IlqOptions options_[2];
  std::mutex mutex_;
  std::vector<std::unique_ptr<ScenarioSolver>> free_[2];
};

}  // namespace

void MonteCarloOptions::Validate() const {
  FLINQ_THROW_UNLESS(std::isfinite(sigma) && sigma >= 0.0,
                     "--perturb: must be a finite number >= 0, got " << sigma);
  FLINQ_THROW_UNLESS(samples >= 1, "--samples: must be at least 1, got " << samples);
  FLINQ_THROW_UNLESS(!solvers.empty(), "--solver: must name at least one solver");
  FLINQ_THROW_UNLESS(jobs >= 0, "--jobs: must be >= 0, got " << jobs);
  FLINQ_THROW_UNLESS(shard_count >= 1 && shard_index >= 0 && shard_index < shard_count,
                     "--shard: must be I/N with 0 <= I < N");
}

ScenarioSource LoadScenarioSource(const std::string& name_or_path) {
  for (const BundledScenario& bundled : BundledScenarios()) {
    if (name_or_path == bundled.name) {
      const std::string source = std::string("<bundled>/") + bundled.name;
      return {bundled.text, source, ParseScenario(bundled.text, source)};
    }
  }
  // LoadScenario names the bundled games when there is no such file, and checks the file.
  Scenario nominal = LoadScenario(name_or_path);
  std::ifstream file(name_or_path, std::ios::binary);
  std::ostringstream text;
  text << file.rdbuf();
  return {text.str(), name_or_path, std::move(nominal)};
}

std::vector<double> SpeedFloors(const ScenarioSource& game) {
  const Json root = ParseText(game);
  const Json& players = root.at("players");
  const GameDims& dims = game.nominal.baseline->dims();
  std::vector<double> floors;
  for (std::size_t i = 0; i < players.size(); ++i) {
    const double min_speed = players[i].value("min_speed", kDefaultMinSpeed);
    double floor = PerturbationScale::kSpeedFloorFactor * min_speed;
    // Never above the nominal speed: σ = 0 must give the nominal game.
    const int v = StateIndex(game.nominal.players[i], "v");
    if (v >= 0) {
      floor = std::min(
          floor, game.nominal.baseline->initial_state(dims.state_offset(static_cast<int>(i)) + v));
    }
    floors.push_back(floor);
  }
  return floors;
}

std::vector<Vector> SampleInitialStates(const ScenarioSource& game, double sigma, int samples,
                                        unsigned seed) {
  FLINQ_THROW_UNLESS(std::isfinite(sigma) && sigma >= 0.0,
                     "--perturb: must be a finite number >= 0, got " << sigma);
  const Vector& nominal = game.nominal.baseline->initial_state;
  const GameDims& dims = game.nominal.baseline->dims();
  const std::vector<double> floors = SpeedFloors(game);
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::vector<Vector> states(samples, nominal);
  for (Vector& x0 : states) {
    for (int i = 0; i < dims.num_players(); ++i) {
      for (const char* state : kPerturbedStates) {
        const double offset = sigma * Scale(state) * normal(rng);
        const int index = StateIndex(game.nominal.players[i], state);
        if (index < 0) continue;
        double& value = x0(dims.state_offset(i) + index);
        value += offset;
        if (std::string(state) == "v") value = std::max(value, floors[i]);
      }
    }
  }
  return states;
}

Scenario WithInitialState(const ScenarioSource& game, const Vector& x0) {
  const GameDims& dims = game.nominal.baseline->dims();
  FLINQ_THROW_UNLESS(x0.size() == dims.nx(),
                     "initial state: expected " << dims.nx() << " entries, got " << x0.size());
  Json root = ParseText(game);
  for (int i = 0; i < dims.num_players(); ++i) {
    Json state = Json::object();
    const ScenarioPlayer& player = game.nominal.players[i];
    for (std::size_t s = 0; s < player.state_names.size(); ++s) {
      state[player.state_names[s]] = x0(dims.state_offset(i) + static_cast<int>(s));
    }
    root.at("players").at(i)["initial_state"] = state;
  }
  // nlohmann writes the shortest text that reads back as the same double.
  return ParseScenario(root.dump(), game.source);
}

MonteCarloStatistics Statistics(const MonteCarloResult& result, SolverKind kind) {
  std::vector<RowSummary> rows;
  for (const MonteCarloRow& row : result.rows) rows.push_back(Summarize(row));
  return Accumulate(rows, ToString(kind));
}

MonteCarloResult RunMonteCarlo(const ScenarioSource& game, const MonteCarloOptions& options,
                               const SweepProgress& progress, const std::atomic<bool>* stop) {
  options.Validate();
  MonteCarloResult result;
  SolverPool solvers(game.nominal, options.solvers);
  for (SolverKind kind : options.solvers) {
    result.nominal.push_back(solvers.Solve(kind, game.nominal.baseline->initial_state, -1));
  }
  const std::vector<Vector> states =
      SampleInitialStates(game, options.sigma, options.samples, options.seed);
  struct Task {
    int index;
    SolverKind solver;
  };
  // Sample-major, so that an interrupted run holds both solvers' rows of most samples.
  std::vector<Task> tasks;
  for (int n = 0; n < options.samples; ++n) {
    if (!InShard(n, options.shard_index, options.shard_count)) continue;
    for (SolverKind kind : options.solvers) tasks.push_back({n, kind});
  }
  const auto solve = [&](const Task& task) {
    return solvers.Solve(task.solver, states[task.index], task.index);
  };
  result.rows = detail::RunRows<MonteCarloRow, Task>(tasks, options.jobs, solve, progress, stop,
                                                     result.interrupted);
  return result;
}

void WriteMonteCarlo(const std::string& directory, const ScenarioSource& game,
                     const MonteCarloOptions& options, const MonteCarloResult& result) {
  const Scenario& scenario = game.nominal;
  WriteScene(directory, scenario);
  std::string lines;
  std::vector<RowSummary> summaries;
  for (const MonteCarloRow& row : result.rows) {
    lines += CsvRow(scenario, row);
    summaries.push_back(Summarize(row));
  }
  Json names = Json::array();
  for (const ScenarioPlayer& player : scenario.players) names.push_back(player.name);
  Json summary = {{"game", scenario.name},
                  {"samples", options.samples},
                  {"seed", options.seed},
                  {"sigma", options.sigma},
                  {"spread",
                   {{"position_m", options.sigma * PerturbationScale::kPositionM},
                    {"heading_rad", options.sigma * PerturbationScale::kHeadingRad},
                    {"speed_mps", options.sigma * PerturbationScale::kSpeedMps},
                    {"speed_floor_mps", SpeedFloors(game)}}},
                  {"players", names},
                  {"shard", {options.shard_index, options.shard_count}},
                  {"interrupted", result.interrupted}};
  std::vector<Json> nominal;
  for (const MonteCarloRow& row : result.nominal) nominal.push_back(NominalSummary(scenario, row));
  detail::WriteStudy(directory, MonteCarloStudy(scenario.baseline->dims().num_players()), lines,
                     summaries, summary, options.solvers, nominal, options.samples);
}

void MergeMonteCarlo(const std::vector<std::string>& directories, const std::string& output) {
  FLINQ_THROW_UNLESS(!directories.empty(), "merge: no shard directories given");
  // The columns depend on the number of players, which the first shard's summary lists.
  const int players = static_cast<int>(
      io::ReadJsonFile(directories.front() + "/monte_carlo.json").at("players").size());
  detail::MergeStudy(directories, output, MonteCarloStudy(players));
}

}  // namespace flinq
