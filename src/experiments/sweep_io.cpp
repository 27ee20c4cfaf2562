// SPDX-License-Identifier: BSD-3-Clause
#include "sweep_io.hpp"

#include <filesystem>
#include <fstream>

#include "flinq/core/check.hpp"

namespace flinq::detail {

void WriteText(const std::string& path, const std::string& text) {
  std::ofstream file(path);
  FLINQ_THROW_UNLESS(file.good(), "cannot write " << path);
  file << text;
}

Json ReadJson(const std::string& path) {
  std::ifstream file(path);
  FLINQ_THROW_UNLESS(file.good(), "cannot read " << path);
  try {
    return Json::parse(file);
  } catch (const Json::exception& e) {
    FLINQ_THROW_UNLESS(false, path << ": " << e.what());
  }
  return {};
}

Json SuccessCounts(int samples, int completed, int successes) {
  return {{"samples", samples},
          {"completed", completed},
          {"successes", successes},
          {"success_rate", completed > 0 ? Json(double(successes) / completed) : Json()}};
}

Json ReadShardSummary(const std::string& dir, const std::string& file, const Json& first,
                      const std::string& first_dir, std::initializer_list<const char*> keys) {
  Json shard = ReadJson(dir + "/" + file);
  for (const char* key : keys) {
    FLINQ_THROW_UNLESS(shard.at(key) == first.at(key),
                       "merge: " << dir << " has another " << key << " than " << first_dir);
  }
  return shard;
}

void MergeSolverSummaries(Json& summary, bool interrupted, const char* kept,
                          const std::function<Json(const std::string&, int)>& recompute) {
  summary["shard"] = {0, 1};
  summary["interrupted"] = interrupted;
  const int samples = summary.at("samples").get<int>();
  for (auto& [name, solver] : summary.at("solvers").items()) {
    Json merged = recompute(name, samples);
    merged[kept] = solver.at(kept);
    summary["solvers"][name] = merged;
  }
}

void CopyFromShard(const std::string& dir, const std::string& output, const std::string& name) {
  std::filesystem::copy_file(dir + "/" + name, output + "/" + name,
                             std::filesystem::copy_options::overwrite_existing);
}

}  // namespace flinq::detail
