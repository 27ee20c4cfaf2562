// SPDX-License-Identifier: BSD-3-Clause
#include "road.hpp"

#include "flinq/core/check.hpp"

namespace flinq::report_detail {

std::optional<SceneGeometry> CarriedRoad(const Json& result, const std::string& path) {
  if (!Has(result, "polylines")) return std::nullopt;
  const Json& lines = result.at("polylines");
  FLINQ_THROW_UNLESS(lines.is_object(), path << ": polylines: expected an object of polylines");
  SceneGeometry road;
  for (const auto& [name, points] : lines.items()) {
    const std::string where = path + ": polylines." + name;
    FLINQ_THROW_UNLESS(points.is_array(), where << ": expected an array of [x, y] points");
    ReportPolyline line{name, {}};
    for (std::size_t k = 0; k < points.size(); ++k) {
      const std::string at = where + "[" + std::to_string(k) + "]";
      FLINQ_THROW_UNLESS(points[k].is_array() && points[k].size() == 2,
                         at << ": expected a point [x, y]");
      line.points.push_back(
          {FiniteNumber(points[k][0], at + "[0]"), FiniteNumber(points[k][1], at + "[1]")});
    }
    road.polylines.push_back(std::move(line));
  }
  const Json& players = At(result, "players", path);
  for (std::size_t i = 0; players.is_array() && i < players.size(); ++i) {
    const std::string where = path + ": players[" + std::to_string(i) + "].lane";
    const std::string lane = Has(players[i], "lane") ? String(players[i].at("lane"), where) : "";
    FLINQ_THROW_UNLESS(lane.empty() || lines.contains(lane),
                       where << ": \"" << lane << "\" is not one of the file's polylines");
    road.lanes.push_back(lane);
  }
  if (Has(result, "description")) {
    road.description = String(result.at("description"), path + ": description");
  }
  return road;
}

SceneGeometry Road(const std::optional<SceneGeometry>& carried, const std::string& scenario,
                   const std::string& source, const GeometryLookup& lookup) {
  if (carried) return *carried;
  if (lookup) return lookup(scenario, source);
  SceneGeometry none;
  none.unavailable = "no road geometry was looked up";
  return none;
}

Json PolylinesData(const SceneGeometry& road) {
  Json polylines = Json::array();
  if (!road.unavailable.empty()) return polylines;
  for (const ReportPolyline& line : road.polylines) {
    Json points = Json::array();
    for (const auto& p : line.points) points.push_back({Round3(p[0]), Round3(p[1])});
    polylines.push_back({{"name", line.name}, {"points", points}});
  }
  return polylines;
}

}  // namespace flinq::report_detail
