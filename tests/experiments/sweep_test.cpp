// SPDX-License-Identifier: BSD-3-Clause
// The sensitivity sweep: the quality metric on hand-made trajectories, determinism for a
// seed, complete rows, and shards that merge into the whole sweep.
#include "flinq/experiments/sweep.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "flinq/scenarios/bundled.hpp"

namespace flinq {
namespace {

TEST(Quality, TimeAlignedIsTheLargestStackedPositionDistance) {
  const std::vector<PositionDims> positions = {{0, 1}, {4, 5}};
  Matrix reference = Matrix::Zero(8, 3), run = Matrix::Zero(8, 3);
  run(0, 1) = 3.0;  // player 0 is 3 m off in x at step 1 …
  run(5, 1) = 4.0;  // … while player 1 is 4 m off in y: together 5 m
  run(4, 2) = 2.0;
  run(2, 2) = 100.0;  // headings and speeds do not count
  EXPECT_DOUBLE_EQ(Quality(run, reference, positions, QualityMetric::kTimeAligned), 5.0);
}

TEST(Quality, PathVariantIgnoresTiming) {
  const std::vector<PositionDims> positions = {{0, 1}};
  Matrix reference = Matrix::Zero(4, 4), run = Matrix::Zero(4, 4);
  for (int k = 0; k < 4; ++k) reference(0, k) = k;  // 0, 1, 2, 3 along x
  // The run follows the same path twice as fast and then waits: the same path …
  run.row(0) << 0.0, 2.0, 3.0, 3.0;
  EXPECT_DOUBLE_EQ(Quality(run, reference, positions, QualityMetric::kPath), 1.0);
  EXPECT_DOUBLE_EQ(Quality(run, reference, positions, QualityMetric::kTimeAligned), 1.0);
  // … but a run that stops short is as far from the path's end as it stopped.
  run.row(0) << 0.0, 0.5, 1.0, 1.0;
  EXPECT_DOUBLE_EQ(Quality(run, reference, positions, QualityMetric::kPath), 2.0);
  run(1, 2) = std::nan("");
  EXPECT_TRUE(std::isnan(Quality(run, reference, positions, QualityMetric::kPath)));
}

SweepOptions SmallSweep() {
  SweepOptions options;
  options.samples = 8;
  options.jobs = 2;
  SetPaperRanges("two_unicycles", options);
  return options;
}

TEST(Sweep, IsDeterministicForASeedWithCompleteRows) {
  const Scenario scenario = LoadScenario("two_unicycles");
  const SweepOptions options = SmallSweep();
  const SweepResult a = RunSweep(scenario, options, nullptr, nullptr);
  const SweepResult b = RunSweep(scenario, options, nullptr, nullptr);
  ASSERT_EQ(a.rows.size(), 16u);  // 8 pairs × 2 solvers
  ASSERT_EQ(b.rows.size(), 16u);
  EXPECT_FALSE(a.interrupted);
  const auto pairs = SamplePairs(options);
  for (std::size_t r = 0; r < a.rows.size(); ++r) {
    EXPECT_EQ(a.rows[r].solver, b.rows[r].solver);
    EXPECT_EQ(a.rows[r].index, b.rows[r].index);
    EXPECT_EQ(a.rows[r].status, b.rows[r].status);
    EXPECT_EQ(a.rows[r].iterations, b.rows[r].iterations);
    EXPECT_EQ(a.rows[r].q, b.rows[r].q);
    // The same pairs for both solvers, inside the ranges.
    EXPECT_EQ(a.rows[r].eta0, pairs[a.rows[r].index].first);
    EXPECT_GE(a.rows[r].eta0, 0.1);
    EXPECT_LE(a.rows[r].eta0, 1.0);
    EXPECT_GE(a.rows[r].epsilon, 1.0);
    EXPECT_LE(a.rows[r].epsilon, 50.0);
    EXPECT_EQ(a.rows[r].success, a.rows[r].status == SolveStatus::kConverged && a.rows[r].q <= 1.0);
  }
  for (const SolveOutcome& reference : a.references) {
    EXPECT_TRUE(reference.results.converged()) << reference.results.message;
  }
}

TEST(Sweep, ShardsMergeIntoTheWholeSweep) {
  const Scenario scenario = LoadScenario("two_unicycles");
  const auto root = std::filesystem::temp_directory_path() / "flinq_sweep_test";
  std::filesystem::remove_all(root);
  SweepOptions options = SmallSweep();
  WriteSweep((root / "whole").string(), scenario, options,
             RunSweep(scenario, options, nullptr, nullptr));
  options.shard_count = 3;
  std::vector<std::string> shards;
  for (int i = 0; i < 3; ++i) {
    options.shard_index = i;
    shards.push_back((root / ("shard" + std::to_string(i))).string());
    WriteSweep(shards.back(), scenario, options, RunSweep(scenario, options, nullptr, nullptr));
  }
  MergeSweeps(shards, (root / "merged").string());

  auto read_lines = [](const std::filesystem::path& path) {
    std::ifstream file(path);
    std::vector<std::string> lines;
    for (std::string line; std::getline(file, line);) lines.push_back(line);
    std::sort(lines.begin() + 1, lines.end());  // the header stays first
    return lines;
  };
  // Timings differ between runs; compare everything else column by column.
  auto strip_time = [](std::vector<std::string> lines) {
    for (std::string& line : lines) {
      std::vector<std::string> fields;
      std::stringstream stream(line);
      for (std::string f; std::getline(stream, f, ',');) fields.push_back(f);
      fields[7] = "";
      line.clear();
      for (const std::string& f : fields) line += f + ",";
    }
    return lines;
  };
  const auto whole = strip_time(read_lines(root / "whole" / "sweep.csv"));
  const auto merged = strip_time(read_lines(root / "merged" / "sweep.csv"));
  EXPECT_EQ(whole.size(), 17u);
  EXPECT_EQ(whole, merged);

  std::ifstream summary_file(root / "merged" / "summary.json");
  const nlohmann::json summary = nlohmann::json::parse(summary_file);
  std::ifstream whole_file(root / "whole" / "summary.json");
  const nlohmann::json whole_summary = nlohmann::json::parse(whole_file);
  for (const char* solver : {"baseline", "flat"}) {
    EXPECT_EQ(summary["solvers"][solver]["successes"],
              whole_summary["solvers"][solver]["successes"]);
    EXPECT_EQ(summary["solvers"][solver]["completed"], 8);
  }
  EXPECT_TRUE(std::filesystem::exists(root / "merged" / "scene.json"));
  EXPECT_TRUE(std::filesystem::exists(root / "merged" / "reference_flat.json"));
  std::filesystem::remove_all(root);
}

TEST(Sweep, StopsEarlyAndKeepsFinishedRuns) {
  const Scenario scenario = LoadScenario("two_unicycles");
  std::atomic<bool> stop{false};
  SweepOptions options = SmallSweep();
  options.jobs = 1;
  const SweepResult result = RunSweep(
      scenario, options, [&](int done, int) { stop = done >= 3; }, &stop);
  EXPECT_TRUE(result.interrupted);
  EXPECT_EQ(result.rows.size(), 3u);
}

TEST(Sweep, RejectsInvalidOptions) {
  SweepOptions options = SmallSweep();
  options.samples = 0;
  EXPECT_THROW(options.Validate(), InvalidArgument);
  options = SmallSweep();
  options.shard_index = 3;
  options.shard_count = 3;
  EXPECT_THROW(options.Validate(), InvalidArgument);
  options = SmallSweep();
  options.eta0_range = {0.5, 1.5};
  EXPECT_THROW(options.Validate(), InvalidArgument);
}

}  // namespace
}  // namespace flinq
