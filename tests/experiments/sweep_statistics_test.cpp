// SPDX-License-Identifier: BSD-3-Clause
// The sweep's statistics, docs/RESULTS.md's numbers: success counts and the mean and sample sd
// of the successful runs' solve times, on rows whose statistics are known; the same numbers in
// summary.json and after a merge; and the report's refusal of a summary its rows contradict.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "flinq/experiments/sweep.hpp"
#include "flinq/report/html_report.hpp"
#include "flinq/scenarios/bundled.hpp"
#include "support/csv_rows.hpp"
#include "support/expect_invalid.hpp"

namespace flinq {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;
using testing::CsvSuccessTimes;

struct Sample {
  SolverKind solver;
  double time;
  bool success;
};

/// Rows of the runs in order, indices counted per solver; a run fails by its status.
SweepResult Rows(const std::vector<Sample>& runs) {
  SweepResult result;
  int next[2] = {0, 0};
  for (const Sample& run : runs) {
    SweepRow row;
    row.solver = run.solver;
    row.index = next[static_cast<int>(run.solver)]++;
    row.eta0 = 0.5;
    row.epsilon = 5.0;
    row.status = run.success ? SolveStatus::kConverged : SolveStatus::kMaxIterations;
    row.iterations = 10;
    row.solve_time_s = run.time;
    row.q = 0.25;
    row.success = run.success;
    result.rows.push_back(row);
  }
  return result;
}

/// The mean and sample sd by their definitions, in long double: the oracle.
std::pair<double, double> MeanSd(const std::vector<double>& times) {
  long double sum = 0.0L;
  for (double t : times) sum += t;
  const long double mean = sum / times.size();
  long double squares = 0.0L;
  for (double t : times) squares += (t - mean) * (t - mean);
  return {static_cast<double>(mean),
          static_cast<double>(std::sqrt(squares / (times.size() - 1)))};
}

constexpr SolverKind kBase = SolverKind::kBaseline;
constexpr SolverKind kFlat = SolverKind::kFlat;

TEST(SweepStatistics, MeanAndSampleSdOfTheSuccessfulRunsOnly) {
  // Baseline successes 1, 2, 3, 4 s: mean 2.5, Σ(t − 2.5)² = 5, sd √(5/3) (n − 1, as MATLAB).
  // The failures (slow and fast) and the other solver's runs must not count.
  const SweepResult result = Rows({{kBase, 1.0, true},
                                   {kFlat, 0.125, true},
                                   {kBase, 1000.0, false},
                                   {kBase, 2.0, true},
                                   {kFlat, 0.375, true},
                                   {kBase, 3.0, true},
                                   {kBase, 1e-3, false},
                                   {kFlat, 9.0, false},
                                   {kBase, 4.0, true}});
  const SuccessStatistics base = Statistics(result, kBase);
  EXPECT_EQ(base.completed, 6);
  EXPECT_EQ(base.successes, 4);
  EXPECT_DOUBLE_EQ(base.time_mean_s, 2.5);
  EXPECT_DOUBLE_EQ(base.time_std_s, std::sqrt(5.0 / 3.0));
  // Flat: 0.125 and 0.375, mean 0.25, sd √(2·0.125²) = 0.125·√2.
  const SuccessStatistics flat = Statistics(result, kFlat);
  EXPECT_EQ(flat.completed, 3);
  EXPECT_EQ(flat.successes, 2);
  EXPECT_DOUBLE_EQ(flat.time_mean_s, 0.25);
  EXPECT_DOUBLE_EQ(flat.time_std_s, 0.125 * std::sqrt(2.0));
}

TEST(SweepStatistics, OneSuccessHasNoSpreadAndNoneHasNoTimes) {
  const SweepResult result = Rows({{kBase, 0.7, true}, {kFlat, 0.2, false}, {kBase, 5.0, false}});
  const SuccessStatistics base = Statistics(result, kBase);
  EXPECT_EQ(base.successes, 1);
  EXPECT_DOUBLE_EQ(base.time_mean_s, 0.7);
  EXPECT_EQ(base.time_std_s, 0.0);
  const SuccessStatistics flat = Statistics(result, kFlat);
  EXPECT_EQ(flat.completed, 1);
  EXPECT_EQ(flat.successes, 0);
  EXPECT_TRUE(std::isnan(flat.time_mean_s));
  EXPECT_TRUE(std::isnan(flat.time_std_s));
}

TEST(SweepStatistics, CloseTimesKeepTheirDigits) {
  // 2.5 s + 0.1 ms·i, i = 0 … 4: sd = 0.1 ms · sd(0 … 4) = 1e-4·√2.5. Σt² − n·mean² loses
  // seven of its digits to cancellation.
  std::vector<Sample> runs;
  std::vector<double> times;
  for (int i = 0; i < 5; ++i) {
    times.push_back(2.5 + 1e-4 * i);
    runs.push_back({kBase, times.back(), true});
  }
  const SuccessStatistics stats = Statistics(Rows(runs), kBase);
  const auto [mean, sd] = MeanSd(times);
  EXPECT_NEAR(stats.time_mean_s, mean, 1e-15 * mean);
  EXPECT_NEAR(stats.time_std_s, sd, 1e-10 * sd);
  EXPECT_NEAR(sd, 1e-4 * std::sqrt(2.5), 1e-10 * sd);  // the oracle agrees with the closed form
  // Identical times have no spread at all.
  const SuccessStatistics same =
      Statistics(Rows({{kBase, 0.3, true}, {kBase, 0.3, true}, {kBase, 0.3, true}}), kBase);
  EXPECT_EQ(same.time_std_s, 0.0);
}

// ---- the files: summary.json, sweep.csv, merge and the report

/// A scratch directory removed afterwards.
class Scratch {
 public:
  Scratch() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    root_ = fs::temp_directory_path() / ("flinq_sweep_statistics_" + std::string(info->name()));
    fs::remove_all(root_);
    fs::create_directories(root_);
  }
  ~Scratch() {
    std::error_code error;
    fs::remove_all(root_, error);
  }
  std::string operator/(const std::string& name) const { return (root_ / name).string(); }

 private:
  fs::path root_;
};

Json ReadJsonFile(const std::string& path) {
  std::ifstream file(path);
  return Json::parse(file);
}

void WriteJsonFile(const std::string& path, const Json& json) {
  std::ofstream(path) << json.dump(2) << "\n";
}

/// A sweep of two_unicycles with the given rows and real references (the report reads them).
class SweepFiles : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    scenario_ = new Scenario(LoadScenario("two_unicycles"));
    for (SolverKind kind : {kBase, kFlat}) {
      references_.push_back(
          SolveScenario(*scenario_, kind, ResolveOptions(*scenario_, kind, OptionOverrides{})));
    }
  }
  static void TearDownTestSuite() {
    delete scenario_;
    references_.clear();
  }

  void Write(const std::string& directory, const std::vector<Sample>& runs,
             const SweepOptions& options) const {
    SweepResult result = Rows(runs);
    result.references = references_;
    WriteSweep(directory, *scenario_, options, result);
  }

  static SweepOptions Options(int samples) {
    SweepOptions options;
    options.samples = samples;
    return options;
  }

  // Baseline: successes 0.25, 1.5, 0.75 (failures 7, 0.01); flat: successes 0.1, 0.2, 0.45, 0.3
  // and a failure of 3.
  const std::vector<Sample> runs_ = {{kBase, 0.25, true}, {kBase, 7.0, false}, {kBase, 1.5, true},
                                  {kBase, 0.01, false}, {kBase, 0.75, true}, {kFlat, 0.1, true},
                                  {kFlat, 0.2, true},   {kFlat, 3.0, false}, {kFlat, 0.45, true},
                                  {kFlat, 0.3, true}};
  const std::vector<double> base_times_ = {0.25, 1.5, 0.75};
  const std::vector<double> flat_times_ = {0.1, 0.2, 0.45, 0.3};
  Scratch scratch_;

  static Scenario* scenario_;
  static std::vector<SolveOutcome> references_;
};
Scenario* SweepFiles::scenario_ = nullptr;
std::vector<SolveOutcome> SweepFiles::references_;

void ExpectSolverSummary(const Json& solver, int completed, const std::vector<double>& times) {
  const auto [mean, sd] = MeanSd(times);
  const int successes = static_cast<int>(times.size());
  EXPECT_EQ(solver.at("completed").get<int>(), completed);
  EXPECT_EQ(solver.at("successes").get<int>(), successes);
  EXPECT_DOUBLE_EQ(solver.at("success_rate").get<double>(),
                   static_cast<double>(successes) / completed);
  EXPECT_NEAR(solver.at("time_mean_s").get<double>(), mean, 1e-14 * mean);
  EXPECT_NEAR(solver.at("time_std_s").get<double>(), sd, 1e-14 * sd);
}

TEST_F(SweepFiles, SummaryHoldsTheStatisticsOfItsRows) {
  const std::string dir = scratch_ / "sweep";
  Write(dir, runs_, Options(5));
  const Json summary = ReadJsonFile(dir + "/summary.json");
  EXPECT_EQ(summary.at("solvers").at("baseline").at("samples").get<int>(), 5);
  ExpectSolverSummary(summary.at("solvers").at("baseline"), 5, base_times_);
  ExpectSolverSummary(summary.at("solvers").at("flat"), 5, flat_times_);
  // sweep.csv carries the same runs.
  EXPECT_EQ(CsvSuccessTimes(dir + "/sweep.csv", "baseline"), base_times_);
  EXPECT_EQ(CsvSuccessTimes(dir + "/sweep.csv", "flat"), flat_times_);
  EXPECT_NO_THROW(RenderHtmlReport({dir}));
}

TEST_F(SweepFiles, MergeRecomputesTheStatisticsFromTheShardsRows) {
  SweepOptions options = Options(5);
  options.shard_count = 2;
  // Rows.index counts per solver, so shard s keeps the runs with index ≡ s (mod 2).
  std::vector<Sample> shard_runs[2];
  int next[2] = {0, 0};
  for (const Sample& run : runs_) shard_runs[next[static_cast<int>(run.solver)]++ % 2].push_back(run);
  std::vector<std::string> shards;
  for (int s = 0; s < 2; ++s) {
    options.shard_index = s;
    shards.push_back(scratch_ / ("shard" + std::to_string(s)));
    SweepResult result = Rows(shard_runs[s]);
    for (SweepRow& row : result.rows) row.index = 2 * row.index + s;
    result.references = references_;
    WriteSweep(shards.back(), *scenario_, options, result);
  }
  // A shard alone holds only its own runs' statistics …
  const Json shard0 = ReadJsonFile(shards[0] + "/summary.json");
  ExpectSolverSummary(shard0.at("solvers").at("flat"), 3, {0.1, 0.3});
  // … and the merge those of all runs, read back from the shards' sweep.csv.
  const std::string merged = scratch_ / "merged";
  MergeSweeps(shards, merged);
  const Json summary = ReadJsonFile(merged + "/summary.json");
  ExpectSolverSummary(summary.at("solvers").at("baseline"), 5, base_times_);
  ExpectSolverSummary(summary.at("solvers").at("flat"), 5, flat_times_);
  EXPECT_NO_THROW(RenderHtmlReport({merged}));
}

TEST_F(SweepFiles, ReportRefusesASummaryItsRowsContradict) {
  const std::string dir = scratch_ / "sweep";
  Write(dir, runs_, Options(5));
  const Json original = ReadJsonFile(dir + "/summary.json");
  ASSERT_NO_THROW(RenderHtmlReport({dir}));
  struct Tamper {
    const char* solver;
    const char* key;
    Json value;
  };
  const auto [base_mean, base_sd] = MeanSd(base_times_);
  const auto [flat_mean, flat_sd] = MeanSd(flat_times_);
  const std::vector<Tamper> tampers = {
      {"baseline", "time_mean_s", base_mean * 1.001},  // 0.1 %: far above the CSV's rounding
      {"flat", "time_mean_s", flat_mean * 0.999},
      {"baseline", "time_std_s", base_sd * 1.001},
      {"flat", "time_std_s", 0.0},
      {"flat", "successes", 3},
      {"baseline", "completed", 4},
  };
  for (const Tamper& t : tampers) {
    Json summary = original;
    summary["solvers"][t.solver][t.key] = t.value;
    WriteJsonFile(dir + "/summary.json", summary);
    SCOPED_TRACE(std::string(t.solver) + "." + t.key);
    testing::ExpectInvalid([&] { RenderHtmlReport({dir}); }, std::vector<std::string>{"summary.json", t.solver});
  }
  // A mean where the rows have no success at all.
  Write(dir, {{kBase, 0.5, true}, {kFlat, 0.5, false}}, Options(1));
  Json summary = ReadJsonFile(dir + "/summary.json");
  ASSERT_TRUE(summary["solvers"]["flat"]["time_mean_s"].is_null());
  ASSERT_NO_THROW(RenderHtmlReport({dir}));
  summary["solvers"]["flat"]["time_mean_s"] = 0.5;
  WriteJsonFile(dir + "/summary.json", summary);
  testing::ExpectInvalid([&] { RenderHtmlReport({dir}); },
                         std::vector<std::string>{"solvers.flat.time_mean_s", "no successful flat runs"});
}

}  // namespace
}  // namespace flinq
