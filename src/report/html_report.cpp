// SPDX-License-Identifier: BSD-3-Clause
#include "flinq/report/html_report.hpp"

#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <initializer_list>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "flinq/core/check.hpp"

namespace flinq {
namespace {

using Json = nlohmann::json;
namespace fs = std::filesystem;

// ---------------------------------------------------------------------------------------------
// Reading, with messages that name the file and the JSON path or CSV line.

std::string ReadText(const fs::path& path) {
  std::error_code error;
  FLINQ_THROW_UNLESS(fs::is_regular_file(path, error),
                     path.string() << ": no such file (expected in a sweep directory written by "
                                      "`flinq sweep`, see docs/sweep_format.md)");
  std::ifstream file(path, std::ios::binary);
  FLINQ_THROW_UNLESS(file.good(), path.string() << ": cannot read");
  std::ostringstream text;
  text << file.rdbuf();
  return text.str();
}

Json ReadJson(const fs::path& path) {
  const std::string text = ReadText(path);
  try {
    return Json::parse(text);
  } catch (const Json::parse_error& e) {
    FLINQ_THROW_UNLESS(false, path.string() << ": not valid JSON: " << e.what());
  }
  return {};
}

/// object[key]; `where` ("file: json.path") names the object in messages.
const Json& At(const Json& object, const std::string& key, const std::string& where) {
  FLINQ_THROW_UNLESS(object.is_object(), where << ": expected an object");
  const auto it = object.find(key);
  FLINQ_THROW_UNLESS(it != object.end(), where << ": missing \"" << key << "\"");
  return *it;
}

bool Has(const Json& object, const std::string& key) {
  return object.is_object() && object.contains(key) && !object.at(key).is_null();
}

double FiniteNumber(const Json& value, const std::string& where) {
  FLINQ_THROW_UNLESS(value.is_number() && std::isfinite(value.get<double>()),
                     where << ": expected a finite number, got " << value.dump());
  return value.get<double>();
}

std::optional<double> NumberOrNull(const Json& value, const std::string& where) {
  if (value.is_null()) return std::nullopt;
  return FiniteNumber(value, where);
}

/// object[key] when present and not null; `where` names the object in messages.
std::optional<double> OptionalNumber(const Json& object, const char* key,
                                     const std::string& where) {
  if (!Has(object, key)) return std::nullopt;
  return FiniteNumber(object.at(key), where + "." + key);
}

int Integer(const Json& value, const std::string& where) {
  FLINQ_THROW_UNLESS(value.is_number_integer(),
                     where << ": expected an integer, got " << value.dump());
  return value.get<int>();
}

std::string String(const Json& value, const std::string& where) {
  FLINQ_THROW_UNLESS(value.is_string(), where << ": expected a string, got " << value.dump());
  return value.get<std::string>();
}

/// Positions are shown at pixel scale: millimetres are plenty and keep the page small.
double Round3(double v) { return std::round(v * 1000.0) / 1000.0; }

/// [x, y] from a state row or a position, or null when either is not finite (NaN is stored as
/// null in JSON).
Json Point(const Json& row, const std::string& where) {
  FLINQ_THROW_UNLESS(row.is_array() && row.size() >= 2,
                     where << ": expected an array of at least 2 numbers (p_x, p_y)");
  for (int d = 0; d < 2; ++d) {
    FLINQ_THROW_UNLESS(row[d].is_null() || row[d].is_number(),
                       where << "[" << d << "]: expected a number, got " << row[d].dump());
    if (row[d].is_null() || !std::isfinite(row[d].get<double>())) return nullptr;
  }
  return Json::array({Round3(row[0].get<double>()), Round3(row[1].get<double>())});
}

std::vector<std::string> SplitCsv(const std::string& line) {
  std::vector<std::string> fields;
  std::string field;
  std::istringstream stream(line);
  while (std::getline(stream, field, ',')) fields.push_back(field);
  if (!line.empty() && line.back() == ',') fields.emplace_back();
  return fields;
}

std::optional<double> ParseDouble(const std::string& text) {
  if (text.empty()) return std::nullopt;
  char* end = nullptr;
  const double value = std::strtod(text.c_str(), &end);
  if (end != text.c_str() + text.size()) return std::nullopt;
  return value;
}

std::optional<int> ParseInt(const std::string& text) {
  if (text.empty()) return std::nullopt;
  char* end = nullptr;
  const long value = std::strtol(text.c_str(), &end, 10);
  if (end != text.c_str() + text.size() || value < -2147483647L || value > 2147483647L) {
    return std::nullopt;
  }
  return static_cast<int>(value);
}

/// A data line of a CSV file read by ForEachCsvLine; messages name its "file:line" and the
/// column.
class CsvLine {
 public:
  CsvLine(std::string where, std::vector<std::string> fields,
          const std::map<std::string, std::size_t>& column)
      : where_(std::move(where)), fields_(std::move(fields)), column_(column) {}

  const std::string& where() const { return where_; }
  const std::string& Field(const char* key) const { return fields_[column_.at(key)]; }

  double Number(const char* key) const {
    const std::optional<double> value = ParseDouble(Field(key));
    FLINQ_THROW_UNLESS(value && std::isfinite(*value), where_ << ": " << key
                                                              << ": expected a number, got \""
                                                              << Field(key) << "\"");
    return *value;
  }

  int Int(const char* key) const {
    const std::optional<int> value = ParseInt(Field(key));
    FLINQ_THROW_UNLESS(
        value, where_ << ": " << key << ": expected an integer, got \"" << Field(key) << "\"");
    return *value;
  }

  /// "0" or "1".
  bool Flag(const char* key) const {
    const std::string& value = Field(key);
    FLINQ_THROW_UNLESS(value == "0" || value == "1",
                       where_ << ": " << key << ": expected 0 or 1, got \"" << value << "\"");
    return value == "1";
  }

  const std::string& NonEmpty(const char* key) const {
    FLINQ_THROW_UNLESS(!Field(key).empty(), where_ << ": " << key << ": empty");
    return Field(key);
  }

 private:
  std::string where_;
  std::vector<std::string> fields_;
  const std::map<std::string, std::size_t>& column_;
};

/// Reads a CSV file whose header line names at least the `required` columns and calls `each`
/// on every non-blank line after it, once the line has as many fields as the header.
void ForEachCsvLine(const fs::path& path, std::initializer_list<const char*> required,
                    const std::function<void(const CsvLine&)>& each) {
  const std::string file = path.string();
  std::istringstream text(ReadText(path));
  std::string line;
  FLINQ_THROW_UNLESS(std::getline(text, line), file << ": empty file (expected a header line)");
  if (!line.empty() && line.back() == '\r') line.pop_back();
  const std::vector<std::string> header = SplitCsv(line);
  std::map<std::string, std::size_t> column;
  for (std::size_t c = 0; c < header.size(); ++c) column[header[c]] = c;
  for (const char* key : required) {
    FLINQ_THROW_UNLESS(column.count(key), file << ":1: header has no column \"" << key << "\"");
  }
  for (int number = 2; std::getline(text, line); ++number) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    std::vector<std::string> fields = SplitCsv(line);
    const std::string where = file + ":" + std::to_string(number);
    FLINQ_THROW_UNLESS(fields.size() == header.size(),
                       where << ": expected " << header.size() << " fields, got " << fields.size());
    each(CsvLine(where, std::move(fields), column));
  }
}

// ---------------------------------------------------------------------------------------------
// One sweep directory: what the C++-rendered HTML needs, plus the JSON the page's script draws.

struct SolverStats {
  std::string name;
  int samples{0}, completed{0}, successes{0};
  std::optional<double> time_mean, time_std;
  std::string reference_status;
  int reference_iterations{0};
  std::optional<double> reference_time, reference_eta0, reference_epsilon, reference_tolerance;
  int csv_rows{0}, csv_successes{0};
};

struct PlayerInfo {
  std::string name, model, lane;
};

/// One solver's Monte Carlo summary (monte_carlo.json).
struct MonteCarloSolver {
  std::string name;
  int samples{0}, completed{0}, successes{0};
  std::optional<double> p50, p90, p99;
  std::map<std::string, int> statuses;
  std::string nominal_status;
  int nominal_iterations{0};
  std::optional<double> nominal_time, nominal_distance, nominal_eta0, nominal_epsilon;
  int csv_rows{0}, csv_successes{0};
};

struct MonteCarloInfo {
  int samples{0};
  std::optional<unsigned long long> seed;
  double sigma{0.0}, position_m{0.0}, heading_rad{0.0}, speed_mps{0.0};
  std::vector<double> speed_floors;
  std::optional<std::pair<int, int>> shard;
  bool interrupted{false};
  std::vector<MonteCarloSolver> solvers;
};

struct Game {
  bool has_pairs{false};  ///< the directory holds an (η0, ε) sweep (summary.json)
  std::optional<MonteCarloInfo> monte_carlo;  ///< and/or Monte Carlo runs (monte_carlo.json)
  std::string directory, name, id, description, metric;
  double q_star{1.0}, dt{0.1};
  int horizon{1}, samples{0};
  std::optional<unsigned long long> seed;
  std::optional<std::pair<int, int>> shard;
  bool interrupted{false};
  std::vector<PlayerInfo> players;
  std::vector<SolverStats> solvers;
  Json data;  ///< this game's entry of the page's data blob
};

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

/// Player names must not break the section id: keep [A-Za-z0-9_-], replace the rest.
std::string SectionId(const std::string& game, std::set<std::string>& used) {
  std::string id = "game-";
  for (unsigned char c : game) id += (std::isalnum(c) || c == '_' || c == '-') ? char(c) : '-';
  std::string unique = id;
  for (int n = 2; used.count(unique); ++n) unique = id + "-" + std::to_string(n);
  used.insert(unique);
  return unique;
}

void ReadScene(const fs::path& dir, Game& game) {
  const fs::path path = dir / "scene.json";
  const std::string file = path.string();
  const Json scene = ReadJson(path);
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

void ReadSummary(const fs::path& dir, Game& game, std::vector<std::string>& solver_names,
                 std::set<std::string>& used_ids) {
  const fs::path path = dir / "summary.json";
  const std::string file = path.string();
  const Json summary = ReadJson(path);
  game.name = String(At(summary, "game", file), file + ": game");
  game.id = SectionId(game.name, used_ids);
  game.q_star = FiniteNumber(At(summary, "q_star", file), file + ": q_star");
  FLINQ_THROW_UNLESS(game.q_star > 0.0, file << ": q_star: must be positive");
  if (Has(summary, "samples")) game.samples = Integer(summary.at("samples"), file + ": samples");
  game.seed = Seed(summary, file);
  if (Has(summary, "metric")) game.metric = String(summary.at("metric"), file + ": metric");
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
  const Json& solvers = At(summary, "solvers", file);
  FLINQ_THROW_UNLESS(solvers.is_object() && !solvers.empty(),
                     file << ": solvers: expected an object with at least one solver");
  solver_names = SolverOrder(solvers);
  for (const std::string& name : solver_names) {
    const std::string where = file + ": solvers." + name;
    const Json& s = solvers.at(name);
    SolverStats stats;
    stats.name = name;
    stats.samples = Has(s, "samples") ? Integer(s.at("samples"), where + ".samples") : 0;
    stats.completed = Integer(At(s, "completed", where), where + ".completed");
    stats.successes = Integer(At(s, "successes", where), where + ".successes");
    if (Has(s, "time_mean_s")) {
      stats.time_mean = NumberOrNull(s.at("time_mean_s"), where + ".time_mean_s");
    }
    if (Has(s, "time_std_s")) {
      stats.time_std = NumberOrNull(s.at("time_std_s"), where + ".time_std_s");
    }
    const Json& reference = At(s, "reference", where);
    const std::string ref_where = where + ".reference";
    stats.reference_status = String(At(reference, "status", ref_where), ref_where + ".status");
    stats.reference_iterations =
        Integer(At(reference, "iterations", ref_where), ref_where + ".iterations");
    stats.reference_time = OptionalNumber(reference, "solve_time_s", ref_where);
    stats.reference_eta0 = OptionalNumber(reference, "eta0", ref_where);
    stats.reference_epsilon = OptionalNumber(reference, "epsilon", ref_where);
    stats.reference_tolerance = OptionalNumber(reference, "tolerance", ref_where);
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
  std::pair<std::string, int> Key(const CsvLine& line) {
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

/// sweep.csv rows, grouped by solver, as the page's `runs` arrays.
std::map<std::string, Json> ReadRuns(const fs::path& dir, Game& game) {
  const fs::path path = dir / "sweep.csv";
  SolverRuns<SolverStats> runs(game.solvers, "summary.json");
  ForEachCsvLine(path,
                 {"solver", "index", "eta0", "epsilon", "status", "iterations", "solve_time_s", "q",
                  "success"},
                 [&](const CsvLine& line) {
                   const auto [solver, index] = runs.Key(line);
                   Json q = nullptr;
                   if (!line.Field("q").empty()) {
                     const std::optional<double> value = ParseDouble(line.Field("q"));
                     FLINQ_THROW_UNLESS(value, line.where() << ": q: expected a number or "
                                                               "nothing, got \""
                                                            << line.Field("q") << "\"");
                     if (std::isfinite(*value)) q = *value;
                   }
                   const bool success = line.Flag("success");
                   const std::string status = line.NonEmpty("status");
                   runs.Add(solver, success,
                            {{"index", index},
                             {"eta0", line.Number("eta0")},
                             {"epsilon", line.Number("epsilon")},
                             {"status", status},
                             {"iterations", line.Int("iterations")},
                             {"time", line.Number("solve_time_s")},
                             {"q", q},
                             {"success", success}});
                 });
  return runs.Checked(path.string());
}

/// paths[player][step] = [x, y] or null, from the result file of `flinq solve -o`.
Json ReadReference(const fs::path& dir, const std::string& solver, const Game& game) {
  const fs::path path = dir / ("reference_" + solver + ".json");
  const std::string file = path.string();
  const Json reference = ReadJson(path);
  const Json& players = At(reference, "players", file);
  FLINQ_THROW_UNLESS(
      players.is_array() && players.size() == game.players.size(),
      file << ": players: expected " << game.players.size() << " players as in scene.json");
  Json paths = Json::array();
  for (std::size_t i = 0; i < players.size(); ++i) {
    const std::string where = file + ": players[" + std::to_string(i) + "].states";
    const Json& states = At(players[i], "states", file + ": players[" + std::to_string(i) + "]");
    FLINQ_THROW_UNLESS(states.is_array() && !states.empty(),
                       where << ": expected a non-empty array of state rows");
    Json path_points = Json::array();
    for (std::size_t k = 0; k < states.size(); ++k) {
      path_points.push_back(Point(states[k], where + "[" + std::to_string(k) + "]"));
    }
    paths.push_back(std::move(path_points));
  }
  return paths;
}

/// The optional trajectories_<solver>.json: {"stride", "runs": [{"index", "positions"}]}, or
/// null when the file is absent (the page then shows the references only).
Json ReadTrajectories(const fs::path& dir, const std::string& solver, const Game& game) {
  const fs::path path = dir / ("trajectories_" + solver + ".json");
  std::error_code error;
  if (!fs::exists(path, error)) return nullptr;
  const std::string file = path.string();
  const Json all = ReadJson(path);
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
    out.push_back({{"index", index}, {"positions", std::move(positions)}});
  }
  return {{"stride", stride}, {"runs", std::move(out)}};
}

/// monte_carlo.json and monte_carlo.csv: the table's numbers and the histograms' runs.
void ReadMonteCarlo(const fs::path& dir, Game& game, std::set<std::string>& used_ids) {
  const fs::path path = dir / "monte_carlo.json";
  const std::string file = path.string();
  const Json summary = ReadJson(path);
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
  const Json& solvers = At(summary, "solvers", file);
  FLINQ_THROW_UNLESS(solvers.is_object() && !solvers.empty(),
                     file << ": solvers: expected an object with at least one solver");
  for (const std::string& solver : SolverOrder(solvers)) {
    const std::string where = file + ": solvers." + solver;
    const Json& s = solvers.at(solver);
    MonteCarloSolver stats;
    stats.name = solver;
    stats.samples = Has(s, "samples") ? Integer(s.at("samples"), where + ".samples") : 0;
    stats.completed = Integer(At(s, "completed", where), where + ".completed");
    stats.successes = Integer(At(s, "successes", where), where + ".successes");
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
    if (Has(s, "nominal")) {
      const Json& nominal = s.at("nominal");
      const std::string nominal_where = where + ".nominal";
      stats.nominal_status =
          String(At(nominal, "status", nominal_where), nominal_where + ".status");
      stats.nominal_iterations =
          Integer(At(nominal, "iterations", nominal_where), nominal_where + ".iterations");
      stats.nominal_time = OptionalNumber(nominal, "solve_time_s", nominal_where);
      stats.nominal_distance = OptionalNumber(nominal, "min_distance_m", nominal_where);
      stats.nominal_eta0 = OptionalNumber(nominal, "eta0", nominal_where);
      stats.nominal_epsilon = OptionalNumber(nominal, "epsilon", nominal_where);
    }
    info.solvers.push_back(std::move(stats));
  }

  const fs::path csv_path = dir / "monte_carlo.csv";
  SolverRuns<MonteCarloSolver> runs(info.solvers, "monte_carlo.json");
  ForEachCsvLine(
      csv_path, {"solver", "index", "status", "iterations", "solve_time_s", "success"},
      [&](const CsvLine& line) {
        const auto [solver, index] = runs.Key(line);
        const std::optional<double> time = ParseDouble(line.Field("solve_time_s"));
        FLINQ_THROW_UNLESS(time && std::isfinite(*time) && *time >= 0.0,
                           line.where() << ": solve_time_s: expected a non-negative number, "
                                           "got \""
                                        << line.Field("solve_time_s") << "\"");
        const bool success = line.Flag("success");
        const std::string status = line.NonEmpty("status");
        runs.Add(solver, success,
                 {{"index", index}, {"status", status}, {"time", *time}, {"success", success}});
      });
  std::map<std::string, Json> runs_by_solver = runs.Checked(csv_path.string());
  Json solver_data = Json::array();
  for (const MonteCarloSolver& s : info.solvers) {
    auto or_null = [](const std::optional<double>& v) { return v ? Json(*v) : Json(); };
    solver_data.push_back({{"name", s.name},
                           {"p50", or_null(s.p50)},
                           {"p90", or_null(s.p90)},
                           {"p99", or_null(s.p99)},
                           {"runs", std::move(runs_by_solver[s.name])}});
  }
  game.data["monte_carlo"] = {{"solvers", std::move(solver_data)}};
  game.monte_carlo = std::move(info);
}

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
    ReadMonteCarlo(dir, game, used_ids);
    ReadScene(dir, game);
    game.data["name"] = game.name;
    game.data["id"] = game.id;
    return game;
  }
  std::vector<std::string> solver_names;
  ReadSummary(dir, game, solver_names, used_ids);
  ReadScene(dir, game);
  if (has_monte_carlo) ReadMonteCarlo(dir, game, used_ids);
  std::map<std::string, Json> runs = ReadRuns(dir, game);
  Json solvers = Json::array();
  for (const SolverStats& stats : game.solvers) {
    solvers.push_back({{"name", stats.name},
                       {"reference",
                        {{"status", stats.reference_status},
                         {"iterations", stats.reference_iterations},
                         {"paths", ReadReference(dir, stats.name, game)}}},
                       {"runs", std::move(runs[stats.name])},
                       {"trajectories", ReadTrajectories(dir, stats.name, game)}});
  }
  game.data["solvers"] = std::move(solvers);
  return game;
}

// ---------------------------------------------------------------------------------------------
// HTML rendered here: text, the summary table and the SVG containers that the script fills.

std::string Escape(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&#39;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::string Fixed(double value, int decimals) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%.*f", decimals, value);
  return buffer;
}

/// Short, readable: 0.052, 1.5, 12, 0.001 (up to 4 significant digits, no trailing zeros).
std::string Short(double value) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%.4g", value);
  return buffer;
}

constexpr const char* kDash = "—";

/// "0.3982 ± 0.3122"; the sd of fewer than two runs is undefined and shown as a dash.
std::string MeanSd(std::optional<double> mean, std::optional<double> sd, int count = 2) {
  if (!mean || count < 1) return kDash;
  return Fixed(*mean, 4) + " ± " + (sd && count >= 2 ? Fixed(*sd, 4) : std::string(kDash));
}

/// Mean ± sd of the solve times of successful runs reported in the paper's §VI.
struct PaperTimes {
  const char* game;
  double baseline_mean, baseline_sd, flat_mean, flat_sd;
};
constexpr PaperTimes kPaperTimes[] = {
    {"intersection", 0.8744, 0.9582, 0.3982, 0.3122},
    {"roundabout", 0.4244, 0.5259, 0.2797, 0.1274},
    {"overtaking", 0.4417, 0.4142, 0.5112, 0.3228},
};

const PaperTimes* FindPaperTimes(const std::string& game) {
  std::string lower;
  for (unsigned char c : game) lower += char(std::tolower(c));
  for (const PaperTimes& p : kPaperTimes) {
    if (lower.find(p.game) != std::string::npos) return &p;
  }
  return nullptr;
}

std::string SolverClass(const std::string& solver) {
  if (solver == "baseline" || solver == "flat") return "solver-" + solver;
  return "solver-other";
}

std::string SolverTitle(const std::string& solver) {
  if (solver == "baseline") return "baseline <small>(nonlinear dynamics)</small>";
  if (solver == "flat") return "flat <small>(feedback linearized, ours)</small>";
  return Escape(solver);
}

/// The runs completed, "of" the samples when fewer (an interrupted run or a shard).
std::string SamplesText(int samples, int completed) {
  std::string text = std::to_string(completed);
  if (samples > completed) text += " of " + std::to_string(samples);
  return text;
}

std::string SuccessRateText(int successes, int completed) {
  return completed > 0 ? Fixed(100.0 * successes / completed, 1) + " %" : kDash;
}

std::string SummaryTable(const Game& game) {
  const PaperTimes* paper = FindPaperTimes(game.name);
  std::string html =
      "<table class=\"summary\">\n<thead>\n"
      "<tr><th rowspan=\"2\" class=\"left\">solver</th>"
      "<th colspan=\"4\" class=\"group\">this sweep</th>"
      "<th colspan=\"2\" class=\"group\">paper (§VI)</th>"
      "<th colspan=\"4\" class=\"group\">reference equilibrium</th></tr>\n"
      "<tr><th>samples</th><th>successes</th><th>success<br>rate</th>"
      "<th>solve time of<br>successes (s)<br>mean ± sd</th>"
      "<th>success<br>rate</th><th>solve time of<br>successes (s)<br>mean ± sd</th>"
      "<th>status</th><th>iterations</th><th>time (s)</th><th>settings</th></tr>\n"
      "</thead>\n<tbody>\n";
  for (const SolverStats& s : game.solvers) {
    const std::string samples = SamplesText(s.samples, s.completed);
    const std::string rate = SuccessRateText(s.successes, s.completed);
    std::string paper_time = kDash;
    if (paper && s.name == "baseline") {
      paper_time = MeanSd(paper->baseline_mean, paper->baseline_sd);
    } else if (paper && s.name == "flat") {
      paper_time = MeanSd(paper->flat_mean, paper->flat_sd);
    }
    std::string settings;
    if (s.reference_eta0) settings += "η0 = " + Short(*s.reference_eta0);
    if (s.reference_epsilon) {
      settings +=
          (settings.empty() ? "" : ", ") + std::string("ε = ") + Short(*s.reference_epsilon);
    }
    if (s.reference_tolerance) {
      settings += (settings.empty() ? "" : "<br>") + std::string("tolerance ") +
                  Short(*s.reference_tolerance);
    }
    const std::string status_class = s.reference_status == "converged" ? "status-ok" : "status-bad";
    html += "<tr class=\"" + SolverClass(s.name) + "\"><th class=\"left\"><span class=\"swatch\">" +
            "</span>" + SolverTitle(s.name) + "</th><td>" + samples + "</td><td>" +
            std::to_string(s.successes) + "</td><td>" + rate + "</td><td>" +
            MeanSd(s.time_mean, s.time_std, s.successes) + "</td><td>" + kDash + "</td><td>" +
            paper_time + "</td><td class=\"" + status_class + "\">" + Escape(s.reference_status) +
            "</td><td>" + std::to_string(s.reference_iterations) + "</td><td>" +
            (s.reference_time ? Fixed(*s.reference_time, 3) : std::string(kDash)) +
            "</td><td class=\"settings\">" + (settings.empty() ? std::string(kDash) : settings) +
            "</td></tr>\n";
  }
  html += "</tbody>\n</table>\n";
  html += "<p class=\"note\">A run succeeds when it converged and q ≤ q* = " + Short(game.q_star) +
          " m; success rates are over the completed runs. Times are wall-clock solve times of "
          "the successful runs (sample standard deviation). The paper gives no success rates, "
          "only histograms" +
          std::string(paper ? "." : ", and no numbers at all for this game.") + "</p>\n";
  return html;
}

std::string MetricText(const std::string& metric) {
  if (metric == "time_aligned") {
    return "time-aligned: q = max<sub>t</sub> ‖p(t) − p̃(t)‖ over all players' positions stacked "
           "(the paper's definition)";
  }
  if (metric == "path") {
    return "path: q = max<sub>i,k</sub> min<sub>j</sub> ‖p<sub>i</sub>(j) − p̃<sub>i</sub>(k)‖, "
           "the directed Hausdorff distance from the reference path to the run's path (the "
           "authors' scripts)";
  }
  return metric.empty() ? std::string(kDash) : Escape(metric);
}

std::string ShardText(const std::optional<std::pair<int, int>>& shard) {
  if (!shard || shard->second <= 1) return "";
  return ", shard " + std::to_string(shard->first) + " of " + std::to_string(shard->second) +
         " (`flinq merge` joins the shards)";
}

std::string PairSweepSection(const Game& game);
std::string MonteCarloSection(const Game& game);

std::string GameSection(const Game& game, int index) {
  std::string html = "<section class=\"game\" id=\"" + game.id + "\" data-index=\"" +
                     std::to_string(index) + "\">\n<h2>" + Escape(game.name) + "</h2>\n";
  if (!game.description.empty()) {
    html += "<p class=\"description\">" + Escape(game.description) + "</p>\n";
  }
  html += "<ul class=\"meta\">\n<li><b>directory</b> " + Escape(game.directory) + "</li>\n";
  html += "<li><b>players</b> ";
  for (std::size_t i = 0; i < game.players.size(); ++i) {
    const PlayerInfo& p = game.players[i];
    std::string details = p.model;
    if (!p.lane.empty()) details += (details.empty() ? "" : ", ") + std::string("lane ") + p.lane;
    html += (i ? ", " : "") + std::string("<span class=\"player\">") + Escape(p.name) + "</span>" +
            (details.empty() ? "" : " (" + Escape(details) + ")");
  }
  html += "</li>\n<li><b>time grid</b> " + std::to_string(game.horizon) + " steps of " +
          Short(game.dt) + " s (" + Short(game.horizon * game.dt) + " s)</li>\n";
  if (game.has_pairs) {
    html += "<li><b>sweep</b> " + std::to_string(game.samples) + " (η0, ε) pairs";
    if (game.seed) html += ", seed " + std::to_string(*game.seed);
    html += ShardText(game.shard);
    html += ", q* = " + Short(game.q_star) + " m</li>\n";
    html += "<li><b>metric</b> " + MetricText(game.metric) + "</li>\n";
  }
  if (game.monte_carlo) {
    const MonteCarloInfo& mc = *game.monte_carlo;
    html += "<li><b>Monte Carlo</b> " + std::to_string(mc.samples) + " initial states";
    if (mc.seed) html += ", seed " + std::to_string(*mc.seed);
    html += ShardText(mc.shard) + ", σ = " + Short(mc.sigma) + "</li>\n";
  }
  html += "</ul>\n";
  if (game.has_pairs) html += PairSweepSection(game);
  if (game.monte_carlo) html += MonteCarloSection(game);
  return html + "</section>\n";
}

std::string PairSweepSection(const Game& game) {
  std::string html;
  if (game.interrupted) {
    html += "<p class=\"warning\">This sweep was interrupted: not every pair was run.</p>\n";
  }
  html += SummaryTable(game);

  html +=
      "<h3>Reference equilibria, top-down</h3>\n<div class=\"row\">\n<figure class=\"td\">\n"
      "<svg class=\"topdown\" role=\"img\" aria-label=\"top-down view\"></svg>\n"
      "<div class=\"controls\"><button class=\"play\" type=\"button\">▶ play</button>"
      "<input type=\"range\" class=\"time-slider\" min=\"0\" max=\"" +
      std::to_string(game.horizon) +
      "\" step=\"1\" value=\"0\" aria-label=\"time step\">"
      "<span class=\"time-label\">t = 0.0 s</span></div>\n</figure>\n"
      "<div class=\"side\">\n<p>Each player's reference equilibrium for each solver: "
      "<b>flat solid, baseline dashed</b>; circles mark the positions at time t (filled: flat, "
      "hollow: baseline). Drag the slider or press play.</p>\n"
      "<p class=\"run-info\">Click a point in a scatter plot below to overlay that run's "
      "trajectory (dotted) and its positions (squares).</p>\n"
      "<button class=\"clear-run\" type=\"button\" hidden>clear run</button>\n</div>\n</div>\n";

  // One empty SVG per solver, which the page's script draws into.
  const auto plot_per_solver = [&](const char* svg_class, const char* label) {
    for (const SolverStats& s : game.solvers) {
      html += std::string("<svg class=\"") + svg_class + "\" data-solver=\"" + Escape(s.name) +
              "\" role=\"img\" aria-label=\"" + label + "\"></svg>\n";
    }
  };
  html +=
      "<h3>Sampled (η0, ε) pairs coloured by q <small>(paper Fig. 2)</small></h3>\n"
      "<div class=\"row plots\">\n";
  plot_per_solver("scatter", "scatter of eta0 and epsilon");
  html +=
      "</div>\n<h3>Histograms of q <small>(paper Figs. 3–5: baseline left, ours right)"
      "</small></h3>\n<div class=\"row plots\">\n";
  plot_per_solver("histogram", "histogram of q");
  html +=
      "</div>\n<p class=\"note\">Logarithmic q axis, 4 bins per decade with an edge at q*; "
      "runs beyond the axis are counted in its first or last bin, runs without a finite "
      "trajectory in the n/a bar. Both histograms share their axes.</p>\n";
  return html;
}

std::string Seconds(const std::optional<double>& value) {
  return value ? Fixed(*value, 3) : std::string(kDash);
}

std::string MonteCarloTable(const MonteCarloInfo& mc) {
  std::string html =
      "<table class=\"summary monte-carlo\">\n<thead>\n"
      "<tr><th rowspan=\"2\" class=\"left\">solver</th>"
      "<th colspan=\"7\" class=\"group\">perturbed initial states</th>"
      "<th colspan=\"4\" class=\"group\">nominal initial state</th></tr>\n"
      "<tr><th>samples</th><th>successes</th><th>success<br>rate</th>"
      "<th>p50 (s)</th><th>p90 (s)</th><th>p99 (s)</th><th class=\"left\">failures</th>"
      "<th>status</th><th>iterations</th><th>time (s)</th><th>closest<br>approach (m)</th>"
      "</tr>\n"
      "</thead>\n<tbody>\n";
  for (const MonteCarloSolver& s : mc.solvers) {
    const std::string samples = SamplesText(s.samples, s.completed);
    const std::string rate = SuccessRateText(s.successes, s.completed);
    std::string failures;
    for (const auto& [status, count] : s.statuses) {
      if (status == "converged") continue;
      failures += (failures.empty() ? "" : "<br>") + std::to_string(count) + " " + Escape(status);
    }
    // The settings every run used, under the solver's name: the table is wide enough.
    std::string settings;
    if (s.nominal_eta0) settings += "η0 = " + Short(*s.nominal_eta0);
    if (s.nominal_epsilon) {
      settings += (settings.empty() ? "" : ", ") + std::string("ε = ") + Short(*s.nominal_epsilon);
    }
    if (!settings.empty()) settings = "<br><small class=\"settings\">" + settings + "</small>";
    const std::string status_class = s.nominal_status == "converged" ? "status-ok" : "status-bad";
    html +=
        "<tr class=\"" + SolverClass(s.name) + "\"><th class=\"left\"><span class=\"swatch\">" +
        "</span>" + SolverTitle(s.name) + settings + "</th><td>" + samples + "</td><td>" +
        std::to_string(s.successes) + "</td><td>" + rate + "</td><td>" + Seconds(s.p50) +
        "</td><td>" + Seconds(s.p90) + "</td><td>" + Seconds(s.p99) +
        "</td><td class=\"failures\">" + (failures.empty() ? "none" : failures) +
        "</td><td class=\"" + status_class + "\">" +
        (s.nominal_status.empty() ? std::string(kDash) : Escape(s.nominal_status)) + "</td><td>" +
        std::to_string(s.nominal_iterations) + "</td><td>" + Seconds(s.nominal_time) + "</td><td>" +
        (s.nominal_distance ? Fixed(*s.nominal_distance, 2) : std::string(kDash)) + "</td></tr>\n";
  }
  return html + "</tbody>\n</table>\n";
}

std::string MonteCarloSection(const Game& game) {
  const MonteCarloInfo& mc = *game.monte_carlo;
  std::string html =
      "<h3 class=\"monte-carlo\">Robustness over initial states <small>(Monte Carlo, "
      "σ = " +
      Short(mc.sigma) + ")</small></h3>\n";
  std::string floors;
  for (std::size_t i = 0; i < mc.speed_floors.size(); ++i) {
    floors += (i ? ", " : "") + Short(mc.speed_floors[i]);
  }
  html += "<p class=\"note\">" + std::to_string(mc.samples) +
          " random initial states around the game's own: every player's position is moved by "
          "a normal offset of sd " +
          Short(mc.position_m) + " m in x and in y, its heading by sd " + Short(mc.heading_rad) +
          " rad and its speed by sd " + Short(mc.speed_mps) + " m/s" +
          (floors.empty() ? std::string() : " (at least " + floors + " m/s)") +
          ". Each is solved by each solver at the game's own settings. A run succeeds when it "
          "converged with a finite trajectory and costs; p50, p90 and p99 are percentiles of "
          "the successful runs' wall-clock solve times.</p>\n";
  if (mc.interrupted) {
    html +=
        "<p class=\"warning\">This Monte Carlo run was interrupted: not every initial "
        "state was solved.</p>\n";
  }
  html += MonteCarloTable(mc);
  html += "<h3>Solve times from perturbed initial states</h3>\n<div class=\"row plots\">\n";
  for (const MonteCarloSolver& s : mc.solvers) {
    html += "<svg class=\"time-histogram\" data-solver=\"" + Escape(s.name) +
            "\" role=\"img\" aria-label=\"histogram of solve times\"></svg>\n";
  }
  html +=
      "</div>\n<p class=\"note\">Logarithmic time axis, 8 bins per decade, shared by both "
      "histograms; failed runs are stacked in the pale part of each bar. Dashed lines: p50, p90 "
      "and p99 of the successes.</p>\n";
  return html;
}

/// JSON inside <script> must not contain "</script>" or "<!--": escape the characters that
/// could start them (only possible inside strings, where \u003c is equivalent).
std::string ScriptSafeJson(const Json& data) {
  const std::string text = data.dump(-1, ' ', false, Json::error_handler_t::replace);
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    if (c == '<') {
      out += "\\u003c";
    } else if (c == '>') {
      out += "\\u003e";
    } else if (c == '&') {
      out += "\\u0026";
    } else {
      out += c;
    }
  }
  return out;
}

constexpr const char* kStyle = R"css(
:root { --baseline: #e8590c; --flat: #1971c2; --other: #495057; }
* { box-sizing: border-box; }
body { margin: 0; background: #f1f3f5; color: #212529;
  font: 14px/1.45 "DejaVu Sans", "Segoe UI", Roboto, Helvetica, Arial, sans-serif; }
main { max-width: 1220px; margin: 0 auto; padding: 12px 10px 40px; }
h1 { font-size: 24px; margin: 10px 0 6px; }
h2 { font-size: 21px; margin: 0 0 4px; }
h3 { font-size: 16px; margin: 18px 0 6px; }
h3 small, th small { font-weight: normal; color: #495057; }
.intro { margin: 6px 0 10px; }
nav a { margin-right: 14px; }
section.game { background: #fff; border: 1px solid #dee2e6; border-radius: 6px;
  padding: 14px 18px 10px; margin: 16px 0; }
.description { margin: 0 0 6px; color: #343a40; }
ul.meta { margin: 0 0 10px; padding-left: 18px; color: #343a40; }
ul.meta b { display: inline-block; min-width: 84px; }
.warning { background: #fff3bf; border: 1px solid #fab005; padding: 4px 8px; }
.note { font-size: 13px; color: #495057; margin: 4px 0; }
table.summary { border-collapse: collapse; width: 100%; font-size: 13px; }
table.summary td, table.summary thead th { white-space: nowrap; }
table.summary th, table.summary td { padding: 4px 7px; border-bottom: 1px solid #dee2e6;
  text-align: right; vertical-align: bottom; font-variant-numeric: tabular-nums; }
table.summary thead th { background: #f8f9fa; font-weight: 600; }
table.summary th.group { text-align: center; border-bottom: 2px solid #adb5bd; }
table.summary .left { text-align: left; }
table.summary td.settings { white-space: normal; font-size: 12px; color: #495057; }
table.summary td.failures { text-align: left; font-size: 12px; color: #495057; }
table.summary small.settings { font-weight: normal; color: #495057; margin-left: 18px; }
table.summary tbody th { font-weight: 600; white-space: nowrap; }
tr.solver-baseline th { color: var(--baseline); }
tr.solver-flat th { color: var(--flat); }
.swatch { display: inline-block; width: 12px; height: 12px; border-radius: 2px;
  margin-right: 6px; vertical-align: -1px; background: var(--other); }
tr.solver-baseline .swatch { background: var(--baseline); }
tr.solver-flat .swatch { background: var(--flat); }
td.status-bad { color: #c92a2a; font-weight: 600; }
.row { display: flex; gap: 16px; flex-wrap: wrap; align-items: flex-start; }
figure { margin: 0; }
figure.td { width: 640px; }
.side { flex: 1; min-width: 300px; max-width: 520px; }
.controls { display: flex; align-items: center; gap: 10px; margin-top: 4px; }
.controls input { flex: 1; }
.time-label { min-width: 72px; font-variant-numeric: tabular-nums; }
button { font: inherit; padding: 3px 12px; cursor: pointer; }
svg { display: block; background: #fff; font-size: 12px; }
svg text:not([fill]) { fill: #343a40; }
svg .title { font-size: 14px; font-weight: 600; }
svg .axis-label { font-size: 13px; }
svg .halo { stroke: #fff; stroke-width: 3px; paint-order: stroke; stroke-linejoin: round; }
svg .point { cursor: pointer; }
.flinq-error { color: #c92a2a; background: #fff5f5; border: 1px solid #c92a2a; padding: 8px; }
)css";

// The page's script. It builds the SVG from the data blob; it spells out no URL (the SVG
// namespace is read from an inline <svg> element), so the page references nothing outside.
constexpr const char* kScript = R"js(
(function () {
  'use strict';
  var DATA = JSON.parse(document.getElementById('flinq-data').textContent);
  var NS = document.querySelector('svg').namespaceURI;
  var SOLVER_COLORS = {baseline: '#e8590c', flat: '#1971c2'};
  var PLAYER_COLORS = ['#1b9e77', '#7570b3', '#e7298a', '#66a61e', '#e6ab02', '#a6761d',
                       '#17becf', '#666666'];
  // Plasma, cut before its pale yellow end so that every colour reads on white.
  var PLASMA = ['#0d0887', '#4c02a1', '#7e03a8', '#a92395', '#cc4778', '#e56b5d', '#f89441',
                '#fdb32f'];
  var NA_COLOR = '#868e96';
  var states = [];

  function solverColor(name) { return SOLVER_COLORS[name] || '#495057'; }
  function playerColor(i) { return PLAYER_COLORS[i % PLAYER_COLORS.length]; }
  function solverLabel(name) {
    if (name === 'baseline') return 'baseline (nonlinear dynamics)';
    if (name === 'flat') return 'flat (feedback linearized, ours)';
    return name;
  }

  function el(parent, tag, attrs, text) {
    var e = document.createElementNS(NS, tag);
    if (attrs) for (var k in attrs) e.setAttribute(k, attrs[k]);
    if (text !== undefined) e.textContent = text;
    if (parent) parent.appendChild(e);
    return e;
  }
  function tooltip(e, text) { el(e, 'title', null, text); }

  // A histogram bin's bar: b.ok successes solid, b.bad failures stacked on top, faint.
  function stackedBar(bars, x0, w, Y, b, color, tip) {
    if (b.ok) {
      tooltip(el(bars, 'rect', {'class': 'bar', x: x0, y: Y(b.ok), width: w,
                                height: Y(0) - Y(b.ok), fill: color}), tip);
    }
    if (b.bad) {
      tooltip(el(bars, 'rect', {'class': 'bar', x: x0, y: Y(b.ok + b.bad), width: w,
                                height: Y(b.ok) - Y(b.ok + b.bad), fill: color,
                                'fill-opacity': 0.3, stroke: color, 'stroke-width': 1}), tip);
    }
  }

  function hexToRgb(h) {
    return [parseInt(h.substr(1, 2), 16), parseInt(h.substr(3, 2), 16),
            parseInt(h.substr(5, 2), 16)];
  }
  var PLASMA_RGB = PLASMA.map(hexToRgb);
  function plasma(t) {
    t = Math.max(0, Math.min(1, t)) * (PLASMA_RGB.length - 1);
    var i = Math.min(Math.floor(t), PLASMA_RGB.length - 2), f = t - i;
    var a = PLASMA_RGB[i], b = PLASMA_RGB[i + 1];
    return 'rgb(' + [0, 1, 2].map(function (c) {
      return Math.round(a[c] + f * (b[c] - a[c]));
    }).join(',') + ')';
  }

  // Number formatting: 3 significant digits without exponent noise.
  function fmt(v) {
    if (v === null || v === undefined || !isFinite(v)) return 'n/a';
    if (v === 0) return '0';
    var a = Math.abs(v);
    if (a >= 1e5 || a < 1e-4) return v.toExponential(1);
    return String(Number(v.toPrecision(3)));
  }
  function fmtFixed(v, step) {
    var decimals = Math.max(0, -Math.floor(Math.log10(step) + 1e-9));
    return v.toFixed(decimals);
  }
  function niceStep(span, count) {
    var raw = span / Math.max(1, count);
    var p = Math.pow(10, Math.floor(Math.log10(raw)));
    var m = raw / p;
    return (m < 1.5 ? 1 : m < 3 ? 2 : m < 7 ? 5 : 10) * p;
  }
  function ticks(lo, hi, count) {
    var step = niceStep(hi - lo, count), out = [];
    for (var v = Math.ceil(lo / step - 1e-9) * step; v <= hi + 1e-9 * step; v += step) {
      out.push(Math.abs(v) < step * 1e-9 ? 0 : v);
    }
    return {values: out, step: step};
  }
  // A histogram's count axis up to ymax: integer ticks, and headroom above the highest bar
  // for its count label.
  function countAxis(ymax, box) {
    var yt = ticks(0, ymax, 5);
    if (yt.step < 1) yt = {values: [0, 1], step: 1};
    while (yt.values.length > 1 && yt.values[yt.values.length - 1] < ymax) {
      yt.values.push(yt.values[yt.values.length - 1] + yt.step);
    }
    var ytop = Math.max(ymax * 1.15, yt.values[yt.values.length - 1]);
    return {ticks: yt, y: function (v) { return box.b - v / ytop * (box.b - box.t); }};
  }
  function fmtSeconds(t, dt) {
    var decimals = dt >= 0.1 - 1e-12 ? 1 : dt >= 0.01 - 1e-12 ? 2 : 3;
    return 't = ' + t.toFixed(decimals) + ' s';
  }

  // Frame, grid, tick labels and axis labels of a plot box {l, t, r, b} (pixels).
  function drawAxes(svg, box, x, y, xt, yt, xlabel, ylabel, opts) {
    opts = opts || {};
    var grid = el(svg, 'g', {'class': 'grid', stroke: '#e9ecef', 'stroke-width': 1});
    var labels = el(svg, 'g', {'class': 'ticks'});
    if (xt) xt.values.forEach(function (v) {
      var px = x(v);
      if (px < box.l - 0.5 || px > box.r + 0.5) return;
      el(grid, 'line', {x1: px, x2: px, y1: box.t, y2: box.b});
      el(labels, 'line', {x1: px, x2: px, y1: box.b, y2: box.b + 4, stroke: '#495057'});
      el(labels, 'text', {x: px, y: box.b + 17, 'text-anchor': 'middle'},
         opts.xfmt ? opts.xfmt(v) : fmtFixed(v, xt.step));
    });
    if (yt) yt.values.forEach(function (v) {
      var py = y(v);
      if (py < box.t - 0.5 || py > box.b + 0.5) return;
      if (!opts.noYGrid) el(grid, 'line', {x1: box.l, x2: box.r, y1: py, y2: py});
      el(labels, 'line', {x1: box.l - 4, x2: box.l, y1: py, y2: py, stroke: '#495057'});
      el(labels, 'text', {x: box.l - 7, y: py + 4, 'text-anchor': 'end'},
         opts.yfmt ? opts.yfmt(v) : fmtFixed(v, yt.step));
    });
    el(svg, 'rect', {x: box.l, y: box.t, width: box.r - box.l, height: box.b - box.t,
                     fill: 'none', stroke: '#868e96'});
    el(svg, 'text', {'class': 'axis-label', x: (box.l + box.r) / 2, y: box.b + 36,
                     'text-anchor': 'middle'}, xlabel);
    var cy = (box.t + box.b) / 2, cx = box.l - (opts.ylabelOffset || 44);
    el(svg, 'text', {'class': 'axis-label', x: cx, y: cy, 'text-anchor': 'middle',
                     transform: 'rotate(-90 ' + cx + ' ' + cy + ')'}, ylabel);
  }

  function sized(svg, w, h) {
    svg.setAttribute('viewBox', '0 0 ' + w + ' ' + h);
    svg.setAttribute('width', w);
    svg.setAttribute('height', h);
    while (svg.firstChild) svg.removeChild(svg.firstChild);
  }

  // Polyline through the finite points; a null point splits the line.
  function pathData(points, X, Y) {
    var d = '', pen = false;
    points.forEach(function (p) {
      if (!p) { pen = false; return; }
      d += (pen ? 'L' : 'M') + X(p[0]).toFixed(1) + ' ' + Y(p[1]).toFixed(1);
      pen = true;
    });
    return d;
  }

  // ----- top-down view -----------------------------------------------------------------------
  // Legend items of the top-down view, laid out in rows that fit `width`.
  function topdownLegend(game, width) {
    var rows = [[]], x = 0;
    game.players.forEach(function (player, p) {
      var name = player.name.length > 22 ? player.name.substr(0, 21) + '…' : player.name;
      var w = 40 + 7.5 * name.length;
      if (x + w > width && rows[rows.length - 1].length) { rows.push([]); x = 0; }
      rows[rows.length - 1].push({kind: 'player', p: p, name: name, x: x});
      x += w;
    });
    rows.push([]);
    x = 0;
    var styles = game.solvers.map(function (s) {
      return {label: s.name + ' reference', dash: s.name === 'flat' ? null : '8 5'};
    });
    styles.push({label: 'selected run', dash: '1.5 4'});
    styles.forEach(function (s) {
      var w = 60 + 7.2 * s.label.length;
      if (x + w > width && rows[rows.length - 1].length) { rows.push([]); x = 0; }
      rows[rows.length - 1].push({kind: 'style', label: s.label, dash: s.dash, x: x});
      x += w;
    });
    return rows;
  }

  function drawTopdown(si, game, svg) {
    var W = 640, left = 58, right = 12, top = 10;
    var pw = W - left - right;
    var pts = [];
    game.solvers.forEach(function (s) {
      s.reference.paths.forEach(function (path) {
        path.forEach(function (p) { if (p) pts.push(p); });
      });
    });
    var xmin, xmax, ymin, ymax;
    if (pts.length) {
      xmin = Math.min.apply(null, pts.map(function (p) { return p[0]; }));
      xmax = Math.max.apply(null, pts.map(function (p) { return p[0]; }));
      ymin = Math.min.apply(null, pts.map(function (p) { return p[1]; }));
      ymax = Math.max.apply(null, pts.map(function (p) { return p[1]; }));
    } else {
      xmin = ymin = -10; xmax = ymax = 10;
    }
    // Margin: a tenth of the larger extent, at least 3 m, so that players near the edge and
    // the lanes around them stay visible.
    var margin = Math.max(3, 0.1 * Math.max(xmax - xmin, ymax - ymin));
    xmin -= margin; xmax += margin; ymin -= margin; ymax += margin;
    // The plot's height follows the data's aspect ratio, within limits, to waste no space.
    var ph = Math.max(260, Math.min(720, pw * (ymax - ymin) / (xmax - xmin)));
    var legend = topdownLegend(game, pw);
    var box = {l: left, t: top, r: left + pw, b: top + ph};
    var H = box.b + 48 + 20 * legend.length;
    sized(svg, W, H);
    // Equal axis scaling: one pixel is the same distance in x and y.
    var scale = Math.min(pw / (xmax - xmin), ph / (ymax - ymin));
    var cx = (xmin + xmax) / 2, cy = (ymin + ymax) / 2;
    xmin = cx - pw / 2 / scale; xmax = cx + pw / 2 / scale;
    ymin = cy - ph / 2 / scale; ymax = cy + ph / 2 / scale;
    var X = function (v) { return box.l + (v - xmin) * scale; };
    var Y = function (v) { return box.b - (v - ymin) * scale; };
    var tickCount = Math.max(pw, ph) / 70;
    var step = niceStep(Math.max(xmax - xmin, ymax - ymin), tickCount);
    var xt = ticks(xmin, xmax, (xmax - xmin) / step), yt = ticks(ymin, ymax, (ymax - ymin) / step);
    drawAxes(svg, box, X, Y, xt, yt, 'x (m)', 'y (m)');

    var clipId = 'flinq-clip-' + si;
    var clip = el(el(svg, 'defs'), 'clipPath', {id: clipId});
    el(clip, 'rect', {x: box.l, y: box.t, width: pw, height: ph});
    var plot = el(svg, 'g', {'clip-path': 'url(#' + clipId + ')'});
    var lanes = el(plot, 'g', {'class': 'lanes', fill: 'none', stroke: '#ced4da',
                               'stroke-width': 5, 'stroke-linejoin': 'round',
                               'stroke-linecap': 'round'});
    game.polylines.forEach(function (line) {
      tooltip(el(lanes, 'path', {d: pathData(line.points, X, Y)}), 'lane ' + line.name);
    });
    var refs = el(plot, 'g', {'class': 'references', fill: 'none', 'stroke-width': 2.5});
    game.solvers.forEach(function (s) {
      s.reference.paths.forEach(function (path, p) {
        var attrs = {d: pathData(path, X, Y), stroke: playerColor(p), 'class': 'reference'};
        if (s.name !== 'flat') attrs['stroke-dasharray'] = '8 5';
        tooltip(el(refs, 'path', attrs),
                game.players[p].name + ': ' + s.name + ' reference (' + s.reference.status + ')');
      });
    });
    var runLayer = el(plot, 'g', {'class': 'run', fill: 'none', 'stroke-width': 2});
    var markerLayer = el(plot, 'g', {'class': 'markers'});
    var markers = [];
    game.solvers.forEach(function (s) {
      s.reference.paths.forEach(function (path, p) {
        var flat = s.name === 'flat';
        var c = el(markerLayer, 'circle', {
          'class': 'marker', r: 7, 'data-player': p, 'data-solver': s.name,
          fill: flat ? playerColor(p) : '#fff', stroke: flat ? '#fff' : playerColor(p),
          'stroke-width': flat ? 1.5 : 2.5});
        tooltip(c, game.players[p].name + ' (' + s.name + ')');
        markers.push({node: c, path: path});
      });
    });
    // One name label per player, beside the marker of the last solver drawn (flat if present).
    var labels = [];
    var labelSolver = game.solvers[game.solvers.length - 1];
    labelSolver.reference.paths.forEach(function (path, p) {
      var t = el(markerLayer, 'text', {'class': 'marker-label halo', 'font-size': 13,
                                       'font-weight': 600, fill: playerColor(p)},
                 game.players[p].name);
      labels.push({node: t, path: path});
    });

    // Legend: players, then line styles.
    legend.forEach(function (row, r) {
      var ly = box.b + 58 + 20 * r;
      row.forEach(function (item) {
        var lx = box.l + item.x;
        if (item.kind === 'player') {
          var color = playerColor(item.p);
          el(svg, 'line', {x1: lx, x2: lx + 22, y1: ly - 4, y2: ly - 4, stroke: color,
                           'stroke-width': 3});
          el(svg, 'circle', {cx: lx + 11, cy: ly - 4, r: 5, fill: color});
          tooltip(el(svg, 'text', {x: lx + 28, y: ly}, item.name), game.players[item.p].name);
        } else {
          var attrs = {x1: lx, x2: lx + 34, y1: ly - 4, y2: ly - 4, stroke: '#343a40',
                       'stroke-width': item.dash === '1.5 4' ? 2 : 2.5,
                       'stroke-linecap': 'round'};
          if (item.dash) attrs['stroke-dasharray'] = item.dash;
          el(svg, 'line', attrs);
          el(svg, 'text', {x: lx + 40, y: ly}, item.label);
        }
      });
    });

    var section = svg.closest('section');
    var state = {
      index: si, game: game, section: section, step: 0, timer: null, run: null,
      X: X, Y: Y, markers: markers, labels: labels, runLayer: runLayer,
      slider: section.querySelector('.time-slider'),
      label: section.querySelector('.time-label'),
      play: section.querySelector('.play'),
      info: section.querySelector('.run-info'),
      clear: section.querySelector('.clear-run'),
      rings: []
    };
    return state;
  }

  function positionAt(path, k) {
    if (!path.length) return null;
    return path[Math.max(0, Math.min(path.length - 1, k))];
  }

  // The selected run is stored every `stride` steps: interpolate between stored steps.
  function runPositionAt(run, stride, p, k) {
    var s = k / stride, i = Math.floor(s), f = s - i, n = run.positions.length;
    if (!n) return null;
    if (i >= n - 1) return run.positions[n - 1][p];
    var a = run.positions[i][p], b = run.positions[i + 1][p];
    if (!a || !b) return f < 0.5 ? a : b;
    return [a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1])];
  }

  function place(node, pos, X, Y, dx, dy) {
    if (!pos) { node.setAttribute('visibility', 'hidden'); return; }
    node.setAttribute('visibility', 'visible');
    if (node.tagName === 'circle') {
      node.setAttribute('cx', X(pos[0]).toFixed(2));
      node.setAttribute('cy', Y(pos[1]).toFixed(2));
    } else {
      node.setAttribute('x', (X(pos[0]) + (dx || 0)).toFixed(2));
      node.setAttribute('y', (Y(pos[1]) + (dy || 0)).toFixed(2));
    }
  }

  // Name labels beside their markers, moved to another side of the marker when they would
  // overlap a label placed before (sizes estimated from the 13px bold font).
  function placeLabels(st, k) {
    var placed = [];
    st.labels.forEach(function (m) {
      var pos = positionAt(m.path, k);
      if (!pos) { m.node.setAttribute('visibility', 'hidden'); return; }
      var x = st.X(pos[0]), y = st.Y(pos[1]);
      var w = 8 * m.node.textContent.length, h = 14, pad = 3;
      // Baseline offsets: centred above, centred below, right, left of the marker.
      var candidates = [[-w / 2, -11], [-w / 2, 23], [11, 5], [-11 - w, 5]];
      var choice = candidates[0];
      for (var c = 0; c < candidates.length; ++c) {
        var bx = x + candidates[c][0], by = y + candidates[c][1] - h;
        var clash = placed.some(function (b) {
          return bx < b.x + b.w + pad && b.x < bx + w + pad && by < b.y + b.h + pad &&
                 b.y < by + h + pad;
        });
        if (!clash) { choice = candidates[c]; break; }
      }
      placed.push({x: x + choice[0], y: y + choice[1] - h, w: w, h: h});
      place(m.node, pos, st.X, st.Y, choice[0], choice[1]);
    });
  }

  function setTime(si, k) {
    var st = states[si];
    if (!st) return;
    var horizon = st.game.horizon;
    k = Math.max(0, Math.min(horizon, Math.round(Number(k) || 0)));
    st.step = k;
    st.slider.value = k;
    st.label.textContent = fmtSeconds(k * st.game.dt, st.game.dt);
    st.markers.forEach(function (m) { place(m.node, positionAt(m.path, k), st.X, st.Y); });
    placeLabels(st, k);
    if (st.run) {
      st.run.squares.forEach(function (sq, p) {
        var pos = runPositionAt(st.run.data, st.run.stride, p, k);
        place(sq, pos, st.X, st.Y, -5, -5);
      });
    }
  }

  function stop(st) {
    if (st.timer) clearInterval(st.timer);
    st.timer = null;
    st.play.textContent = '▶ play';
  }

  function selectRun(si, solverName, index) {
    var st = states[si];
    if (!st) return;
    var game = st.game;
    while (st.runLayer.firstChild) st.runLayer.removeChild(st.runLayer.firstChild);
    st.run = null;
    st.rings.forEach(function (r) { r.node.setAttribute('visibility', 'hidden'); });
    var solver = null;
    game.solvers.forEach(function (s) { if (s.name === solverName) solver = s; });
    if (!solver) return;
    var row = null;
    solver.runs.forEach(function (r) { if (r.index === index) row = r; });
    if (!row) return;
    st.rings.forEach(function (r) {
      if (r.solver === solverName && r.index === index) {
        r.node.setAttribute('cx', r.cx);
        r.node.setAttribute('cy', r.cy);
        r.node.setAttribute('visibility', 'visible');
      }
    });
    var text = solverName + ' run ' + index + ': η0 = ' + fmt(row.eta0) + ', ε = ' +
        fmt(row.epsilon) + ' m, q = ' + (row.q === null ? 'n/a' : fmt(row.q) + ' m') + ', ' +
        row.status + ' after ' + row.iterations + ' iterations, ' + fmt(row.time) + ' s — ' +
        (row.success ? 'success' : 'failure') + '.';
    var traj = null;
    if (solver.trajectories) {
      solver.trajectories.runs.forEach(function (r) { if (r.index === index) traj = r; });
    }
    if (!traj) {
      st.info.textContent = text + ' No trajectory is stored for this run' +
          (solver.trajectories ? '.' : ' (no trajectories_' + solverName + '.json).');
      st.clear.hidden = false;
      return;
    }
    st.info.textContent = text + ' Shown dotted, positions as squares.';
    st.clear.hidden = false;
    var squares = [];
    game.players.forEach(function (player, p) {
      var pts = traj.positions.map(function (step) { return step[p]; });
      el(st.runLayer, 'path', {d: pathData(pts, st.X, st.Y), stroke: playerColor(p),
                               'stroke-dasharray': '1.5 4', 'stroke-linecap': 'round'});
      squares.push(el(st.runLayer, 'rect', {'class': 'run-marker', width: 10, height: 10,
                                            fill: playerColor(p), stroke: '#212529',
                                            'stroke-width': 1}));
    });
    st.run = {data: traj, stride: solver.trajectories.stride, squares: squares};
    setTime(si, st.step);
  }

  function clearRun(si) {
    var st = states[si];
    while (st.runLayer.firstChild) st.runLayer.removeChild(st.runLayer.firstChild);
    st.run = null;
    st.rings.forEach(function (r) { r.node.setAttribute('visibility', 'hidden'); });
    st.info.textContent = 'Click a point in a scatter plot below to overlay that run\'s ' +
        'trajectory (dotted) and its positions (squares).';
    st.clear.hidden = true;
  }

  // ----- (η0, ε) scatter ---------------------------------------------------------------------
  function range(values, given) {
    var lo = given ? given[0] : Math.min.apply(null, values);
    var hi = given ? given[1] : Math.max.apply(null, values);
    if (!isFinite(lo) || !isFinite(hi)) { lo = 0; hi = 1; }
    if (hi - lo < 1e-9) { lo -= 0.5; hi += 0.5; }
    var pad = 0.04 * (hi - lo);
    return [lo - pad, hi + pad];
  }

  function drawScatter(st, solver, svg) {
    var game = st.game, W = 570, H = 420;
    var box = {l: 62, t: 58, r: W - 100, b: H - 50};
    sized(svg, W, H);
    var runs = solver.runs;
    var qmax = 4 * game.q_star;
    var xr = range(runs.map(function (r) { return r.eta0; }), game.eta0_range);
    var yr = range(runs.map(function (r) { return r.epsilon; }), game.epsilon_range);
    var X = function (v) { return box.l + (v - xr[0]) / (xr[1] - xr[0]) * (box.r - box.l); };
    var Y = function (v) { return box.b - (v - yr[0]) / (yr[1] - yr[0]) * (box.b - box.t); };
    drawAxes(svg, box, X, Y, ticks(xr[0], xr[1], 6), ticks(yr[0], yr[1], 6),
             'initial step size η0', 'trust region ε (m)');
    var successes = runs.filter(function (r) { return r.success; }).length;
    el(svg, 'text', {'class': 'title', x: box.l, y: 18, fill: solverColor(solver.name)},
       solverLabel(solver.name));
    el(svg, 'text', {x: box.r, y: 18, 'text-anchor': 'end'},
       successes + ' of ' + runs.length + ' runs succeed');
    // Legend.
    var ly = 42, lx = box.l + 6;
    el(svg, 'circle', {cx: lx, cy: ly - 4, r: 5, fill: plasma(0.1), stroke: '#212529',
                       'stroke-width': 0.6});
    el(svg, 'text', {x: lx + 10, y: ly}, 'success (converged, q ≤ q*)');
    lx += 200;
    crossPath(svg, lx, ly - 4, 5, plasma(0.85));
    el(svg, 'text', {x: lx + 10, y: ly}, 'failure');
    lx += 70;
    crossPath(svg, lx, ly - 4, 5, NA_COLOR);
    el(svg, 'text', {x: lx + 10, y: ly}, 'failure, no finite q');

    var layer = el(svg, 'g', {'class': 'points'});
    // Failures first, so that successes stay visible where they overlap.
    var ordered = runs.slice().sort(function (a, b) {
      return (a.success ? 1 : 0) - (b.success ? 1 : 0);
    });
    ordered.forEach(function (r) {
      var x = X(r.eta0), y = Y(r.epsilon), node;
      var color = r.q === null ? NA_COLOR : plasma(r.q / qmax);
      if (r.success) {
        node = el(layer, 'circle', {'class': 'point success', cx: x.toFixed(1), cy: y.toFixed(1),
                                    r: 5, fill: color, stroke: '#212529', 'stroke-width': 0.6});
      } else {
        node = crossPath(layer, x, y, 5, color);
        node.setAttribute('class', 'point failure');
      }
      tooltip(node, 'run ' + r.index + ': η0 = ' + fmt(r.eta0) + ', ε = ' + fmt(r.epsilon) +
              ' m, q = ' + (r.q === null ? 'n/a' : fmt(r.q) + ' m') + ', ' + r.status + ', ' +
              r.iterations + ' iterations, ' + fmt(r.time) + ' s (click to show)');
      node.addEventListener('click', function () { selectRun(st.index, solver.name, r.index); });
    });
    if (!runs.length) {
      el(svg, 'text', {x: (box.l + box.r) / 2, y: (box.t + box.b) / 2, 'text-anchor': 'middle'},
         'no completed runs');
    }
    var ring = el(svg, 'circle', {'class': 'selection', r: 10, fill: 'none', stroke: '#212529',
                                  'stroke-width': 2, visibility: 'hidden'});
    runs.forEach(function (r) {
      st.rings.push({node: ring, solver: solver.name, index: r.index,
                     cx: X(r.eta0).toFixed(1), cy: Y(r.epsilon).toFixed(1)});
    });

    // Colour bar: q from 0 to 4 q*, clipped above.
    var bx = box.r + 24, bw = 14, n = 64, bh = box.b - box.t;
    var bar = el(svg, 'g', {'class': 'colorbar'});
    for (var i = 0; i < n; ++i) {
      el(bar, 'rect', {x: bx, y: (box.b - (i + 1) * bh / n).toFixed(2), width: bw,
                       height: (bh / n + 0.6).toFixed(2), fill: plasma((i + 0.5) / n)});
    }
    el(bar, 'rect', {x: bx, y: box.t, width: bw, height: bh, fill: 'none', stroke: '#868e96'});
    for (var j = 0; j <= 4; ++j) {
      var ty = box.b - j / 4 * bh;
      el(bar, 'line', {x1: bx + bw, x2: bx + bw + 4, y1: ty, y2: ty, stroke: '#495057'});
      el(bar, 'text', {x: bx + bw + 7, y: ty + 4},
         (j === 4 ? '≥ ' : '') + fmt(j * game.q_star) + (j === 1 ? ' (q*)' : ''));
    }
    el(bar, 'text', {'class': 'axis-label', x: bx + bw / 2, y: box.t - 12,
                     'text-anchor': 'middle'}, 'q (m)');
  }

  function crossPath(parent, x, y, r, color) {
    var d = 'M' + (x - r) + ' ' + (y - r) + 'L' + (x + r) + ' ' + (y + r) +
            'M' + (x - r) + ' ' + (y + r) + 'L' + (x + r) + ' ' + (y - r);
    return el(parent, 'path', {d: d, stroke: color, 'stroke-width': 2.2, fill: 'none',
                               'stroke-linecap': 'round'});
  }

  // ----- histograms of q ---------------------------------------------------------------------
  var BINS_PER_DECADE = 4;

  // Shared bins of every solver's q: log-spaced with an edge at q*.
  function histogramBins(game) {
    var qs = [];
    game.solvers.forEach(function (s) {
      s.runs.forEach(function (r) { if (r.q !== null && r.q > 0) qs.push(r.q); });
    });
    var B = BINS_PER_DECADE, jlo = -B, jhi = B;
    if (qs.length) {
      jlo = Math.min(jlo, Math.floor(B * Math.log10(Math.min.apply(null, qs) / game.q_star)));
      jhi = Math.max(jhi, Math.ceil(B * Math.log10(Math.max.apply(null, qs) / game.q_star)));
    }
    jlo = Math.max(jlo, -5 * B);
    jhi = Math.min(jhi, 5 * B);
    var counts = game.solvers.map(function (s) {
      var bins = [];
      for (var j = jlo; j < jhi; ++j) bins.push({ok: 0, bad: 0});
      var na = 0;
      s.runs.forEach(function (r) {
        if (r.q === null) { ++na; return; }
        var j = r.q > 0 ? Math.floor(B * Math.log10(r.q / game.q_star) + 1e-9) : jlo;
        j = Math.max(jlo, Math.min(jhi - 1, j)) - jlo;
        if (r.success) ++bins[j].ok; else ++bins[j].bad;
      });
      return {bins: bins, na: na};
    });
    var ymax = 1;
    counts.forEach(function (c) {
      c.bins.forEach(function (b) { ymax = Math.max(ymax, b.ok + b.bad); });
      ymax = Math.max(ymax, c.na);
    });
    return {jlo: jlo, jhi: jhi, counts: counts, ymax: ymax};
  }

  function drawHistogram(st, solverIndex, bins, svg) {
    var game = st.game, solver = game.solvers[solverIndex], W = 570, H = 340;
    var box = {l: 58, t: 66, r: W - 14, b: H - 52};
    sized(svg, W, H);
    var counts = bins.counts[solverIndex];
    var qs = game.q_star, B = BINS_PER_DECADE;
    var lo = Math.log10(qs) + bins.jlo / B, hi = Math.log10(qs) + bins.jhi / B;
    var naWidth = 46, gap = 18;
    var logRight = box.r - naWidth - gap;
    var X = function (q) { return box.l + (Math.log10(q) - lo) / (hi - lo) * (logRight - box.l); };
    var countsAxis = countAxis(bins.ymax, box), yt = countsAxis.ticks, Y = countsAxis.y;
    var decades = [];
    for (var d = Math.ceil(lo - 1e-9); d <= hi + 1e-9; ++d) decades.push(Math.pow(10, d));
    var xt = {values: decades, step: 1};
    drawAxes(svg, box, X, Y, null, yt, 'q (m), logarithmic', 'runs', {yfmt: String});
    var tl = el(svg, 'g', {'class': 'ticks'});
    decades.forEach(function (q) {
      var px = X(q);
      el(tl, 'line', {x1: px, x2: px, y1: box.b, y2: box.b + 4, stroke: '#495057'});
      el(tl, 'text', {x: px, y: box.b + 17, 'text-anchor': 'middle'}, fmt(q));
    });
    // An axis break between the log axis and the n/a bar.
    el(svg, 'rect', {x: logRight + 4, y: box.b - 2, width: gap - 8, height: 4, fill: '#fff'});
    [logRight + 4, logRight + gap - 4].forEach(function (bx) {
      el(svg, 'line', {x1: bx - 3, x2: bx + 3, y1: box.b + 5, y2: box.b - 5, stroke: '#868e96',
                       'stroke-width': 1.2});
    });
    var color = solverColor(solver.name);
    var bars = el(svg, 'g', {'class': 'bars'});
    counts.bins.forEach(function (b, j) {
      var q0 = qs * Math.pow(10, (bins.jlo + j) / B);
      var q1 = qs * Math.pow(10, (bins.jlo + j + 1) / B);
      var x0 = X(q0) + 0.75, w = Math.max(1, X(q1) - X(q0) - 1.5);
      var tip = fmt(q0) + '–' + fmt(q1) + ' m: ' + b.ok + ' successes, ' + b.bad + ' failures';
      stackedBar(bars, x0, w, Y, b, color, tip);
    });
    var nx = logRight + gap + 6, nw = naWidth - 12;
    if (counts.na) {
      tooltip(el(bars, 'rect', {'class': 'bar na', x: nx, y: Y(counts.na), width: nw,
                                height: Y(0) - Y(counts.na), fill: NA_COLOR}),
              counts.na + ' runs without a finite trajectory');
      el(svg, 'text', {x: nx + nw / 2, y: Y(counts.na) - 4, 'text-anchor': 'middle'},
         String(counts.na));
    }
    el(tl, 'text', {x: nx + nw / 2, y: box.b + 17, 'text-anchor': 'middle'}, 'n/a');
    // Threshold.
    var qx = X(qs);
    el(svg, 'line', {'class': 'qstar', x1: qx, x2: qx, y1: box.t - 5, y2: box.b, stroke: '#212529',
                     'stroke-width': 1.5, 'stroke-dasharray': '6 4'});
    el(svg, 'text', {'class': 'qstar-label', x: qx, y: box.t - 9, 'text-anchor': 'middle'},
       'q* = ' + (Number.isInteger(qs) ? qs.toFixed(1) : fmt(qs)) + ' m');
    // Title and legend.
    var total = solver.runs.length;
    el(svg, 'text', {'class': 'title', x: box.l, y: 18, fill: color}, solverLabel(solver.name));
    el(svg, 'text', {x: box.r, y: 18, 'text-anchor': 'end'}, total + ' runs');
    var lx = box.l, ly = 40;
    el(svg, 'rect', {x: lx, y: ly - 10, width: 12, height: 12, fill: color});
    el(svg, 'text', {x: lx + 17, y: ly}, 'success');
    lx += 80;
    el(svg, 'rect', {x: lx, y: ly - 10, width: 12, height: 12, fill: color, 'fill-opacity': 0.3,
                     stroke: color});
    el(svg, 'text', {x: lx + 17, y: ly}, 'failure (not converged or q > q*)');
    lx += 250;
    el(svg, 'rect', {x: lx, y: ly - 10, width: 12, height: 12, fill: NA_COLOR});
    el(svg, 'text', {x: lx + 17, y: ly}, 'no finite q');
  }

  // ----- histograms of Monte Carlo solve times -----------------------------------------------
  var TIME_BINS_PER_DECADE = 8;

  // Shared log-spaced bins over every solver's solve times, edges at 10^(j/B).
  function timeBins(mc) {
    var ts = [], B = TIME_BINS_PER_DECADE;
    mc.solvers.forEach(function (s) {
      s.runs.forEach(function (r) { if (r.time > 0) ts.push(r.time); });
    });
    var jlo = -B, jhi = 0;
    if (ts.length) {
      jlo = Math.floor(B * Math.log10(Math.min.apply(null, ts)) + 1e-9);
      jhi = Math.max(jlo + 1, Math.floor(B * Math.log10(Math.max.apply(null, ts)) + 1e-9) + 1);
    }
    var counts = mc.solvers.map(function (s) {
      var bins = [];
      for (var j = jlo; j < jhi; ++j) bins.push({ok: 0, bad: 0});
      s.runs.forEach(function (r) {
        var j = r.time > 0 ? Math.floor(B * Math.log10(r.time) + 1e-9) : jlo;
        j = Math.max(jlo, Math.min(jhi - 1, j)) - jlo;
        if (r.success) ++bins[j].ok; else ++bins[j].bad;
      });
      return bins;
    });
    var ymax = 1;
    counts.forEach(function (c) { c.forEach(function (b) { ymax = Math.max(ymax, b.ok + b.bad); }); });
    return {jlo: jlo, jhi: jhi, counts: counts, ymax: ymax};
  }

  function drawTimeHistogram(mc, solverIndex, bins, svg) {
    var solver = mc.solvers[solverIndex], W = 570, H = 340, B = TIME_BINS_PER_DECADE;
    var box = {l: 58, t: 66, r: W - 14, b: H - 52};
    sized(svg, W, H);
    var lo = bins.jlo / B, hi = bins.jhi / B;
    var X = function (t) { return box.l + (Math.log10(t) - lo) / (hi - lo) * (box.r - box.l); };
    var countsAxis = countAxis(bins.ymax, box), yt = countsAxis.ticks, Y = countsAxis.y;
    // Ticks at 1, 2 and 5 times each power of ten inside the axis.
    var xt = [];
    for (var d = Math.floor(lo) - 1; d <= Math.ceil(hi); ++d) {
      [1, 2, 5].forEach(function (m) {
        var t = m * Math.pow(10, d), v = Math.log10(t);
        if (v >= lo - 1e-9 && v <= hi + 1e-9) xt.push(t);
      });
    }
    drawAxes(svg, box, X, Y, null, yt, 'solve time (s), logarithmic', 'runs', {yfmt: String});
    var tl = el(svg, 'g', {'class': 'ticks'});
    xt.forEach(function (t) {
      var px = X(t);
      el(tl, 'line', {x1: px, x2: px, y1: box.b, y2: box.b + 4, stroke: '#495057'});
      el(tl, 'text', {x: px, y: box.b + 17, 'text-anchor': 'middle'}, fmt(t));
    });
    var color = solverColor(solver.name);
    var bars = el(svg, 'g', {'class': 'bars'});
    bins.counts[solverIndex].forEach(function (b, j) {
      var t0 = Math.pow(10, (bins.jlo + j) / B), t1 = Math.pow(10, (bins.jlo + j + 1) / B);
      var x0 = X(t0) + 0.75, w = Math.max(1, X(t1) - X(t0) - 1.5);
      var tip = fmt(t0) + '–' + fmt(t1) + ' s: ' + b.ok + ' successes, ' + b.bad + ' failures';
      stackedBar(bars, x0, w, Y, b, color, tip);
    });
    // Percentile markers, labels staggered so that close ones stay readable.
    [['p50', solver.p50], ['p90', solver.p90], ['p99', solver.p99]].forEach(function (p, i) {
      if (p[1] === null || !(p[1] > 0)) return;
      var px = X(p[1]);
      el(svg, 'line', {'class': 'percentile', x1: px, x2: px, y1: box.t, y2: box.b,
                       stroke: '#212529', 'stroke-width': 1.2, 'stroke-dasharray': '5 3'});
      el(svg, 'text', {'class': 'halo', x: px + 3, y: box.t + 12 + 12 * i},
         p[0] + ' ' + fmt(p[1]) + ' s');
    });
    el(svg, 'text', {'class': 'title', x: box.l, y: 18, fill: color}, solverLabel(solver.name));
    el(svg, 'text', {x: box.r, y: 18, 'text-anchor': 'end'}, solver.runs.length + ' runs');
    var lx = box.l, ly = 40;
    el(svg, 'rect', {x: lx, y: ly - 10, width: 12, height: 12, fill: color});
    el(svg, 'text', {x: lx + 17, y: ly}, 'success');
    lx += 80;
    el(svg, 'rect', {x: lx, y: ly - 10, width: 12, height: 12, fill: color, 'fill-opacity': 0.3,
                     stroke: color});
    el(svg, 'text', {x: lx + 17, y: ly}, 'failure (not converged, or not finite)');
  }

  function setupMonteCarlo(mc, section) {
    var bins = timeBins(mc);
    var hists = section.querySelectorAll('svg.time-histogram');
    mc.solvers.forEach(function (s, i) { if (hists[i]) drawTimeHistogram(mc, i, bins, hists[i]); });
  }

  // ----- wiring ------------------------------------------------------------------------------
  function setup(si, game, section) {
    if (game.monte_carlo) setupMonteCarlo(game.monte_carlo, section);
    if (!game.solvers) return;  // Monte Carlo runs only: no (η0, ε) sweep to draw
    var st = drawTopdown(si, game, section.querySelector('svg.topdown'));
    states[si] = st;
    var scatters = section.querySelectorAll('svg.scatter');
    game.solvers.forEach(function (s, i) { if (scatters[i]) drawScatter(st, s, scatters[i]); });
    var bins = histogramBins(game);
    var hists = section.querySelectorAll('svg.histogram');
    game.solvers.forEach(function (s, i) { if (hists[i]) drawHistogram(st, i, bins, hists[i]); });
    st.slider.addEventListener('input', function () { setTime(si, st.slider.value); });
    st.play.addEventListener('click', function () {
      if (st.timer) { stop(st); return; }
      if (st.step >= game.horizon) setTime(si, 0);
      st.play.textContent = '❚❚ pause';
      st.timer = setInterval(function () {
        if (st.step >= game.horizon) { stop(st); return; }
        setTime(si, st.step + 1);
      }, Math.max(40, 1000 * game.dt));
    });
    st.clear.addEventListener('click', function () { clearRun(si); });
    setTime(si, 0);
  }

  function showError(e) {
    var pre = document.createElement('pre');
    pre.className = 'flinq-error';
    pre.textContent = 'report script error: ' + (e && e.stack ? e.stack : e);
    document.querySelector('main').insertBefore(pre, document.querySelector('main').firstChild);
  }

  try {
    var sections = document.querySelectorAll('section.game');
    DATA.games.forEach(function (game, i) { setup(i, game, sections[i]); });
    // Test and link hooks: report.html#t=5 sets every game to step 5;
    // #run=baseline:3 overlays that run.
    var hash = window.location.hash || '';
    var t = /(?:^#|&)t=(\d+)/.exec(hash);
    var run = /(?:^#|&)run=([^:&]+):(\d+)/.exec(hash);
    DATA.games.forEach(function (game, i) {
      if (!states[i]) return;
      if (run) selectRun(i, decodeURIComponent(run[1]), Number(run[2]));
      if (t) setTime(i, Number(t[1]));
    });
    window.flinqSetTime = setTime;
    window.flinqSelectRun = selectRun;
    document.body.setAttribute('data-flinq-ready', '1');
  } catch (e) {
    showError(e);
    throw e;
  }
})();
)js";

}  // namespace

std::string RenderHtmlReport(const std::vector<std::string>& sweep_directories) {
  FLINQ_THROW_UNLESS(!sweep_directories.empty(), "report: no sweep directories given");
  std::set<std::string> used_ids;
  std::vector<Game> games;
  for (const std::string& directory : sweep_directories) {
    games.push_back(ReadGame(directory, used_ids));
  }
  Json data = {{"games", Json::array()}};
  for (const Game& game : games) data["games"].push_back(game.data);

  std::string html =
      "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
      "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n"
      "<title>flinq sweep report";
  if (games.size() == 1) html += ": " + Escape(games.front().name);
  html += "</title>\n<style>" + std::string(kStyle) + "</style>\n</head>\n<body>\n<main>\n";
  html +=
      "<h1>Sensitivity of ILQ game solvers to their line-search parameters</h1>\n"
      "<p class=\"intro\">Each game was solved for many sampled pairs of the <b>initial step "
      "size η0</b> (the first step size tried by the backtracking line search) and the <b>trust "
      "region ε</b> (m; the largest change of the state trajectory allowed in one iteration), "
      "once by the <b style=\"color:var(--baseline)\">baseline</b> (ILQ games on the nonlinear "
      "dynamics) and once by <b style=\"color:var(--flat)\">flat</b> (ILQ games on the "
      "feedback-linearized dynamics, the paper's method), with the same pairs for both. A run's "
      "<b>q</b> (m) is the largest distance, over time, between the players' positions in that "
      "run and in the <b>reference equilibrium</b> of the same solver (computed with small "
      "steps and a tight tolerance). A run <b>succeeds</b> when it converged and q ≤ <b>q*</b>, "
      "the success threshold. The figures follow §VI of the paper: Fig. 2 (pairs coloured by "
      "q) and Figs. 3–5 (histograms of q, baseline left, ours right).</p>\n";
  for (const Game& game : games) {
    if (!game.monte_carlo) continue;
    html +=
        "<p class=\"intro\">A <b>Monte Carlo</b> section shows how robust each solver is to "
        "the starting situation: the game solved from random initial states around its own, "
        "at the game's own η0 and ε, with success rates and solve-time percentiles.</p>\n";
    break;
  }
  if (games.size() > 1) {
    html += "<nav>";
    for (const Game& game : games) {
      html += "<a href=\"#" + game.id + "\">" + Escape(game.name) + "</a>";
    }
    html += "</nav>\n";
  }
  for (std::size_t i = 0; i < games.size(); ++i) html += GameSection(games[i], int(i));
  html += "</main>\n<script type=\"application/json\" id=\"flinq-data\">" + ScriptSafeJson(data) +
          "</script>\n<script>" + std::string(kScript) + "</script>\n</body>\n</html>\n";
  return html;
}

void WriteHtmlReport(const std::vector<std::string>& sweep_directories,
                     const std::string& output_path) {
  // Render first: a malformed directory must not leave a truncated page behind.
  const std::string html = RenderHtmlReport(sweep_directories);
  std::ofstream file(output_path, std::ios::binary | std::ios::trunc);
  FLINQ_THROW_UNLESS(file.good(), output_path << ": cannot write the report");
  file << html;
  file.close();
  FLINQ_THROW_UNLESS(!file.fail(), output_path << ": writing the report failed");
}

}  // namespace flinq
