// SPDX-License-Identifier: BSD-3-Clause
// The road a game is played on, as the output files carry it (docs/results.md, docs/mpc.md),
// so that a report drawn anywhere shows the lanes.
#pragma once

#include <nlohmann/json.hpp>

#include "flinq/scenarios/scenario.hpp"

namespace flinq {

/// {name: [[x, y], ...]} of every polyline of the scenario.
nlohmann::json PolylinesJson(const Scenario& scenario);

}  // namespace flinq
