// SPDX-License-Identifier: BSD-3-Clause
#include "closed_loop_report.hpp"

#include <algorithm>

#include "flinq/core/check.hpp"
#include "flinq/io/json_file.hpp"
#include "html_text.hpp"
#include "road.hpp"

namespace flinq::report_detail {
namespace {

constexpr const char* kFormat = "flinq-mpc-1";

/// Row offsets of each player's p_x and p_y in the joint state, from the players' state names.
std::vector<std::pair<std::size_t, std::size_t>> PositionRows(const Json& players,
                                                               const std::string& where) {
  std::vector<std::pair<std::size_t, std::size_t>> rows;
  std::size_t offset = 0;
  for (std::size_t i = 0; i < players.size(); ++i) {
    const std::string player = where + "players[" + std::to_string(i) + "]";
    const std::string at = player + ".states";
    const Json& names = At(players[i], "states", player);
    const auto [x, y] = NamedPositionColumns(names, at);
    rows.emplace_back(offset + x, offset + y);
    offset += names.size();
  }
  return rows;
}

/// positions[player][k] of the joint states states[k].
Json Positions(const Json& states, const std::vector<std::pair<std::size_t, std::size_t>>& rows,
               const std::string& where) {
  FLINQ_THROW_UNLESS(states.is_array() && !states.empty(),
                     where << ": expected a non-empty array of states");
  Json positions = Json::array();
  for (const auto& [x, y] : rows) {
    Json path = Json::array();
    for (std::size_t k = 0; k < states.size(); ++k) {
      path.push_back(PointAt(states[k], x, y, "joint state", where + "[" + std::to_string(k) + "]"));
    }
    positions.push_back(std::move(path));
  }
  return positions;
}

/// plan[player][j] from planned_positions[j][player] ([p_x, p_y]).
Json Plan(const Json& planned, std::size_t players, const std::string& where) {
  FLINQ_THROW_UNLESS(planned.is_array(), where << ": expected an array of steps");
  Json plan = Json::array();
  for (std::size_t i = 0; i < players; ++i) plan.push_back(Json::array());
  for (std::size_t j = 0; j < planned.size(); ++j) {
    const std::string at = where + "[" + std::to_string(j) + "]";
    FLINQ_THROW_UNLESS(planned[j].is_array() && planned[j].size() == players,
                       at << ": expected one position per each of the " << players << " players");
    for (std::size_t i = 0; i < players; ++i) {
      plan[i].push_back(Point(planned[j][i], at + "[" + std::to_string(i) + "]"));
    }
  }
  return plan;
}

Json Replans(const Json& run, std::size_t players, const std::string& where) {
  const Json& replans = At(run, "replans", where);
  FLINQ_THROW_UNLESS(replans.is_array(), where << ".replans: expected an array");
  Json out = Json::array();
  for (std::size_t r = 0; r < replans.size(); ++r) {
    const std::string at = where + ".replans[" + std::to_string(r) + "]";
    const Json& replan = replans[r];
    Json entry = {
        {"step", Integer(At(replan, "step", at), at + ".step")},
        {"t", FiniteNumber(At(replan, "t", at), at + ".t")},
        {"latency_ms", OrNull(NumberOrNull(At(replan, "latency_ms", at), at + ".latency_ms"))},
        {"iterations", Integer(At(replan, "iterations", at), at + ".iterations")},
        {"status", String(At(replan, "status", at), at + ".status")},
        {"deadline_met",
         At(replan, "deadline_met", at).is_boolean() && replan.at("deadline_met").get<bool>()},
        {"plan", nullptr}};
    if (Has(replan, "planned_positions")) {
      entry["plan"] = Plan(replan.at("planned_positions"), players, at + ".planned_positions");
    }
    out.push_back(std::move(entry));
  }
  return out;
}

std::string Number(const Json& value, int decimals) {
  return value.is_number() ? Fixed(value.get<double>(), decimals) : std::string(kDash);
}

}  // namespace

Json ReadIfClosedLoop(const std::string& path) {
  Json file = io::ReadJsonFile(path);
  if (file.is_object() && file.contains("format") && file.at("format") == kFormat) return file;
  return nullptr;
}

ClosedLoopGroup ReadClosedLoop(const std::string& path, const Json& file,
                               const GeometryLookup& geometry, std::set<std::string>& used_ids) {
  const std::string where = path + ": ";
  ClosedLoopGroup g;
  g.file = path;
  g.name = String(At(file, "scenario", path), where + "scenario");
  g.source = Has(file, "source") ? String(file.at("source"), where + "source") : "";
  g.id = SectionId(g.name + "-closed-loop", used_ids);
  const double dt = FiniteNumber(At(file, "dt", path), where + "dt");
  FLINQ_THROW_UNLESS(dt > 0.0, where << "dt: must be positive, got " << dt);
  const Json& players = At(file, "players", path);
  FLINQ_THROW_UNLESS(players.is_array() && !players.empty(),
                     where << "players: expected a non-empty array");
  const auto rows = PositionRows(players, where);
  g.summary = At(file, "summary", path);

  Json runs = Json::array(), latencies = Json::array();
  const Json& file_runs = At(file, "runs", path);
  FLINQ_THROW_UNLESS(file_runs.is_array() && !file_runs.empty(),
                     where << "runs: expected a non-empty array");
  int steps = 0;
  for (std::size_t r = 0; r < file_runs.size(); ++r) {
    const std::string at = where + "runs[" + std::to_string(r) + "]";
    const Json& run = file_runs[r];
    Json positions = Positions(At(run, "states", at), rows, at + ".states");
    steps = std::max(steps, static_cast<int>(positions[0].size()) - 1);
    Json replans = Replans(run, players.size(), at);
    for (std::size_t p = 1; p < replans.size(); ++p) latencies.push_back(replans[p]["latency_ms"]);
    runs.push_back(
        {{"index", Integer(At(run, "index", at), at + ".index")},
         {"aborted", At(run, "aborted", at).is_boolean() && run.at("aborted").get<bool>()},
         {"positions", std::move(positions)},
         {"replans", std::move(replans)}});
  }

  Json player_data = Json::array();
  std::vector<std::string> lanes(players.size());
  const SceneGeometry scene = Road(CarriedRoad(file, path), g.name, g.source, geometry);
  g.geometry_note = scene.unavailable;
  g.description = scene.description;
  const Json polylines = PolylinesData(scene);
  if (scene.lanes.size() == lanes.size()) lanes = scene.lanes;
  for (std::size_t i = 0; i < players.size(); ++i) {
    const std::string at = where + "players[" + std::to_string(i) + "]";
    player_data.push_back(
        {{"name", String(At(players[i], "name", at), at + ".name")}, {"lane", lanes[i]}});
  }
  const Json& budget = At(file, "budget_ms", path);
  g.data = {{"kind", "closed_loop"},
            {"name", g.name},
            {"id", g.id},
            {"file", path},
            {"dt", dt},
            {"steps", steps},
            {"budget_ms", budget.is_number() ? budget : Json()},
            {"players", std::move(player_data)},
            {"polylines", polylines},
            {"runs", std::move(runs)},
            {"latencies", std::move(latencies)}};
  return g;
}

std::string ClosedLoopSection(const ClosedLoopGroup& g, int index) {
  const Json& data = g.data;
  const Json& s = g.summary;
  const Json& latency = Has(s, "latency_ms") ? s.at("latency_ms") : Json::object();
  const auto value = [](const Json& object, const char* key) {
    return object.is_object() && object.contains(key) ? object.at(key) : Json();
  };
  std::string html = "<section class=\"game closed-loop\" id=\"" + g.id + "\" data-index=\"" +
                     std::to_string(index) + "\">\n<h2>" + Escape(g.name) +
                     " <small>(closed loop)</small></h2>\n";
  if (!g.description.empty())
    html += "<p class=\"description\">" + Escape(g.description) + "</p>\n";
  html += "<ul class=\"meta\">\n<li><b>file</b> " + Escape(g.file) + "</li>\n<li><b>scenario</b> " +
          (g.source.empty() ? std::string(kDash) : Escape(g.source)) +
          "</li>\n<li><b>time grid</b> " + std::to_string(data.at("steps").get<int>()) +
          " steps of " + Short(data.at("dt").get<double>()) + " s</li>\n<li><b>budget</b> " +
          (data.at("budget_ms").is_number()
               ? Short(data.at("budget_ms").get<double>()) + " ms per replan"
               : std::string("none")) +
          "</li>\n</ul>\n";
  if (!g.geometry_note.empty()) {
    html += "<p class=\"warning\">Lanes not shown: " + Escape(g.geometry_note) + ".</p>\n";
  }
  html +=
      "<table class=\"summary closed-loop-summary\">\n<thead>\n<tr><th>runs</th><th>replans</th>"
      "<th>deadline<br>misses</th><th>fallbacks</th><th>latency p50 / p90 / p99 / max (ms)</th>"
      "<th>closest<br>approach (m)</th></tr>\n</thead>\n<tbody>\n<tr><td>" +
      Number(value(s, "runs"), 0) + "</td><td>" + Number(value(s, "replans"), 0) + "</td><td>" +
      Number(value(s, "deadline_misses"), 0) + "</td><td>" + Number(value(s, "fallbacks"), 0) +
      "</td><td>" + Number(value(latency, "p50"), 2) + " / " + Number(value(latency, "p90"), 2) +
      " / " + Number(value(latency, "p99"), 2) + " / " + Number(value(latency, "max"), 2) +
      "</td><td>" + Number(value(s, "minimum_distance_m"), 2) + "</td></tr>\n</tbody>\n</table>\n";
  html +=
      "<h3>The loop, top-down</h3>\n<div class=\"row\">\n<figure class=\"td\">\n"
      "<svg class=\"topdown\" role=\"img\" aria-label=\"top-down view of the closed loop\"></svg>\n"
      "<div class=\"controls\"><button class=\"play\" type=\"button\">▶ play</button>"
      "<input type=\"range\" class=\"time-slider\" min=\"0\" max=\"" +
      std::to_string(data.at("steps").get<int>()) +
      "\" step=\"1\" value=\"0\" aria-label=\"time step\">"
      "<span class=\"time-label\">t = 0.0 s</span>"
      "<select class=\"run-select\" aria-label=\"run\"></select></div>\n</figure>\n"
      "<div class=\"side\">\n<p class=\"replan-info\"></p>\n"
      "<svg class=\"latency-histogram\" role=\"img\" aria-label=\"replan latency "
      "histogram\"></svg>\n"
      "<div class=\"timeline\">"
      "<svg class=\"timeline-latency\" role=\"img\" aria-label=\"latency per replan\"></svg>"
      "<svg class=\"timeline-iterations\" role=\"img\" aria-label=\"iterations per replan\"></svg>"
      "</div>\n</div>\n</div>\n"
      "<p class=\"note\">Solid: the path executed so far on the true dynamics; dashed: the "
      "horizon planned at the latest replan, from where it started; faint: the whole executed "
      "path. Drag the slider or press play. The histogram shows every replan after the first, "
      "of all runs, against the budget; the timelines one point per replan of the selected run "
      "(the first, cold plan included), coloured by its status, a missed deadline ringed in "
      "red.</p>\n";
  return html + "</section>\n";
}

}  // namespace flinq::report_detail
