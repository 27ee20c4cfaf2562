// SPDX-License-Identifier: BSD-3-Clause
// Reading a result file of `flinq solve -o` (docs/results.md) back into its equilibrium, each
// problem named by the file and its JSON path.
#include <cmath>
#include <nlohmann/json.hpp>

#include "flinq/core/check.hpp"
#include "flinq/io/text_file.hpp"
#include "flinq/mpc/simulate.hpp"

namespace flinq::mpc {
namespace {

using Json = nlohmann::json;

/// No result file nests deeper than a few levels; deeper input is refused while parsing.
constexpr int kMaxDepth = 16;

Json Parse(const std::string& path) {
  const std::string text = io::ReadTextFile(path);
  try {
    return Json::parse(text, [&path](int depth, Json::parse_event_t, Json&) {
      FLINQ_THROW_UNLESS(depth <= kMaxDepth,
                         path << ": nested deeper than " << kMaxDepth << " levels");
      return true;
    });
  } catch (const Json::exception& e) {
    FLINQ_THROW_UNLESS(false, path << ": not valid JSON: " << e.what());
  }
  return {};
}

/// Field access that names "file: json.path" in every message.
class Reader {
 public:
  explicit Reader(std::string file) : file_(std::move(file)) {}

  const Json& At(const Json& object, const std::string& key, const std::string& where) const {
    FLINQ_THROW_UNLESS(object.is_object(), file_ << ": " << where << ": expected an object");
    const auto it = object.find(key);
    FLINQ_THROW_UNLESS(it != object.end(), file_ << ": " << Join(where, key) << ": missing");
    return *it;
  }
  std::string String(const Json& object, const std::string& key, const std::string& where) const {
    const Json& v = At(object, key, where);
    FLINQ_THROW_UNLESS(v.is_string(), file_ << ": " << Join(where, key) << ": expected a string");
    return v.get<std::string>();
  }
  double Number(const Json& object, const std::string& key, const std::string& where) const {
    const Json& v = At(object, key, where);
    FLINQ_THROW_UNLESS(
        v.is_number() && std::isfinite(v.get<double>()),
        file_ << ": " << Join(where, key) << ": expected a finite number, got " << v.dump());
    return v.get<double>();
  }
  std::vector<std::string> Names(const Json& object, const std::string& key,
                                 const std::string& where) const {
    const Json& v = At(object, key, where);
    FLINQ_THROW_UNLESS(v.is_array() && !v.empty(),
                       file_ << ": " << Join(where, key) << ": expected a non-empty array");
    std::vector<std::string> names;
    for (std::size_t n = 0; n < v.size(); ++n) {
      FLINQ_THROW_UNLESS(v[n].is_string(),
                         file_ << ": " << Join(where, key) << "[" << n << "]: expected a name");
      names.push_back(v[n].get<std::string>());
    }
    return names;
  }
  /// `rows` (`count` arrays of `width` numbers) into out(offset + r, k) = rows[k][r].
  void Rows(const Json& object, const std::string& key, const std::string& where, int count,
            int width, int offset, Matrix& out) const {
    const std::string at = Join(where, key);
    const Json& rows = At(object, key, where);
    FLINQ_THROW_UNLESS(rows.is_array() && int(rows.size()) == count,
                       file_ << ": " << at << ": expected " << count << " rows, got "
                             << (rows.is_array() ? rows.size() : 0));
    for (int k = 0; k < count; ++k)
      Row(rows[k], at + "[" + std::to_string(k) + "]", width, offset, out.col(k));
  }
  void Row(const Json& row, const std::string& at, int width, int offset,
           Eigen::Ref<Vector> out) const {
    FLINQ_THROW_UNLESS(row.is_array() && int(row.size()) == width,
                       file_ << ": " << at << ": expected " << width << " numbers, got "
                             << (row.is_array() ? row.size() : 0));
    for (int r = 0; r < width; ++r) {
      FLINQ_THROW_UNLESS(
          row[r].is_number() && std::isfinite(row[r].get<double>()),
          file_ << ": " << at << "[" << r << "]: expected a finite number, got " << row[r].dump());
      out(offset + r) = row[r].get<double>();
    }
  }

 private:
  static std::string Join(const std::string& where, const std::string& key) {
    return where.empty() ? key : where + "." + key;
  }
  std::string file_;
};

int Total(const std::vector<std::vector<std::string>>& names) {
  int n = 0;
  for (const auto& v : names) n += static_cast<int>(v.size());
  return n;
}

}  // namespace

SavedSolve ReadSavedSolve(const std::string& path) {
  const Json root = Parse(path);
  const Reader read(path);
  FLINQ_THROW_UNLESS(root.is_object(), path << ": expected a JSON object");
  const Json& format = read.At(root, "format", "");
  FLINQ_THROW_UNLESS(format == "flinq-result",
                     path << ": format: expected \"flinq-result\" (a result file of `flinq solve "
                             "-o`), got "
                          << format.dump());
  FLINQ_THROW_UNLESS(read.At(root, "format_version", "") == 1,
                     path << ": format_version: expected 1");
  SavedSolve s;
  s.path = path;
  s.scenario = read.String(root, "scenario", "");
  s.source = read.String(root, "source", "");
  const std::string solver = read.String(root, "solver", "");
  FLINQ_THROW_UNLESS(
      solver == "baseline" || solver == "flat",
      path << ": solver: expected \"baseline\" or \"flat\", got \"" << solver << "\"");
  s.solver = ParseSolverKind(solver);
  const bool flat = s.solver == SolverKind::kFlat;
  const std::string coordinates = read.String(root, "coordinates", "");
  FLINQ_THROW_UNLESS(coordinates == (flat ? "xi_z" : "x_u"),
                     path << ": coordinates: expected \"" << (flat ? "xi_z" : "x_u")
                          << "\" for the " << solver << " solver, got \"" << coordinates << "\"");
  s.dt = read.Number(root, "dt", "");
  FLINQ_THROW_UNLESS(s.dt > 0.0, path << ": dt: must be positive, got " << s.dt);
  s.initial_time = read.Number(root, "initial_time", "");
  const Json& horizon = read.At(root, "horizon", "");
  FLINQ_THROW_UNLESS(horizon.is_number_integer() && horizon.get<int>() >= 1,
                     path << ": horizon: expected an integer >= 1, got " << horizon.dump());
  s.horizon = horizon.get<int>();
  const int K = s.horizon;

  const Json& players = read.At(root, "players", "");
  FLINQ_THROW_UNLESS(players.is_array() && !players.empty(),
                     path << ": players: expected a non-empty array");
  std::vector<std::vector<std::string>> solver_states, solver_inputs;
  for (std::size_t i = 0; i < players.size(); ++i) {
    const std::string where = "players[" + std::to_string(i) + "]";
    s.players.push_back(read.String(players[i], "name", where));
    s.state_names.push_back(read.Names(players[i], "state_names", where));
    s.input_names.push_back(read.Names(players[i], "input_names", where));
    solver_states.push_back(flat ? read.Names(players[i], "flat_state_names", where)
                                 : s.state_names.back());
    solver_inputs.push_back(flat ? read.Names(players[i], "flat_input_names", where)
                                 : s.input_names.back());
  }
  const int nx = Total(s.state_names), nu = Total(s.input_names);
  const int ns = Total(solver_states), nv = Total(solver_inputs);
  s.states.resize(nx, K + 1);
  s.controls.resize(nu, K);
  s.solver_states.resize(ns, K + 1);
  s.solver_controls.resize(nv, K);
  s.P.assign(K, Matrix::Zero(nv, ns));
  s.alpha.resize(nv, K);
  int x_offset = 0, u_offset = 0, s_offset = 0, v_offset = 0;
  for (std::size_t i = 0; i < players.size(); ++i) {
    const Json& player = players[i];
    const std::string where = "players[" + std::to_string(i) + "]";
    const int n = int(s.state_names[i].size()), m = int(s.input_names[i].size());
    const int n_s = int(solver_states[i].size()), m_v = int(solver_inputs[i].size());
    read.Rows(player, "states", where, K + 1, n, x_offset, s.states);
    read.Rows(player, "controls", where, K, m, u_offset, s.controls);
    if (flat) {
      read.Rows(player, "flat_states", where, K + 1, n_s, s_offset, s.solver_states);
      read.Rows(player, "flat_controls", where, K, m_v, v_offset, s.solver_controls);
    }
    FLINQ_THROW_UNLESS(player.contains("strategy"),
                       path << ": " << where
                            << ".strategy: missing (the solve failed before its first LQ step: "
                               "there is no strategy to execute)");
    const Json& strategy = read.At(player, "strategy", where);
    const std::string at = where + ".strategy";
    read.Rows(strategy, "alpha", at, K, m_v, v_offset, s.alpha);
    const Json& gains = read.At(strategy, "P", at);
    FLINQ_THROW_UNLESS(gains.is_array() && int(gains.size()) == K,
                       path << ": " << at << ".P: expected " << K << " gains (one per step)");
    for (int k = 0; k < K; ++k) {
      const std::string gain_at = at + ".P[" + std::to_string(k) + "]";
      FLINQ_THROW_UNLESS(gains[k].is_array() && int(gains[k].size()) == m_v,
                         path << ": " << gain_at << ": expected " << m_v << " rows (the inputs of "
                              << s.players[i] << "), got "
                              << (gains[k].is_array() ? gains[k].size() : 0));
      Matrix transposed(ns, m_v);
      for (int r = 0; r < m_v; ++r) {
        read.Row(gains[k][r], gain_at + "[" + std::to_string(r) + "]", ns, 0, transposed.col(r));
      }
      s.P[k].middleRows(v_offset, m_v) = transposed.transpose();
    }
    x_offset += n;
    u_offset += m;
    s_offset += n_s;
    v_offset += m_v;
  }
  if (!flat) {
    s.solver_states = s.states;
    s.solver_controls = s.controls;
  }
  return s;
}

void CheckSameGame(const Scenario& scenario, const SavedSolve& saved) {
  const GameProblem& game = *scenario.baseline;
  const std::string file = saved.path;
  const std::string other = " as the game " + scenario.source + " has";
  FLINQ_THROW_UNLESS(scenario.name == saved.scenario,
                     file << ": scenario: \"" << saved.scenario << "\", but " << scenario.source
                          << " is the game \"" << scenario.name << "\"");
  FLINQ_THROW_UNLESS(scenario.players.size() == saved.players.size(),
                     file << ": players: expected " << scenario.players.size() << other);
  for (std::size_t i = 0; i < saved.players.size(); ++i) {
    const ScenarioPlayer& p = scenario.players[i];
    const std::string where = file + ": players[" + std::to_string(i) + "]";
    FLINQ_THROW_UNLESS(p.name == saved.players[i],
                       where << ".name: expected \"" << p.name << "\"" << other);
    FLINQ_THROW_UNLESS(p.state_names == saved.state_names[i],
                       where << ".state_names: expected the states of " << p.model << other);
    FLINQ_THROW_UNLESS(p.input_names == saved.input_names[i],
                       where << ".input_names: expected the inputs of " << p.model << other);
  }
  FLINQ_THROW_UNLESS(std::abs(game.dt() - saved.dt) <= 1e-12 * game.dt(),
                     file << ": dt: " << saved.dt << ", expected " << game.dt() << other);
  FLINQ_THROW_UNLESS(game.horizon == saved.horizon, file << ": horizon: " << saved.horizon
                                                         << ", expected " << game.horizon << other);
  FLINQ_THROW_UNLESS(std::abs(game.initial_time - saved.initial_time) <= 1e-9,
                     file << ": initial_time: " << saved.initial_time << ", expected "
                          << game.initial_time << other);
  const double offset = (saved.states.col(0) - game.initial_state).cwiseAbs().maxCoeff();
  FLINQ_THROW_UNLESS(offset <= 1e-9 * std::max(1.0, game.initial_state.cwiseAbs().maxCoeff()),
                     file << ": players[*].states[0]: the saved first state differs from the "
                             "initial state of "
                          << scenario.source << " by " << offset);
  if (saved.solver == SolverKind::kFlat) {
    FLINQ_THROW_UNLESS(scenario.flat.problem != nullptr,
                       file << ": solver: flat, but the flat game of " << scenario.source
                            << " is unavailable: " << scenario.flat_unavailable);
    const GameDims& d = scenario.flat.problem->dims();
    FLINQ_THROW_UNLESS(
        d.nx() == saved.solver_states.rows() && d.nu() == saved.solver_controls.rows(),
        file << ": players[*].flat_states, flat_controls: expected " << d.nx()
             << " flat states and " << d.nu() << " flat inputs" << other);
  }
}

}  // namespace flinq::mpc
