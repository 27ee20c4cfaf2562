// SPDX-License-Identifier: BSD-3-Clause
// Robustness over initial states: the sampled states' spread, clamps and seeds, σ = 0 as the
// nominal game, complete rows, summary percentiles recomputed from monte_carlo.csv, and shards
// that merge into the whole run.
#include "flinq/experiments/monte_carlo.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>

#include "flinq/report/html_report.hpp"
#include "support/csv_rows.hpp"

namespace flinq {
namespace {

using testing::CsvSuccessTimes;

/// Mean and sample standard deviation of column `row` of the samples' offsets.
std::pair<double, double> MeanSd(const std::vector<Vector>& states, const Vector& nominal,
                                 int row) {
  double sum = 0.0, squares = 0.0;
  for (const Vector& x : states) sum += x(row) - nominal(row);
  const double mean = sum / states.size();
  for (const Vector& x : states) squares += std::pow(x(row) - nominal(row) - mean, 2);
  return {mean, std::sqrt(squares / (states.size() - 1))};
}

TEST(SampleInitialStates, SpreadsEachPerturbedStateAsRequested) {
  const ScenarioSource game = LoadScenarioSource("overtaking");  // three Car6D
  const Vector& nominal = game.nominal.baseline->initial_state;
  const GameDims& dims = game.nominal.baseline->dims();
  const double sigma = 0.5;
  const int n = 4000;
  const auto states = SampleInitialStates(game, sigma, n, 11);
  ASSERT_EQ(states.size(), std::size_t(n));
  // Car6D: px, py, theta, phi, v, accel. Speeds 10, 2, 2 m/s, sd 0.25 m/s, against a floor of
  // 0.02 m/s: the clamp never acts, so every perturbed state is normal with the requested sd.
  const std::vector<std::pair<int, double>> perturbed = {{0, PerturbationScale::kPositionM},
                                                         {1, PerturbationScale::kPositionM},
                                                         {2, PerturbationScale::kHeadingRad},
                                                         {4, PerturbationScale::kSpeedMps}};
  for (int i = 0; i < dims.num_players(); ++i) {
    const int offset = dims.state_offset(i);
    for (const auto& [index, scale] : perturbed) {
      const auto [mean, sd] = MeanSd(states, nominal, offset + index);
      const double want = sigma * scale;
      // The sd of a sample mean is want/√n, of a sample sd about want/√(2n).
      EXPECT_LT(std::abs(mean), 4.0 * want / std::sqrt(n)) << "player " << i << " state " << index;
      EXPECT_NEAR(sd, want, 4.0 * want / std::sqrt(2.0 * n))
          << "player " << i << " state " << index;
    }
    for (const int kept : {3, 5}) {  // φ and a are not perturbed
      for (const Vector& x : states) EXPECT_EQ(x(offset + kept), nominal(offset + kept));
    }
  }
  // Independent draws: the players' x offsets are uncorrelated.
  double cross = 0.0;
  for (const Vector& x : states) {
    cross += (x(0) - nominal(0)) * (x(dims.state_offset(1)) - nominal(dims.state_offset(1)));
  }
  EXPECT_LT(std::abs(cross / n) / std::pow(sigma, 2), 4.0 / std::sqrt(n));
}

TEST(SampleInitialStates, ClampsSpeedsAtTwiceTheMinSpeed) {
  const ScenarioSource game = LoadScenarioSource("intersection");  // min_speed 0.5 m/s
  const std::vector<double> floors = SpeedFloors(game);
  ASSERT_EQ(floors.size(), 3u);
  for (double floor : floors) EXPECT_DOUBLE_EQ(floor, 1.0);
  const GameDims& dims = game.nominal.baseline->dims();
  const int pedestrian_v = dims.state_offset(2) + 3;  // Unicycle4D: px, py, theta, v
  ASSERT_DOUBLE_EQ(game.nominal.baseline->initial_state(pedestrian_v), 1.25);
  int clamped = 0;
  for (const Vector& x : SampleInitialStates(game, 4.0, 500, 3)) {
    EXPECT_GE(x(dims.state_offset(0) + 4), 1.0);
    EXPECT_GE(x(dims.state_offset(1) + 4), 1.0);
    EXPECT_GE(x(pedestrian_v), 1.0);
    clamped += x(pedestrian_v) == 1.0;
  }
  // σ_v = 2 m/s around 1.25 m/s: about 45 % of the pedestrian's speeds are clamped.
  EXPECT_GT(clamped, 150);
  EXPECT_LT(clamped, 300);
  // Every sample is a valid game for both solvers.
  for (const Vector& x : SampleInitialStates(game, 4.0, 20, 3)) {
    const Scenario perturbed = WithInitialState(game, x);
    EXPECT_TRUE(perturbed.flat_unavailable.empty()) << perturbed.flat_unavailable;
  }
}

TEST(SampleInitialStates, AreReproducibleBySeed) {
  const ScenarioSource game = LoadScenarioSource("two_unicycles");
  const auto a = SampleInitialStates(game, 1.0, 50, 5);
  const auto b = SampleInitialStates(game, 1.0, 50, 5);
  const auto c = SampleInitialStates(game, 1.0, 50, 6);
  ASSERT_EQ(a.size(), 50u);
  int differ = 0;
  for (std::size_t n = 0; n < a.size(); ++n) {
    EXPECT_EQ(a[n], b[n]);
    differ += a[n] != c[n];
  }
  EXPECT_EQ(differ, 50);
  // A longer run starts with the same samples.
  const auto longer = SampleInitialStates(game, 1.0, 80, 5);
  for (std::size_t n = 0; n < a.size(); ++n) EXPECT_EQ(a[n], longer[n]);
  EXPECT_THROW(SampleInitialStates(game, -1.0, 5, 0), InvalidArgument);
}

TEST(WithInitialState, SetsExactlyTheGivenState) {
  const ScenarioSource game = LoadScenarioSource("roundabout");
  const Vector x0 = SampleInitialStates(game, 1.5, 1, 9).front();
  const Scenario perturbed = WithInitialState(game, x0);
  EXPECT_EQ(perturbed.baseline->initial_state, x0);
  EXPECT_NE(x0, game.nominal.baseline->initial_state);
  EXPECT_THROW(WithInitialState(game, Vector::Zero(3)), InvalidArgument);
}

TEST(MonteCarlo, SigmaZeroReproducesTheNominalSolveExactly) {
  const ScenarioSource game = LoadScenarioSource("roundabout");
  const Vector x0 = SampleInitialStates(game, 0.0, 1, 4).front();
  EXPECT_EQ(x0, game.nominal.baseline->initial_state);
  const Scenario same = WithInitialState(game, x0);
  for (SolverKind kind : {SolverKind::kBaseline, SolverKind::kFlat}) {
    const SolveOutcome nominal =
        SolveScenario(game.nominal, kind, ResolveOptions(game.nominal, kind, {}));
    const SolveOutcome sample = SolveScenario(same, kind, ResolveOptions(same, kind, {}));
    EXPECT_EQ(sample.results.status, nominal.results.status) << ToString(kind);
    EXPECT_EQ(sample.results.iterations, nominal.results.iterations) << ToString(kind);
    EXPECT_EQ(sample.nonlinear.states, nominal.nonlinear.states) << ToString(kind);
    EXPECT_EQ(sample.results.player_costs, nominal.results.player_costs) << ToString(kind);
  }
}

MonteCarloOptions SmallRun() {
  MonteCarloOptions options;
  options.sigma = 0.5;
  options.samples = 6;
  options.jobs = 2;
  return options;
}

TEST(MonteCarlo, IsDeterministicForASeedWithCompleteRows) {
  const ScenarioSource game = LoadScenarioSource("two_unicycles");
  const MonteCarloOptions options = SmallRun();
  const MonteCarloResult a = RunMonteCarlo(game, options, nullptr, nullptr);
  const MonteCarloResult b = RunMonteCarlo(game, options, nullptr, nullptr);
  ASSERT_EQ(a.rows.size(), 12u);  // 6 samples × 2 solvers
  ASSERT_EQ(b.rows.size(), 12u);
  EXPECT_FALSE(a.interrupted);
  const auto states = SampleInitialStates(game, options.sigma, options.samples, options.seed);
  const Vector& nominal = game.nominal.baseline->initial_state;
  for (std::size_t r = 0; r < a.rows.size(); ++r) {
    const MonteCarloRow& row = a.rows[r];
    EXPECT_EQ(row.index, int(r / 2));
    EXPECT_EQ(row.solver, r % 2 ? SolverKind::kFlat : SolverKind::kBaseline);
    EXPECT_EQ(row.status, b.rows[r].status);
    EXPECT_EQ(row.iterations, b.rows[r].iterations);
    EXPECT_EQ(row.costs, b.rows[r].costs);
    EXPECT_TRUE(row.initial_offset.isApprox(states[row.index] - nominal, 1e-15));
    EXPECT_GT(row.initial_offset.norm(), 0.0);
    EXPECT_EQ(row.success, row.status == SolveStatus::kConverged && row.costs.allFinite());
    EXPECT_GT(row.minimum_distance, 0.0);
  }
  // The rows' costs are the (x, u) game's: for the baseline, the solver's own.
  ASSERT_EQ(a.nominal.size(), 2u);
  const SolveOutcome baseline = SolveScenario(
      game.nominal, SolverKind::kBaseline, ResolveOptions(game.nominal, SolverKind::kBaseline, {}));
  EXPECT_EQ(a.nominal[0].index, -1);
  EXPECT_EQ(a.nominal[0].initial_offset.norm(), 0.0);
  EXPECT_TRUE(a.nominal[0].costs.isApprox(baseline.results.player_costs, 1e-12));
  EXPECT_EQ(a.nominal[0].iterations, baseline.results.iterations);
  const MonteCarloStatistics stats = Statistics(a, SolverKind::kFlat);
  EXPECT_EQ(stats.completed, 6);
  int successes = 0;
  for (const MonteCarloRow& row : a.rows)
    successes += row.solver == SolverKind::kFlat && row.success;
  EXPECT_EQ(stats.successes, successes);
}

// The study solves one game from every start with reused solvers; its rows are those of each
// sample's scenario parsed anew with the start written into the file and solved by a fresh
// solver (how the study worked before). The roundabout's route progress terms start at the
// start's projection, so a solver that kept the nominal start would give other costs.
TEST(MonteCarlo, RowsAreThoseOfEachSamplesOwnScenario) {
  const ScenarioSource game = LoadScenarioSource("roundabout");
  MonteCarloOptions options = SmallRun();
  options.sigma = 1.0;
  options.samples = 3;
  const MonteCarloResult result = RunMonteCarlo(game, options, nullptr, nullptr);
  ASSERT_EQ(result.rows.size(), 6u);
  const auto states = SampleInitialStates(game, options.sigma, options.samples, options.seed);
  for (const MonteCarloRow& row : result.rows) {
    const Scenario own = WithInitialState(game, states[row.index]);
    const SolveOutcome outcome = SolveScenario(own, row.solver, ResolveOptions(own, row.solver, {}));
    const std::string which = std::string(ToString(row.solver)) + " " + std::to_string(row.index);
    EXPECT_EQ(row.status, outcome.results.status) << which;
    EXPECT_EQ(row.iterations, outcome.results.iterations) << which;
    EXPECT_EQ(row.costs, outcome.game_costs) << which;
    EXPECT_EQ(row.minimum_distance, outcome.minimum_distance) << which;
  }
}

TEST(MonteCarlo, SigmaZeroRowsEqualTheNominalSolve) {
  const ScenarioSource game = LoadScenarioSource("two_unicycles");
  MonteCarloOptions options = SmallRun();
  options.sigma = 0.0;
  options.samples = 2;
  const MonteCarloResult result = RunMonteCarlo(game, options, nullptr, nullptr);
  ASSERT_EQ(result.rows.size(), 4u);
  for (const MonteCarloRow& row : result.rows) {
    const MonteCarloRow& nominal = result.nominal[row.solver == SolverKind::kBaseline ? 0 : 1];
    EXPECT_EQ(row.initial_offset.norm(), 0.0);
    EXPECT_EQ(row.status, nominal.status);
    EXPECT_EQ(row.iterations, nominal.iterations);
    EXPECT_EQ(row.costs, nominal.costs);
    EXPECT_EQ(row.minimum_distance, nominal.minimum_distance);
  }
}

nlohmann::json ReadJsonFile(const std::filesystem::path& path) {
  std::ifstream file(path);
  return nlohmann::json::parse(file);
}

/// Each solver's p50, p90 and p99 in DIR/monte_carlo.json equal those of its successful rows
/// in DIR/monte_carlo.csv, which keeps every digit.
void ExpectPercentilesOfTheCsvRows(const std::filesystem::path& dir) {
  const nlohmann::json summary = ReadJsonFile(dir / "monte_carlo.json");
  for (const auto& [solver, stats] : summary.at("solvers").items()) {
    const std::vector<double> times = CsvSuccessTimes((dir / "monte_carlo.csv").string(), solver);
    EXPECT_EQ(stats.at("successes").get<std::size_t>(), times.size()) << solver;
    if (times.empty()) continue;
    EXPECT_EQ(stats.at("time_p50_s").get<double>(), Percentile(times, 0.5)) << solver;
    EXPECT_EQ(stats.at("time_p90_s").get<double>(), Percentile(times, 0.9)) << solver;
    EXPECT_EQ(stats.at("time_p99_s").get<double>(), Percentile(times, 0.99)) << solver;
  }
}

TEST(MonteCarlo, SummaryPercentilesAreThoseOfTheCsvRows) {
  // Baseline successes 0.4, 0.1, 0.3, 0.2 s (and a slow failure): p50 0.25, p90 0.37, p99
  // 0.397. Flat successes 0.01·(11 − n), n = 0 … 10: h = 10p, so p50 0.06, p90 0.10 and
  // p99 = 0.10 + 0.9·0.01 = 0.109.
  const ScenarioSource game = LoadScenarioSource("two_unicycles");
  const int nx = game.nominal.baseline->dims().nx();
  MonteCarloOptions options = SmallRun();
  options.samples = 11;
  const auto row = [&](SolverKind solver, int index, double time, bool success) {
    MonteCarloRow r;
    r.solver = solver;
    r.index = index;
    r.initial_offset = Vector::Constant(nx, 0.01 * index);
    r.status = success ? SolveStatus::kConverged : SolveStatus::kMaxIterations;
    r.iterations = 10;
    r.solve_time_s = time;
    r.costs = Vector::Constant(2, success ? 1.0 : std::nan(""));
    r.minimum_distance = 2.0;
    r.success = success;
    return r;
  };
  MonteCarloResult result;
  result.nominal = {row(SolverKind::kBaseline, -1, 0.2, true),
                    row(SolverKind::kFlat, -1, 0.05, true)};
  const std::vector<double> baseline = {0.4, 0.1, 0.3, 0.2, 9.0};
  for (int n = 0; n < options.samples; ++n) {
    if (n < 5) result.rows.push_back(row(SolverKind::kBaseline, n, baseline[n], n < 4));
    result.rows.push_back(row(SolverKind::kFlat, n, 0.01 * (11 - n), true));
  }
  const auto dir = std::filesystem::temp_directory_path() / "flinq_monte_carlo_percentiles";
  std::filesystem::remove_all(dir);
  WriteMonteCarlo(dir.string(), game, options, result);
  const nlohmann::json summary = ReadJsonFile(dir / "monte_carlo.json");
  const nlohmann::json& base = summary["solvers"]["baseline"];
  const nlohmann::json& flat = summary["solvers"]["flat"];
  EXPECT_NEAR(base.at("time_p50_s").get<double>(), 0.25, 1e-15);
  EXPECT_NEAR(base.at("time_p90_s").get<double>(), 0.37, 1e-15);
  EXPECT_NEAR(base.at("time_p99_s").get<double>(), 0.397, 1e-15);
  EXPECT_NEAR(flat.at("time_p50_s").get<double>(), 0.06, 1e-15);
  EXPECT_NEAR(flat.at("time_p90_s").get<double>(), 0.10, 1e-15);
  EXPECT_NEAR(flat.at("time_p99_s").get<double>(), 0.109, 1e-15);
  ExpectPercentilesOfTheCsvRows(dir);
  EXPECT_NO_THROW(RenderHtmlReport({dir.string()}));
  std::filesystem::remove_all(dir);
}

std::vector<std::string> ReadLinesWithoutTimes(const std::filesystem::path& path) {
  std::ifstream file(path);
  std::vector<std::string> lines;
  std::string header;
  std::getline(file, header);
  std::vector<std::string> columns;
  std::stringstream header_stream(header);
  for (std::string c; std::getline(header_stream, c, ',');) columns.push_back(c);
  const auto time = std::find(columns.begin(), columns.end(), "solve_time_s") - columns.begin();
  for (std::string line; std::getline(file, line);) {
    std::vector<std::string> fields;
    std::stringstream stream(line);
    for (std::string f; std::getline(stream, f, ',');) fields.push_back(f);
    EXPECT_EQ(fields.size(), columns.size()) << line;
    fields[time] = "";  // timings differ between runs
    line.clear();
    for (const std::string& f : fields) line += f + ",";
    lines.push_back(line);
  }
  std::sort(lines.begin(), lines.end());
  lines.insert(lines.begin(), header);
  return lines;
}

TEST(MonteCarlo, ShardsMergeIntoTheWholeRun) {
  const ScenarioSource game = LoadScenarioSource("two_unicycles");
  const auto root = std::filesystem::temp_directory_path() / "flinq_monte_carlo_test";
  std::filesystem::remove_all(root);
  MonteCarloOptions options = SmallRun();
  WriteMonteCarlo((root / "whole").string(), game, options,
                  RunMonteCarlo(game, options, nullptr, nullptr));
  options.shard_count = 2;
  std::vector<std::string> shards;
  for (int i = 0; i < 2; ++i) {
    options.shard_index = i;
    shards.push_back((root / ("shard" + std::to_string(i))).string());
    WriteMonteCarlo(shards.back(), game, options, RunMonteCarlo(game, options, nullptr, nullptr));
  }
  MergeSweeps(shards, (root / "merged").string());

  const auto whole = ReadLinesWithoutTimes(root / "whole" / "monte_carlo.csv");
  EXPECT_EQ(whole.size(), 13u);
  EXPECT_EQ(whole.front(),
            "game,solver,index,dpx_0,dpy_0,dtheta_0,dv_0,dpx_1,dpy_1,dtheta_1,dv_1,status,"
            "iterations,solve_time_s,cost_0,cost_1,min_distance_m,success");
  EXPECT_EQ(whole, ReadLinesWithoutTimes(root / "merged" / "monte_carlo.csv"));

  const nlohmann::json merged = ReadJsonFile(root / "merged" / "monte_carlo.json");
  const nlohmann::json whole_summary = ReadJsonFile(root / "whole" / "monte_carlo.json");
  for (const char* dir : {"whole", "shard0", "shard1", "merged"}) {
    SCOPED_TRACE(dir);
    ExpectPercentilesOfTheCsvRows(root / dir);
    EXPECT_NO_THROW(RenderHtmlReport({(root / dir).string()}));
  }
  EXPECT_EQ(merged["shard"], nlohmann::json({0, 1}));
  EXPECT_EQ(merged["spread"]["position_m"], 0.5);
  EXPECT_EQ(merged["spread"]["heading_rad"], 0.025);
  for (const char* solver : {"baseline", "flat"}) {
    const auto& s = merged["solvers"][solver];
    EXPECT_EQ(s["completed"], 6);
    EXPECT_EQ(s["successes"], whole_summary["solvers"][solver]["successes"]);
    EXPECT_EQ(s["statuses"], whole_summary["solvers"][solver]["statuses"]);
    EXPECT_EQ(s["nominal"]["status"], "converged");
    if (s["successes"].get<int>() > 0) {
      EXPECT_LE(s["time_p50_s"].get<double>(), s["time_p90_s"].get<double>());
      EXPECT_LE(s["time_p90_s"].get<double>(), s["time_p99_s"].get<double>());
    }
  }
  EXPECT_TRUE(std::filesystem::exists(root / "merged" / "scene.json"));
  // Shards of another run are refused.
  options.seed = 1;
  WriteMonteCarlo((root / "other").string(), game, options,
                  RunMonteCarlo(game, options, nullptr, nullptr));
  EXPECT_THROW(MergeSweeps({shards[0], (root / "other").string()}, (root / "bad").string()),
               InvalidArgument);
  std::filesystem::remove_all(root);
}

TEST(MonteCarlo, StopsEarlyAndKeepsFinishedRuns) {
  const ScenarioSource game = LoadScenarioSource("two_unicycles");
  std::atomic<bool> stop{false};
  MonteCarloOptions options = SmallRun();
  options.jobs = 1;
  const MonteCarloResult result = RunMonteCarlo(
      game, options, [&](int done, int) { stop = done >= 3; }, &stop);
  EXPECT_TRUE(result.interrupted);
  EXPECT_EQ(result.rows.size(), 3u);
}

TEST(MonteCarlo, RejectsInvalidOptions) {
  for (double sigma : {-0.1, std::nan(""), std::numeric_limits<double>::infinity()}) {
    MonteCarloOptions options = SmallRun();
    options.sigma = sigma;
    EXPECT_THROW(options.Validate(), InvalidArgument) << sigma;
  }
  MonteCarloOptions options = SmallRun();
  options.samples = 0;
  EXPECT_THROW(options.Validate(), InvalidArgument);
  options = SmallRun();
  options.shard_index = 2;
  options.shard_count = 2;
  EXPECT_THROW(options.Validate(), InvalidArgument);
  options = SmallRun();
  options.sigma = 0.0;
  EXPECT_NO_THROW(options.Validate());
}

}  // namespace
}  // namespace flinq
