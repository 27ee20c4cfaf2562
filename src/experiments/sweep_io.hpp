// SPDX-License-Identifier: BSD-3-Clause
// Files of the sweep directories that both kinds of run write and merge: the (η0, ε) sweep
// (sweep.cpp) and the Monte Carlo runs (monte_carlo.cpp).
#pragma once

#include <atomic>
#include <functional>
#include <initializer_list>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "flinq/experiments/sweep.hpp"

namespace flinq::detail {

using Json = nlohmann::json;

/// Runs `solve(t)` for every task t in [0, count) on the sweeps' pool (RunTasks) and returns
/// the rows of the tasks that completed, in task order.
template <class Row>
std::vector<Row> RunRows(int count, int jobs, const std::function<Row(int)>& solve,
                         const SweepProgress& progress, const std::atomic<bool>* stop) {
  std::vector<Row> rows(count);
  const std::vector<char> done = RunTasks(
      count, jobs, [&](int t) { rows[t] = solve(t); }, progress, stop);
  std::vector<Row> completed;
  for (int t = 0; t < count; ++t) {
    if (done[t]) completed.push_back(std::move(rows[t]));
  }
  return completed;
}

void WriteText(const std::string& path, const std::string& text);

/// Throws InvalidArgument naming the file when it cannot be read or is not JSON.
Json ReadJson(const std::string& path);

/// The solver summary's counts: "samples", "completed", "successes" and "success_rate"
/// (null before any run completed).
Json SuccessCounts(int samples, int completed, int successes);

/// A shard's DIR/`file` summary, checked to agree with the first shard's on `keys` (the
/// settings that make the shards parts of one run).
Json ReadShardSummary(const std::string& dir, const std::string& file, const Json& first,
                      const std::string& first_dir, std::initializer_list<const char*> keys);

/// Completes the merged `summary`: a single shard, interrupted if any shard was, and each
/// solver's statistics from `recompute(solver, samples)` with the shards' `kept` entry (the
/// reference or nominal solve, the same in every shard).
void MergeSolverSummaries(Json& summary, bool interrupted, const char* kept,
                          const std::function<Json(const std::string&, int)>& recompute);

/// Copies DIR/`name` of the first shard into `output`, replacing it.
void CopyFromShard(const std::string& dir, const std::string& output, const std::string& name);

}  // namespace flinq::detail
