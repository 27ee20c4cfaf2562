// SPDX-License-Identifier: BSD-3-Clause
#include "sweep_reader.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "flinq/core/check.hpp"
#include "flinq/core/percentile.hpp"
#include "flinq/io/csv.hpp"
#include "flinq/io/json_file.hpp"
#include "html_text.hpp"
#include "solve_report.hpp"

namespace flinq::report_detail {
namespace {

namespace fs = std::filesystem;

/// Solvers in the paper's order (baseline left, ours right), then any others by name.
std::vector<std::string> SolverOrder(const Json& solvers) {
  std::vector<std::string> names;
  for (const char* known : {"baseline", "flat"}) {
    if (solvers.contains(known)) names.emplace_back(known);
  }
  for (const auto& [name, value] : solvers.items()) {
    if (name != "baseline" && name != "flat") names.push_back(name);
  }
  return names;
}

void ReadScene(const fs::path& dir, Game& game) {
  const fs::path path = dir / "scene.json";
  const std::string file = path.string();
  const Json scene = io::ReadJsonFile(path.string());
  game.dt = FiniteNumber(At(scene, "dt", file), file + ": dt");
  FLINQ_THROW_UNLESS(game.dt > 0.0, file << ": dt: must be positive, got " << game.dt);
  game.horizon = Integer(At(scene, "horizon", file), file + ": horizon");
  FLINQ_THROW_UNLESS(game.horizon >= 1, file << ": horizon: must be at least 1");
  if (Has(scene, "description")) {
    game.description = String(scene.at("description"), file + ": description");
  }
  Json polylines = Json::array();
  if (Has(scene, "polylines")) {
    const Json& all = scene.at("polylines");
    FLINQ_THROW_UNLESS(all.is_object(), file << ": polylines: expected an object name → points");
    for (const auto& [name, points] : all.items()) {
      const std::string where = file + ": polylines." + name;
      FLINQ_THROW_UNLESS(points.is_array(), where << ": expected an array of [x, y]");
      Json line = Json::array();
      for (std::size_t k = 0; k < points.size(); ++k) {
        const Json p = Point(points[k], where + "[" + std::to_string(k) + "]");
        FLINQ_THROW_UNLESS(!p.is_null(), where << "[" << k << "]: not finite");
        line.push_back(p);
      }
      polylines.push_back({{"name", name}, {"points", line}});
    }
  }
  const Json& players = At(scene, "players", file);
  FLINQ_THROW_UNLESS(players.is_array() && !players.empty(),
                     file << ": players: expected a non-empty array");
  Json player_data = Json::array();
  for (std::size_t i = 0; i < players.size(); ++i) {
    const std::string where = file + ": players[" + std::to_string(i) + "]";
    PlayerInfo info;
    info.name = String(At(players[i], "name", where), where + ".name");
    if (Has(players[i], "model")) info.model = String(players[i].at("model"), where + ".model");
    if (Has(players[i], "lane")) info.lane = String(players[i].at("lane"), where + ".lane");
    player_data.push_back({{"name", info.name}, {"model", info.model}, {"lane", info.lane}});
    game.players.push_back(std::move(info));
  }
  game.data["dt"] = game.dt;
  game.data["horizon"] = game.horizon;
  game.data["polylines"] = std::move(polylines);
  game.data["players"] = std::move(player_data);
}

/// The optional "seed": a non-negative integer.
std::optional<unsigned long long> Seed(const Json& summary, const std::string& file) {
  if (!Has(summary, "seed")) return std::nullopt;
  FLINQ_THROW_UNLESS(summary.at("seed").is_number_unsigned(),
                     file << ": seed: expected a non-negative integer");
  return summary.at("seed").get<unsigned long long>();
}

/// The optional "interrupted": true or false (false when absent).
bool Interrupted(const Json& summary, const std::string& file) {
  if (!Has(summary, "interrupted")) return false;
  FLINQ_THROW_UNLESS(summary.at("interrupted").is_boolean(),
                     file << ": interrupted: expected true or false");
  return summary.at("interrupted").get<bool>();
}

/// The optional "shard": [index, count].
std::optional<std::pair<int, int>> Shard(const Json& summary, const std::string& file) {
  if (!Has(summary, "shard")) return std::nullopt;
  const Json& shard = summary.at("shard");
  FLINQ_THROW_UNLESS(shard.is_array() && shard.size() == 2,
                     file << ": shard: expected [index, count]");
  return std::make_pair(Integer(shard[0], file + ": shard[0]"),
                        Integer(shard[1], file + ": shard[1]"));
}

/// The summary's "solvers": an object with at least one solver.
const Json& Solvers(const Json& summary, const std::string& file) {
  const Json& solvers = At(summary, "solvers", file);
  FLINQ_THROW_UNLESS(solvers.is_object() && !solvers.empty(),
                     file << ": solvers: expected an object with at least one solver");
  return solvers;
}

/// A solver's counts (SolverStats, MonteCarloSolver): samples, completed, successes.
template <class Stats>
Stats Counts(const Json& s, const std::string& name, const std::string& where) {
  Stats stats;
  stats.name = name;
  stats.samples = Has(s, "samples") ? Integer(s.at("samples"), where + ".samples") : 0;
  stats.completed = Integer(At(s, "completed", where), where + ".completed");
  stats.successes = Integer(At(s, "successes", where), where + ".successes");
  return stats;
}

SolveSummary ReadSolveSummary(const Json& solve, const std::string& where) {
  SolveSummary summary;
  summary.status = String(At(solve, "status", where), where + ".status");
  summary.iterations = Integer(At(solve, "iterations", where), where + ".iterations");
  summary.time = OptionalNumber(solve, "solve_time_s", where);
  summary.eta0 = OptionalNumber(solve, "eta0", where);
  summary.epsilon = OptionalNumber(solve, "epsilon", where);
  summary.tolerance = OptionalNumber(solve, "tolerance", where);
  summary.min_distance = OptionalNumber(solve, "min_distance_m", where);
  return summary;
}

void ReadSummary(const fs::path& dir, Game& game, std::vector<std::string>& solver_names,
                 std::set<std::string>& used_ids) {
  const fs::path path = dir / "summary.json";
  const std::string file = path.string();
  const Json summary = io::ReadJsonFile(path.string());
  game.name = String(At(summary, "game", file), file + ": game");
  game.id = SectionId(game.name, used_ids);
  game.q_star = FiniteNumber(At(summary, "q_star", file), file + ": q_star");
  FLINQ_THROW_UNLESS(game.q_star > 0.0, file << ": q_star: must be positive");
  if (Has(summary, "samples")) game.samples = Integer(summary.at("samples"), file + ": samples");
  game.seed = Seed(summary, file);
  if (Has(summary, "metric")) game.metric = String(summary.at("metric"), file + ": metric");
  game.title = game.name;
  if (Has(summary, "protocol")) {
    const std::string protocol = String(summary.at("protocol"), file + ": protocol");
    game.title += protocol == "paper" ? ", the paper's protocol" : ", " + protocol + " test";
  }
  game.interrupted = Interrupted(summary, file);
  game.shard = Shard(summary, file);
  for (const char* key : {"eta0_range", "epsilon_range"}) {
    if (!Has(summary, key)) {
      game.data[key] = nullptr;
      continue;
    }
    const Json& range = summary.at(key);
    const std::string where = file + ": " + key;
    FLINQ_THROW_UNLESS(range.is_array() && range.size() == 2, where << ": expected [lo, hi]");
    game.data[key] = {FiniteNumber(range[0], where + "[0]"), FiniteNumber(range[1], where + "[1]")};
  }
  const Json& solvers = Solvers(summary, file);
  solver_names = SolverOrder(solvers);
  for (const std::string& name : solver_names) {
    const std::string where = file + ": solvers." + name;
    const Json& s = solvers.at(name);
    SolverStats stats = Counts<SolverStats>(s, name, where);
    if (Has(s, "time_mean_s")) {
      stats.time_mean = NumberOrNull(s.at("time_mean_s"), where + ".time_mean_s");
    }
    if (Has(s, "time_std_s")) {
      stats.time_std = NumberOrNull(s.at("time_std_s"), where + ".time_std_s");
    }
    const Json& reference = At(s, "reference", where);
    stats.reference = ReadSolveSummary(reference, where + ".reference");
    game.solvers.push_back(std::move(stats));
  }
  game.data["name"] = game.name;
  game.data["id"] = game.id;
  game.data["q_star"] = game.q_star;
  game.data["metric"] = game.metric;
}

/// The runs of sweep.csv or monte_carlo.csv grouped by solver, as the page's `runs` arrays.
/// Every line's solver must be one of the summary's (`summary_file` names it in messages) and
/// each (solver, index) appear once; `Solver` (SolverStats, MonteCarloSolver) counts the
/// lines and successes that the summary's counts are checked against.
template <class Solver>
class SolverRuns {
 public:
  SolverRuns(std::vector<Solver>& solvers, std::string summary_file)
      : solvers_(solvers), summary_file_(std::move(summary_file)) {
    for (const Solver& s : solvers_) runs_[s.name] = Json::array();
  }

  /// The line's solver and index, checked.
  std::pair<std::string, int> Key(const csv::Row& line) {
    const std::string solver = line.Field("solver");
    FLINQ_THROW_UNLESS(runs_.count(solver), line.where()
                                                << ": solver \"" << solver << "\" is not in "
                                                << summary_file_ << "'s solvers");
    const int index = line.Int("index");
    FLINQ_THROW_UNLESS(seen_.insert({solver, index}).second,
                       line.where() << ": run " << solver << " " << index << " appears twice");
    return {solver, index};
  }

  void Add(const std::string& solver, bool success, Json run) {
    runs_[solver].push_back(std::move(run));
    for (Solver& s : solvers_) {
      if (s.name != solver) continue;
      ++s.csv_rows;
      if (success) ++s.csv_successes;
    }
  }

  /// The runs, once each solver's lines agree with the summary: the table shows the summary
  /// and the plots show the CSV file, so they must tell the same story.
  std::map<std::string, Json> Checked(const std::string& csv_file) {
    for (const Solver& s : solvers_) {
      FLINQ_THROW_UNLESS(s.csv_rows == s.completed && s.csv_successes == s.successes,
                         csv_file << ": has " << s.csv_rows << " " << s.name << " runs with "
                                  << s.csv_successes << " successes, but " << summary_file_
                                  << " says " << s.completed << " completed with " << s.successes
                                  << " successes");
    }
    return std::move(runs_);
  }

 private:
  std::vector<Solver>& solvers_;
  std::string summary_file_;
  std::map<std::string, Json> runs_;
  std::set<std::pair<std::string, int>> seen_;
};

/// A summary's statistic of a solver's successful solve times (`key`; absent: not checked)
/// against `from_csv`, the same statistic of its CSV lines' `times`. The CSV files keep 10 or
/// more significant digits and hand-written summaries 6, so they must agree to 1e-5 of the
/// longest time: a summary of another run, or an edited one, differs by far more.
void CheckStatistic(const std::optional<double>& value, double from_csv,
                    const std::vector<double>& times, const std::string& solver, const char* key,
                    const std::string& summary_file, const std::string& csv_file) {
  if (!value) return;
  const std::string where = summary_file + ": solvers." + solver + "." + key;
  FLINQ_THROW_UNLESS(!times.empty(), where << ": " << *value << ", but " << csv_file
                                           << " has no successful " << solver << " runs");
  double longest = 0.0;
  for (double t : times) longest = std::max(longest, std::abs(t));
  FLINQ_THROW_UNLESS(std::abs(*value - from_csv) <= 1e-5 * longest,
                     where << ": " << *value << ", but the successful " << solver << " runs of "
                           << csv_file << " give " << from_csv);
}

/// The summary's mean and sample sd of a solver's successful solve times against its
/// sweep.csv lines' `times`.
void CheckTimes(const SolverStats& stats, const std::vector<double>& times,
                const std::string& summary_file, const std::string& csv_file) {
  const double n = static_cast<double>(times.size());
  double mean = 0.0, squares = 0.0;
  for (double t : times) mean += t / n;
  for (double t : times) squares += (t - mean) * (t - mean);
  const double sd = times.size() > 1 ? std::sqrt(squares / (n - 1.0)) : 0.0;
  CheckStatistic(stats.time_mean, mean, times, stats.name, "time_mean_s", summary_file, csv_file);
  CheckStatistic(stats.time_std, sd, times, stats.name, "time_std_s", summary_file, csv_file);
}

/// The summary's p50, p90 and p99 against its monte_carlo.csv lines' `times`, by the
/// percentile `flinq sweep --perturb` writes them with.
void CheckPercentiles(const MonteCarloSolver& stats, const std::vector<double>& times,
                      const std::string& summary_file, const std::string& csv_file) {
  CheckStatistic(stats.p50, Percentile(times, 0.5), times, stats.name, "time_p50_s", summary_file,
                 csv_file);
  CheckStatistic(stats.p90, Percentile(times, 0.9), times, stats.name, "time_p90_s", summary_file,
                 csv_file);
  CheckStatistic(stats.p99, Percentile(times, 0.99), times, stats.name, "time_p99_s", summary_file,
                 csv_file);
}

/// sweep.csv rows, grouped by solver, as the page's `runs` arrays.
std::map<std::string, Json> ReadRuns(const fs::path& dir, Game& game) {
  const fs::path path = dir / "sweep.csv";
  SolverRuns<SolverStats> runs(game.solvers, "summary.json");
  std::map<std::string, std::vector<double>> success_times;
  const csv::Table table = csv::ReadTable(path.string());
  csv::ForEachRow(table, csv::SweepColumns(), [&](const csv::Row& line) {
    const auto [solver, index] = runs.Key(line);
    const double q = line.NumberOrNan("q");
    const bool success = line.Flag("success");
    if (success) success_times[solver].push_back(line.Number("solve_time_s"));
    const std::string status = line.NonEmpty("status");
    runs.Add(solver, success,
             {{"index", index},
              {"eta0", line.Number("eta0")},
              {"epsilon", line.Number("epsilon")},
              {"status", status},
              {"iterations", line.Int("iterations")},
              {"time", line.Number("solve_time_s")},
              {"q", OrNull(q)},
              {"success", success}});
  });
  std::map<std::string, Json> checked = runs.Checked(path.string());
  for (const SolverStats& stats : game.solvers) {
    CheckTimes(stats, success_times[stats.name], (dir / "summary.json").string(), path.string());
  }
  return checked;
}

/// The reference solve, a result file of `flinq solve -o`: its positions and log.
Json ReadReference(const fs::path& dir, const SolverStats& stats, const Game& game) {
  const std::string file = (dir / ("reference_" + stats.name + ".json")).string();
  const ResultFile reference =
      ReadResult(file, static_cast<int>(game.players.size()), "scene.json");
  return {{"status", stats.reference.status},
          {"iterations", stats.reference.iterations},
          {"paths", reference.data.at("positions")},
          {"log", reference.data.at("log")}};
}

/// The optional trajectories_<solver>.json: {"stride", "runs": [{"index", "positions"}]}, or
/// null when the file is absent (the page then shows the references only).
Json ReadTrajectories(const fs::path& dir, const std::string& solver, const Game& game) {
  const fs::path path = dir / ("trajectories_" + solver + ".json");
  std::error_code error;
  if (!fs::exists(path, error)) return nullptr;
  const std::string file = path.string();
  const Json all = io::ReadJsonFile(path.string());
  const int stride = Integer(At(all, "stride", file), file + ": stride");
  FLINQ_THROW_UNLESS(stride >= 1, file << ": stride: must be at least 1");
  const Json& runs = At(all, "runs", file);
  FLINQ_THROW_UNLESS(runs.is_array(), file << ": runs: expected an array");
  Json out = Json::array();
  for (std::size_t r = 0; r < runs.size(); ++r) {
    const std::string where = file + ": runs[" + std::to_string(r) + "]";
    const int index = Integer(At(runs[r], "index", where), where + ".index");
    const Json& steps = At(runs[r], "positions", where);
    FLINQ_THROW_UNLESS(steps.is_array(), where << ".positions: expected an array of steps");
    Json positions = Json::array();
    for (std::size_t k = 0; k < steps.size(); ++k) {
      const std::string step_where = where + ".positions[" + std::to_string(k) + "]";
      FLINQ_THROW_UNLESS(steps[k].is_array() && steps[k].size() == game.players.size(),
                         step_where << ": expected one [x, y] for each of the "
                                    << game.players.size() << " players");
      Json step = Json::array();
      for (std::size_t i = 0; i < steps[k].size(); ++i) {
        step.push_back(Point(steps[k][i], step_where + "[" + std::to_string(i) + "]"));
      }
      positions.push_back(std::move(step));
    }
    Json run = {{"index", index}, {"positions", std::move(positions)}};
    // A run's convergence, when the sweep stored its log.
    if (Has(runs[r], "log")) {
      run["log"] = IterationLog(runs[r], static_cast<int>(game.players.size()), where);
    }
    out.push_back(std::move(run));
  }
  return {{"stride", stride}, {"runs", std::move(out)}};
}

/// monte_carlo.json and monte_carlo.csv: the table's numbers and the histograms' runs.
void ReadMonteCarlo(const fs::path& dir, Game& game, std::set<std::string>& used_ids) {
  const fs::path path = dir / "monte_carlo.json";
  const std::string file = path.string();
  const Json summary = io::ReadJsonFile(path.string());
  const std::string name = String(At(summary, "game", file), file + ": game");
  if (game.name.empty()) {
    game.name = name;
    game.id = SectionId(name, used_ids);
  }
  FLINQ_THROW_UNLESS(name == game.name, file << ": game: \"" << name
                                             << "\", but summary.json is of \"" << game.name
                                             << "\"");
  MonteCarloInfo info;
  info.samples = Integer(At(summary, "samples", file), file + ": samples");
  info.seed = Seed(summary, file);
  info.sigma = FiniteNumber(At(summary, "sigma", file), file + ": sigma");
  const Json& spread = At(summary, "spread", file);
  const std::string spread_where = file + ": spread";
  info.position_m =
      FiniteNumber(At(spread, "position_m", spread_where), spread_where + ".position_m");
  info.heading_rad =
      FiniteNumber(At(spread, "heading_rad", spread_where), spread_where + ".heading_rad");
  info.speed_mps = FiniteNumber(At(spread, "speed_mps", spread_where), spread_where + ".speed_mps");
  if (Has(spread, "speed_floor_mps")) {
    const Json& floors = spread.at("speed_floor_mps");
    FLINQ_THROW_UNLESS(floors.is_array(), spread_where << ".speed_floor_mps: expected an array");
    for (std::size_t i = 0; i < floors.size(); ++i) {
      info.speed_floors.push_back(
          FiniteNumber(floors[i], spread_where + ".speed_floor_mps[" + std::to_string(i) + "]"));
    }
  }
  info.interrupted = Interrupted(summary, file);
  info.shard = Shard(summary, file);
  const Json& solvers = Solvers(summary, file);
  for (const std::string& solver : SolverOrder(solvers)) {
    const std::string where = file + ": solvers." + solver;
    const Json& s = solvers.at(solver);
    MonteCarloSolver stats = Counts<MonteCarloSolver>(s, solver, where);
    stats.p50 = NumberOrNull(At(s, "time_p50_s", where), where + ".time_p50_s");
    stats.p90 = NumberOrNull(At(s, "time_p90_s", where), where + ".time_p90_s");
    stats.p99 = NumberOrNull(At(s, "time_p99_s", where), where + ".time_p99_s");
    if (Has(s, "statuses")) {
      const Json& statuses = s.at("statuses");
      FLINQ_THROW_UNLESS(statuses.is_object(), where << ".statuses: expected an object");
      for (const auto& [status, count] : statuses.items()) {
        stats.statuses[status] = Integer(count, where + ".statuses." + status);
      }
    }
    if (Has(s, "nominal")) stats.nominal = ReadSolveSummary(s.at("nominal"), where + ".nominal");
    info.solvers.push_back(std::move(stats));
  }

  const fs::path csv_path = dir / "monte_carlo.csv";
  SolverRuns<MonteCarloSolver> runs(info.solvers, "monte_carlo.json");
  std::map<std::string, std::vector<double>> success_times;
  const csv::Table table = csv::ReadTable(csv_path.string());
  csv::ForEachRow(
      table, csv::MonteCarloColumns(static_cast<int>(game.players.size())),
      [&](const csv::Row& line) {
        const auto [solver, index] = runs.Key(line);
        const double time = line.Number("solve_time_s");
        FLINQ_THROW_UNLESS(time >= 0.0, line.where() << ": solve_time_s: expected a "
                                                        "non-negative number, got \""
                                                     << line.Field("solve_time_s") << "\"");
        const bool success = line.Flag("success");
        if (success) success_times[solver].push_back(time);
        const std::string status = line.NonEmpty("status");
        runs.Add(solver, success,
                 {{"index", index}, {"status", status}, {"time", time}, {"success", success}});
      });
  std::map<std::string, Json> runs_by_solver = runs.Checked(csv_path.string());
  for (const MonteCarloSolver& s : info.solvers) {
    CheckPercentiles(s, success_times[s.name], file, csv_path.string());
  }
  Json solver_data = Json::array();
  for (const MonteCarloSolver& s : info.solvers) {
    solver_data.push_back({{"name", s.name},
                           {"p50", OrNull(s.p50)},
                           {"p90", OrNull(s.p90)},
                           {"p99", OrNull(s.p99)},
                           {"runs", std::move(runs_by_solver[s.name])}});
  }
  game.data["monte_carlo"] = {{"solvers", std::move(solver_data)}};
  game.monte_carlo = std::move(info);
}

/// Only the paper's own games get its numbers.
void FindPaper(Game& game) {
  std::vector<std::string> players;
  for (const PlayerInfo& p : game.players) players.push_back(p.name);
  game.paper = FindPaperGame(game.name, game.dt, game.horizon, players);
}

}  // namespace

Game ReadGame(const std::string& directory, std::set<std::string>& used_ids) {
  const fs::path dir(directory);
  Game game;
  game.directory = directory;
  std::error_code error;
  game.has_pairs = fs::exists(dir / "summary.json", error);
  const bool has_monte_carlo = fs::exists(dir / "monte_carlo.json", error);
  FLINQ_THROW_UNLESS(game.has_pairs || has_monte_carlo,
                     (dir / "summary.json").string()
                         << ": no such file, and no monte_carlo.json either (expected in a sweep "
                            "directory written by `flinq sweep`, see docs/sweep_format.md)");
  if (!game.has_pairs) {
    ReadScene(dir, game);  // first: the Monte Carlo columns depend on the players
    ReadMonteCarlo(dir, game, used_ids);
    game.title = game.name;
    FindPaper(game);
    game.data["name"] = game.name;
    game.data["id"] = game.id;
    return game;
  }
  std::vector<std::string> solver_names;
  ReadSummary(dir, game, solver_names, used_ids);
  ReadScene(dir, game);
  FindPaper(game);
  if (has_monte_carlo) ReadMonteCarlo(dir, game, used_ids);
  std::map<std::string, Json> runs = ReadRuns(dir, game);
  Json solvers = Json::array();
  for (const SolverStats& stats : game.solvers) {
    solvers.push_back({{"name", stats.name},
                       {"reference", ReadReference(dir, stats, game)},
                       {"runs", std::move(runs[stats.name])},
                       {"trajectories", ReadTrajectories(dir, stats.name, game)}});
  }
  game.data["solvers"] = std::move(solvers);
  return game;
}

}  // namespace flinq::report_detail
