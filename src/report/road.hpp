// SPDX-License-Identifier: BSD-3-Clause
// The road of a report's section: the one its file carries (result and closed-loop files since
// session 10), else the geometry lookup's.
#pragma once

#include <optional>
#include <string>

#include "flinq/report/html_report.hpp"
#include "json_read.hpp"

namespace flinq::report_detail {

/// The file's "polylines" ({name: [[x, y], ...]}), its "description" and every player's "lane",
/// or nullopt for a file without them. Throws naming the path at fault.
std::optional<SceneGeometry> CarriedRoad(const Json& file, const std::string& path);

/// `carried` when there is one, else `lookup`'s for the game, else no road and why.
SceneGeometry Road(const std::optional<SceneGeometry>& carried, const std::string& scenario,
                   const std::string& source, const GeometryLookup& lookup);

/// The page's polylines: [{name, points}], empty when the road is unavailable.
Json PolylinesData(const SceneGeometry& road);

}  // namespace flinq::report_detail
