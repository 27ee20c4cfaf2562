// SPDX-License-Identifier: BSD-3-Clause
// The campaign skeleton that the (η0, ε) sweep (sweep.cpp) and the Monte Carlo study
// (monte_carlo.cpp) share: rows solved over the workers, written one CSV line each beside a
// summary JSON with each solver's statistics, and the shards of one run merged back. A study
// states what differs (its Study: files, columns, statistics; its rows' CSV lines).
#pragma once

#include <atomic>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "flinq/experiments/sweep.hpp"

namespace flinq::detail {

using Json = nlohmann::json;

/// What the statistics read of a row, from a row in memory or from a line of a shard's CSV,
/// so that merged rows serve too.
struct RowSummary {
  std::string solver, status;
  bool success;
  double solve_time_s;
};

/// What a study's directory holds besides its rows' lines.
struct Study {
  std::string csv;                      ///< the rows' file, e.g. "sweep.csv"
  std::string summary;                  ///< the summary's file, e.g. "summary.json"
  std::vector<std::string> header;      ///< the CSV's columns
  std::vector<std::string> merged;      ///< the columns a merge reads (RowSummary's)
  std::vector<const char*> shard_keys;  ///< summary keys that make shards parts of one run
  const char* kept;                     ///< each solver's entry alike in every shard
  /// A solver's entry in the summary, from the rows' summaries.
  std::function<Json(const std::vector<RowSummary>& rows, const std::string& solver, int samples)>
      solver_summary;
};

/// Runs `solve(task)` for every task on the sweeps' pool (RunTasks) and returns the rows of
/// the tasks that completed, in task order; `interrupted` tells whether some did not.
template <class Row, class Task>
std::vector<Row> RunRows(const std::vector<Task>& tasks, int jobs,
                         const std::function<Row(const Task&)>& solve,
                         const SweepProgress& progress, const std::atomic<bool>* stop,
                         bool& interrupted) {
  const int count = static_cast<int>(tasks.size());
  std::vector<Row> rows(count);
  const std::vector<char> done = RunTasks(
      count, jobs, [&](int t) { rows[t] = solve(tasks[t]); }, progress, stop);
  std::vector<Row> completed;
  for (int t = 0; t < count; ++t) {
    if (done[t]) completed.push_back(std::move(rows[t]));
  }
  interrupted = completed.size() < tasks.size();
  return completed;
}

/// Writes DIR/study.csv (the header, then `lines`) and DIR/study.summary: `summary` with
/// each solver's entry from `rows`, holding `kept[s]` as its study.kept.
void WriteStudy(const std::string& directory, const Study& study, const std::string& lines,
                const std::vector<RowSummary>& rows, Json summary,
                const std::vector<SolverKind>& solvers, const std::vector<Json>& kept, int samples);

/// Merges the shard directories of one run of `study` into `output`: the CSV's rows (each
/// solver's index once), the summary (each solver's entry recomputed, one shard,
/// interrupted if any shard was) and scene.json. `each_shard(dir, its summary)` reads what
/// else the study keeps of a shard. Returns the merged summary.
Json MergeStudy(const std::vector<std::string>& directories, const std::string& output,
                const Study& study,
                const std::function<void(const std::string&, const Json&)>& each_shard = {});

void WriteText(const std::string& path, const std::string& text);

/// The solver summary's counts: "samples", "completed", "successes" and "success_rate"
/// (null before any run completed).
Json SuccessCounts(int samples, int completed, int successes);

/// Copies DIR/`name` of the first shard into `output`, replacing it.
void CopyFromShard(const std::string& dir, const std::string& output, const std::string& name);

}  // namespace flinq::detail
