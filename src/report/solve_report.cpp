// SPDX-License-Identifier: BSD-3-Clause
#include "solve_report.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <utility>

#include "flinq/core/check.hpp"
#include "flinq/io/json_file.hpp"
#include "html_text.hpp"
#include "road.hpp"

namespace flinq::report_detail {
namespace {

/// A number or null, rounded to what a plot can show (6 significant digits).
Json Plotted(const Json& value, const std::string& where) {
  const std::optional<double> v = NumberOrNull(value, where);
  if (!v) return nullptr;
  if (*v == 0.0) return 0.0;
  const double scale = std::pow(10.0, 5 - std::floor(std::log10(std::abs(*v))));
  return std::round(*v * scale) / scale;
}

/// Column `c` of every row (rows[k][c]), as plotted numbers.
Json Column(const Json& rows, std::size_t c, const std::string& where) {
  Json out = Json::array();
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const std::string at = where + "[" + std::to_string(k) + "]";
    FLINQ_THROW_UNLESS(rows[k].is_array() && rows[k].size() > c,
                       at << ": expected an array of at least " << c + 1 << " numbers");
    out.push_back(Plotted(rows[k][c], at + "[" + std::to_string(c) + "]"));
  }
  return out;
}

std::vector<std::string> Names(const Json& player, const char* key, const std::string& where) {
  const Json& names = At(player, key, where);
  FLINQ_THROW_UNLESS(names.is_array(), where << "." << key << ": expected an array of names");
  std::vector<std::string> out;
  for (std::size_t n = 0; n < names.size(); ++n) {
    out.push_back(String(names[n], where + "." + key + "[" + std::to_string(n) + "]"));
  }
  return out;
}

/// The columns of a player's (p_x, p_y) in its state rows: its "position", or, in a file
/// written before results named it, its states px and py.
std::pair<std::size_t, std::size_t> PositionColumns(const Json& player, const std::string& where) {
  if (!player.contains("position")) {
    return NamedPositionColumns(At(player, "state_names", where), where + ".state_names");
  }
  const Json& p = player.at("position");  // Has() would take a null for an absent field
  FLINQ_THROW_UNLESS(!p.is_null(), where << ".position: null: the player's model has no "
                                             "position, so there is no path to draw");
  FLINQ_THROW_UNLESS(
      p.is_array() && p.size() == 2 && p[0].is_number_unsigned() && p[1].is_number_unsigned(),
      where << ".position: expected two state indices, got " << p.dump());
  return {p[0].get<std::size_t>(), p[1].get<std::size_t>()};
}

}  // namespace

Json IterationLog(const Json& result, int players, const std::string& file) {
  Json iteration = Json::array(), step = Json::array(), change = Json::array();
  Json costs = Json::array(), stationarity = nullptr;
  for (int i = 0; i < players; ++i) costs.push_back(Json::array());
  const Json& log = Has(result, "log") ? result.at("log") : Json::array();
  FLINQ_THROW_UNLESS(log.is_array(), file << ": log: expected an array");
  for (std::size_t n = 0; n < log.size(); ++n) {
    const std::string where = file + ": log[" + std::to_string(n) + "]";
    const Json& entry = log[n];
    iteration.push_back(Integer(At(entry, "iteration", where), where + ".iteration"));
    const Json& c = At(entry, "costs", where);
    FLINQ_THROW_UNLESS(
        c.is_array() && int(c.size()) == players,
        where << ".costs: expected one cost for each of the " << players << " players");
    for (int i = 0; i < players; ++i) {
      costs[i].push_back(Plotted(c[i], where + ".costs[" + std::to_string(i) + "]"));
    }
    step.push_back(Has(entry, "step") ? Plotted(entry.at("step"), where + ".step") : Json());
    change.push_back(Has(entry, "change") ? Plotted(entry.at("change"), where + ".change")
                                          : Json());
    if (!Has(entry, "stationarity")) continue;
    const Json& s = entry.at("stationarity");
    const Json per_player = s.is_array() ? s : Json::array({s});
    if (stationarity.is_null()) {
      stationarity = Json::array();
      for (std::size_t i = 0; i < per_player.size(); ++i) {
        stationarity.push_back(Json::array());
        for (std::size_t m = 0; m < n; ++m) stationarity[i].push_back(nullptr);
      }
    }
    FLINQ_THROW_UNLESS(per_player.size() == stationarity.size(),
                       where << ".stationarity: expected " << stationarity.size()
                             << " numbers as in the entries before");
    for (std::size_t i = 0; i < per_player.size(); ++i) {
      stationarity[i].push_back(
          Plotted(per_player[i], where + ".stationarity[" + std::to_string(i) + "]"));
    }
  }
  if (!stationarity.is_null()) {  // entries without it, after the first with it
    for (Json& series : stationarity) {
      while (series.size() < iteration.size()) series.push_back(nullptr);
    }
  }
  return {{"iteration", iteration},
          {"costs", costs},
          {"step", step},
          {"change", change},
          {"stationarity", stationarity}};
}

ResultFile ReadResult(const std::string& path, int expected_players, const char* source) {
  const Json result = io::ReadJsonFile(path);
  ResultFile r;
  r.file = path;
  r.scenario = String(At(result, "scenario", path), path + ": scenario");
  r.source = Has(result, "source") ? String(result.at("source"), path + ": source") : "";
  r.road = CarriedRoad(result, path);
  r.solver = String(At(result, "solver", path), path + ": solver");
  r.status = String(At(result, "status", path), path + ": status");
  if (Has(result, "message")) r.message = String(result.at("message"), path + ": message");
  if (Has(result, "certificate")) {
    r.certificate = String(At(result.at("certificate"), "status", path + ": certificate"),
                           path + ": certificate.status");
  }
  r.iterations = Integer(At(result, "iterations", path), path + ": iterations");
  r.dt = FiniteNumber(At(result, "dt", path), path + ": dt");
  FLINQ_THROW_UNLESS(r.dt > 0.0, path << ": dt: must be positive, got " << r.dt);
  r.horizon = Integer(At(result, "horizon", path), path + ": horizon");
  FLINQ_THROW_UNLESS(r.horizon >= 1, path << ": horizon: must be at least 1");
  r.time = OptionalNumber(result, "solve_time_s", path);
  r.minimum_distance = OptionalNumber(result, "minimum_distance", path);
  if (Has(result, "options")) {
    const Json& options = result.at("options");
    const std::string where = path + ": options";
    r.eta0 = OptionalNumber(options, "eta0", where);
    r.epsilon = OptionalNumber(options, "epsilon", where);
    r.tolerance = OptionalNumber(options, "tolerance", where);
  }
  const Json& players = At(result, "players", path);
  FLINQ_THROW_UNLESS(players.is_array() && !players.empty(),
                     path << ": players: expected a non-empty array");
  FLINQ_THROW_UNLESS(
      expected_players < 0 || int(players.size()) == expected_players,
      path << ": players: expected " << expected_players << " players as in " << source);
  Json positions = Json::array(), speeds = Json::array(), inputs = Json::array();
  for (std::size_t i = 0; i < players.size(); ++i) {
    const std::string where = path + ": players[" + std::to_string(i) + "]";
    const Json& player = players[i];
    r.players.push_back(String(At(player, "name", where), where + ".name"));
    r.costs.push_back(Has(player, "cost") ? NumberOrNull(player.at("cost"), where + ".cost")
                                          : std::nullopt);
    const Json& states = At(player, "states", where);
    const std::string states_where = where + ".states";
    FLINQ_THROW_UNLESS(states.is_array() && !states.empty(),
                       states_where << ": expected a non-empty array of state rows");
    const auto [x, y] = PositionColumns(player, where);
    Json path_points = Json::array();
    for (std::size_t k = 0; k < states.size(); ++k) {
      path_points.push_back(
          PointAt(states[k], x, y, "state", states_where + "[" + std::to_string(k) + "]"));
    }
    positions.push_back(std::move(path_points));
    // Speed and inputs are optional: a reference in a sweep directory needs only positions.
    Json speed = nullptr, input = {{"names", Json::array()}, {"values", Json::array()}};
    if (Has(player, "state_names")) {
      const std::vector<std::string> names = Names(player, "state_names", where);
      const auto v = std::find(names.begin(), names.end(), "v");
      if (v != names.end()) speed = Column(states, v - names.begin(), states_where);
    }
    if (Has(player, "input_names") && Has(player, "controls")) {
      const std::vector<std::string> names = Names(player, "input_names", where);
      const Json& controls = player.at("controls");
      FLINQ_THROW_UNLESS(controls.is_array(), where << ".controls: expected an array of rows");
      for (std::size_t j = 0; j < names.size(); ++j) {
        input["names"].push_back(names[j]);
        input["values"].push_back(Column(controls, j, where + ".controls"));
      }
    }
    speeds.push_back(std::move(speed));
    inputs.push_back(std::move(input));
  }
  r.data = {{"file", path},
            {"solver", r.solver},
            {"status", r.status},
            {"iterations", r.iterations},
            {"positions", std::move(positions)},
            {"speeds", std::move(speeds)},
            {"inputs", std::move(inputs)},
            {"log", IterationLog(result, static_cast<int>(players.size()), path)}};
  return r;
}

std::vector<SolveGroup> GroupResults(std::vector<ResultFile> results,
                                     const GeometryLookup& geometry,
                                     std::set<std::string>& used_ids) {
  std::vector<SolveGroup> groups;
  for (ResultFile& r : results) {
    auto group = std::find_if(groups.begin(), groups.end(), [&](const SolveGroup& g) {
      return g.name == r.scenario && g.source == r.source;
    });
    if (group == groups.end()) {
      SolveGroup g;
      g.name = r.scenario;
      g.source = r.source;
      g.id = SectionId(r.scenario, used_ids);
      g.dt = r.dt;
      g.horizon = r.horizon;
      g.players = r.players;
      g.lanes.assign(r.players.size(), "");
      groups.push_back(std::move(g));
      group = groups.end() - 1;
    }
    const ResultFile& first = group->results.empty() ? r : group->results.front();
    FLINQ_THROW_UNLESS(r.players == group->players && r.horizon == group->horizon &&
                           std::abs(r.dt - group->dt) < 1e-12,
                       r.file << ": another game than " << first.file << " (scenario \""
                              << r.scenario << "\"): players, dt or horizon differ");
    group->results.push_back(std::move(r));
  }
  for (SolveGroup& g : groups) {
    const SceneGeometry scene = Road(g.results.front().road, g.name, g.source, geometry);
    g.geometry_note = scene.unavailable;
    g.description = scene.description;
    const Json polylines = PolylinesData(scene);
    if (scene.lanes.size() == g.lanes.size()) g.lanes = scene.lanes;
    // Labels: the solver, and the file when one game has two results of one solver.
    std::map<std::string, int> per_solver;
    for (const ResultFile& r : g.results) ++per_solver[r.solver];
    Json labelled = Json::array();
    for (const ResultFile& r : g.results) {
      Json data = r.data;
      data["label"] = per_solver[r.solver] > 1 ? r.solver + " (" + r.file + ")" : r.solver;
      labelled.push_back(std::move(data));
    }
    Json players = Json::array();
    for (std::size_t i = 0; i < g.players.size(); ++i) {
      players.push_back({{"name", g.players[i]}, {"lane", g.lanes[i]}});
    }
    g.data = {{"kind", "solve"},
              {"name", g.name},
              {"id", g.id},
              {"dt", g.dt},
              {"horizon", g.horizon},
              {"players", players},
              {"polylines", polylines},
              {"results", labelled}};
  }
  return groups;
}

std::string SolveSection(const SolveGroup& g, int index) {
  std::string html = "<section class=\"game solve\" id=\"" + g.id + "\" data-index=\"" +
                     std::to_string(index) + "\">\n<h2>" + Escape(g.name) +
                     " <small>(single solves)</small></h2>\n";
  if (!g.description.empty()) {
    html += "<p class=\"description\">" + Escape(g.description) + "</p>\n";
  }
  html += "<ul class=\"meta\">\n<li><b>scenario</b> " +
          (g.source.empty() ? std::string(kDash) : Escape(g.source)) + "</li>\n<li><b>players</b> ";
  for (std::size_t i = 0; i < g.players.size(); ++i) {
    html += (i ? ", " : "") + std::string("<span class=\"player\">") + Escape(g.players[i]) +
            "</span>" + (g.lanes[i].empty() ? "" : " (lane " + Escape(g.lanes[i]) + ")");
  }
  html += "</li>\n<li><b>time grid</b> " + std::to_string(g.horizon) + " steps of " + Short(g.dt) +
          " s (" + Short(g.horizon * g.dt) + " s)</li>\n</ul>\n";
  if (!g.geometry_note.empty()) {
    html += "<p class=\"warning\">Lanes not shown: " + Escape(g.geometry_note) + ".</p>\n";
  }
  html +=
      "<table class=\"summary solves\">\n<thead>\n<tr><th class=\"left\">result</th>"
      "<th>status</th><th>iterations</th><th>solve time (s)</th><th>settings</th>"
      "<th>closest<br>approach (m)</th>";
  for (const std::string& player : g.players) html += "<th>cost of<br>" + Escape(player) + "</th>";
  html += "</tr>\n</thead>\n<tbody>\n";
  for (const ResultFile& r : g.results) {
    const std::string settings = SettingsText(r.eta0, r.epsilon, r.tolerance, "<br>");
    // A converged solve the certificate refuted is not good: say so beside the status.
    const bool good =
        r.status == "converged" && (r.certificate.empty() || r.certificate == "certified");
    const std::string certificate =
        r.certificate.empty() ? ""
                              : "<br><small>certificate: " + Escape(r.certificate) + "</small>";
    html += "<tr class=\"" + SolverClass(r.solver) + "\"><th class=\"left\"><span " +
            "class=\"swatch\"></span>" + SolverTitle(r.solver) + "<br><small class=\"file\">" +
            Escape(r.file) + "</small></th><td class=\"" + (good ? "status-ok" : "status-bad") +
            "\">" + Escape(r.status) + certificate + "</td><td>" + std::to_string(r.iterations) +
            "</td><td>" + FixedOrDash(r.time, 3) + "</td><td class=\"settings\">" +
            (settings.empty() ? std::string(kDash) : settings) + "</td><td>" +
            FixedOrDash(r.minimum_distance, 2) + "</td>";
    for (const std::optional<double>& cost : r.costs)
      html += "<td>" + FixedOrDash(cost, 3) + "</td>";
    html += "</tr>\n";
  }
  html += "</tbody>\n</table>\n";
  html +=
      "<h3>Trajectories, top-down</h3>\n<div class=\"row\">\n<figure class=\"td\">\n"
      "<svg class=\"topdown\" role=\"img\" aria-label=\"top-down view\"></svg>\n"
      "<div class=\"controls\"><button class=\"play\" type=\"button\">▶ play</button>"
      "<input type=\"range\" class=\"time-slider\" min=\"0\" max=\"" +
      std::to_string(g.horizon) +
      "\" step=\"1\" value=\"0\" aria-label=\"time step\">"
      "<span class=\"time-label\">t = 0.0 s</span></div>\n</figure>\n"
      "<div class=\"side\">\n<svg class=\"speed\" role=\"img\" aria-label=\"speed over time\">"
      "</svg>\n<svg class=\"distance\" role=\"img\" aria-label=\"distance between players\">"
      "</svg>\n</div>\n</div>\n"
      "<p class=\"note\">Each player's trajectory in each result (line styles in the legend); "
      "the markers and the dashed cursor in the plots show time t. Drag the slider or press "
      "play.</p>\n<h3>Inputs over time</h3>\n<div class=\"row plots inputs\"></div>\n"
      "<h3>Convergence over iterations</h3>\n<div class=\"row plots convergence\"></div>\n"
      "<p class=\"note\">Per iteration: each player's cost, the step size the line search "
      "accepted, the largest change of the state trajectory, and the stationarity when the "
      "solver recorded it; logarithmic axes where every value is positive.</p>\n";
  return html + "</section>\n";
}

}  // namespace flinq::report_detail
