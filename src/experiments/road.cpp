// SPDX-License-Identifier: BSD-3-Clause
#include "flinq/experiments/road.hpp"

namespace flinq {

nlohmann::json PolylinesJson(const Scenario& scenario) {
  nlohmann::json out = nlohmann::json::object();
  for (const auto& [name, line] : scenario.polylines) {
    nlohmann::json& points = out[name] = nlohmann::json::array();
    for (const Point2& p : line->vertices()) points.push_back({p.x(), p.y()});
  }
  return out;
}

}  // namespace flinq
