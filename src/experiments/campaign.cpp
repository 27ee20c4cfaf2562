// SPDX-License-Identifier: BSD-3-Clause
#include "campaign.hpp"

#include <filesystem>
#include <fstream>
#include <set>

#include "flinq/core/check.hpp"
#include "flinq/io/csv.hpp"
#include "flinq/io/json_file.hpp"

namespace flinq::detail {

void WriteText(const std::string& path, const std::string& text) {
  std::ofstream file(path);
  FLINQ_THROW_UNLESS(file.good(), "cannot write " << path);
  file << text;
}

Json SuccessCounts(int samples, int completed, int successes) {
  return {{"samples", samples},
          {"completed", completed},
          {"successes", successes},
          {"success_rate", completed > 0 ? Json(double(successes) / completed) : Json()}};
}

namespace {

/// A shard's summary, checked to agree with the first shard's on the study's shard keys.
Json ReadShardSummary(const std::string& dir, const Study& study, const Json& first,
                      const std::string& first_dir) {
  Json shard = io::ReadJsonFile(dir + "/" + study.summary);
  for (const char* key : study.shard_keys) {
    FLINQ_THROW_UNLESS(shard.at(key) == first.at(key),
                       "merge: " << dir << " has another " << key << " than " << first_dir);
  }
  return shard;
}

void AddSolverEntries(Json& summary, const Study& study, const std::vector<RowSummary>& rows,
                      const std::vector<std::string>& solvers, const std::vector<Json>& kept,
                      int samples) {
  for (std::size_t s = 0; s < solvers.size(); ++s) {
    Json solver = study.solver_summary(rows, solvers[s], samples);
    solver[study.kept] = kept[s];
    summary["solvers"][solvers[s]] = solver;
  }
}

}  // namespace

void WriteStudy(const std::string& directory, const Study& study, const std::string& lines,
                const std::vector<RowSummary>& rows, Json summary,
                const std::vector<SolverKind>& solvers, const std::vector<Json>& kept,
                int samples) {
  std::filesystem::create_directories(directory);
  WriteText(directory + "/" + study.csv, csv::HeaderLine(study.header) + "\n" + lines);
  std::vector<std::string> names;
  for (SolverKind kind : solvers) names.push_back(ToString(kind));
  AddSolverEntries(summary, study, rows, names, kept, samples);
  WriteText(directory + "/" + study.summary, summary.dump(2) + "\n");
}

Json MergeStudy(const std::vector<std::string>& directories, const std::string& output,
                const Study& study,
                const std::function<void(const std::string&, const Json&)>& each_shard) {
  FLINQ_THROW_UNLESS(!directories.empty(), "merge: no shard directories given");
  const std::string& first = directories.front();
  Json summary = io::ReadJsonFile(first + "/" + study.summary);
  const std::string header = csv::HeaderLine(study.header);
  std::string lines;
  std::vector<RowSummary> rows;
  std::set<std::string> seen;
  bool interrupted = false;
  for (const std::string& dir : directories) {
    const Json shard = ReadShardSummary(dir, study, summary, first);
    interrupted = interrupted || shard.at("interrupted").get<bool>();
    const csv::Table table = csv::ReadTable(dir + "/" + study.csv);
    FLINQ_THROW_UNLESS(csv::HeaderLine(table.header) == header,
                       dir << "/" << study.csv << ": unexpected header");
    csv::ForEachRow(table, study.merged, [&](const csv::Row& row) {
      // Shards of one run never overlap; a rerun may.
      if (!seen.insert(row.Field("solver") + "/" + row.Field("index")).second) return;
      lines += csv::HeaderLine(row.fields()) + "\n";
      rows.push_back({row.Field("solver"), row.Field("status"), row.Flag("success"),
                      row.Number("solve_time_s")});
    });
    if (each_shard) each_shard(dir, shard);
  }
  std::filesystem::create_directories(output);
  WriteText(output + "/" + study.csv, header + "\n" + lines);
  // A single shard now, with every solver's entry recomputed from all rows.
  summary["shard"] = {0, 1};
  summary["interrupted"] = interrupted;
  std::vector<std::string> names;
  std::vector<Json> kept;
  for (const auto& [name, solver] : summary.at("solvers").items()) {
    names.push_back(name);
    kept.push_back(solver.at(study.kept));
  }
  AddSolverEntries(summary, study, rows, names, kept, summary.at("samples").get<int>());
  CopyFromShard(first, output, "scene.json");
  WriteText(output + "/" + study.summary, summary.dump(2) + "\n");
  return summary;
}

void CopyFromShard(const std::string& dir, const std::string& output, const std::string& name) {
  std::filesystem::copy_file(dir + "/" + name, output + "/" + name,
                             std::filesystem::copy_options::overwrite_existing);
}

}  // namespace flinq::detail
