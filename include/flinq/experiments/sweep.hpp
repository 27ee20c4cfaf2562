// SPDX-License-Identifier: BSD-3-Clause
// The paper's sensitivity study: many (η0, ε) pairs, each solved by both algorithms and judged
// by the distance q to that algorithm's reference equilibrium.
#pragma once

#include <atomic>
#include <functional>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "flinq/experiments/quality.hpp"
#include "flinq/experiments/solve.hpp"

namespace flinq {

struct SweepOptions {
  int samples{324};
  unsigned seed{0};
  std::pair<double, double> eta0_range{0.1, 0.75};
  std::pair<double, double> epsilon_range{1.0, 10.0};
  std::vector<SolverKind> solvers{SolverKind::kBaseline, SolverKind::kFlat};
  int jobs{0};  ///< worker threads; 0 means one per core
  double q_star{1.0};
  QualityMetric metric{QualityMetric::kTimeAligned};
  int shard_index{0}, shard_count{1};  ///< run the pairs with index ≡ shard_index mod count
  int trajectory_stride{5};            ///< keep every stride-th position for the report
  /// Runs under the paper's protocol (IlqOptions::UsePaperProtocol); the references are
  /// always solved under the default, stationarity-tested one.
  bool paper_protocol{false};

  /// Throws InvalidArgument naming the option.
  void Validate() const;
};

/// The paper's ranges: η0 ∈ [0.1, 0.75], ε ∈ [1, 10] for the intersection; η0 ∈ [0.1, 1],
/// ε ∈ [1, 50] for the other games.
void SetPaperRanges(const std::string& game, SweepOptions& options);

/// Uniform random pairs (η0, ε) from a fixed seed; the same for every solver and shard.
std::vector<std::pair<double, double>> SamplePairs(const SweepOptions& options);

/// The settings that refine the reference equilibrium: small steps (η0 = 0.1), the game's
/// trust region, a tolerance of 1e-2 (ten times tighter than the runs'; at 1e-3 the
/// iterates of the paper's games chatter at the kinks of one-sided costs and never settle)
/// and up to 5000 iterations.
IlqOptions ReferenceOptions(const Scenario& scenario, SolverKind kind);

/// The reference equilibrium of an algorithm ("the equilibrium trajectory which that
/// algorithm ideally converges to"): a solve with the game's default options, whose
/// equilibrium the bundled games' tests check for sense (lanes, distances, progress), then
/// refined from there with ReferenceOptions. Small steps from zero inputs alone are not
/// enough: they can settle on a far worse equilibrium (the baseline overtaking: 3× the fast
/// car's cost).
SolveOutcome SolveReference(const Scenario& scenario, SolverKind kind);

struct SweepRow {
  SolverKind solver{SolverKind::kBaseline};
  int index{0};
  double eta0{0.0}, epsilon{0.0};
  SolveStatus status{SolveStatus::kMaxIterations};
  int iterations{0};
  double solve_time_s{0.0};
  double q{0.0};  ///< NaN without a finite trajectory
  bool success{false};
  Matrix positions;  ///< every stride-th step's player positions (2N × steps), for the report
};

struct SweepResult {
  std::vector<SolveOutcome> references;  ///< one per solver in options.solvers
  std::vector<SweepRow> rows;            ///< completed runs, ordered by solver then index
  bool interrupted{false};
};

/// Success count and solve-time statistics of one solver's runs (NaN times without successes).
struct SuccessStatistics {
  int completed{0}, successes{0};
  double time_mean_s{std::numeric_limits<double>::quiet_NaN()};
  double time_std_s{std::numeric_limits<double>::quiet_NaN()};  ///< sample sd
};
SuccessStatistics Statistics(const SweepResult& result, SolverKind kind);

/// Called after each completed run with (done, total); from worker threads, serialized.
using SweepProgress = std::function<void(int, int)>;

/// The sweeps' thread pool: runs task(t) for every t in [0, count) on `jobs` threads (0: one
/// per core), reporting progress after each. Once `*stop` is set no further task starts.
/// Returns which tasks completed (1) and which never ran (0). A task's exception stops the
/// pool and is rethrown here.
std::vector<char> RunTasks(int count, int jobs, const std::function<void(int)>& task,
                           const SweepProgress& progress, const std::atomic<bool>* stop);

/// Whether sample `index` belongs to shard `shard_index` of `shard_count`.
inline bool InShard(int index, int shard_index, int shard_count) {
  return index % shard_count == shard_index;
}

/// Computes the references, then solves every pair of this shard with every solver on
/// `options.jobs` threads. Setting `*stop` ends the sweep early, keeping finished runs.
SweepResult RunSweep(const Scenario& scenario, const SweepOptions& options,
                     const SweepProgress& progress, const std::atomic<bool>* stop);

/// Writes DIR/sweep.csv, summary.json, scene.json, reference_<solver>.json and
/// trajectories_<solver>.json (docs/sweep_format.md).
void WriteSweep(const std::string& directory, const Scenario& scenario, const SweepOptions& options,
                const SweepResult& result);

/// Writes DIR/scene.json: the game's polylines and players, for the report.
void WriteScene(const std::string& directory, const Scenario& scenario);

/// Joins shard directories of one sweep into `output`: rows concatenated, the summary
/// recomputed, for the (η0, ε) runs and the Monte Carlo runs (monte_carlo.hpp), whichever the
/// shards hold. Throws InvalidArgument when the shards disagree or files are missing.
void MergeSweeps(const std::vector<std::string>& directories, const std::string& output);

}  // namespace flinq
