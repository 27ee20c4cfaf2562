// SPDX-License-Identifier: BSD-3-Clause
// Values as the mpc layer's JSON files write them (`flinq mpc -o`, `flinq simulate -o`):
// null for numbers that are not finite, matrices as one array per column, per-player objects.
#pragma once

#include <cmath>
#include <nlohmann/json.hpp>

#include "flinq/scenarios/scenario.hpp"

namespace flinq::mpc::json_values {

using Json = nlohmann::ordered_json;

inline Json NumberOrNull(double value) { return std::isfinite(value) ? Json(value) : Json(); }

/// {player name: values(i)} in the scenario's player order.
inline Json PerPlayer(const Scenario& scenario, const Vector& values) {
  Json out = Json::object();
  for (std::size_t i = 0; i < scenario.players.size(); ++i) {
    out[scenario.players[i].name] = NumberOrNull(values(static_cast<int>(i)));
  }
  return out;
}

/// One array per column of m (a state or input per time step).
inline Json Columns(const Matrix& m) {
  Json out = Json::array();
  for (Eigen::Index k = 0; k < m.cols(); ++k) {
    Json column = Json::array();
    for (Eigen::Index r = 0; r < m.rows(); ++r) column.push_back(NumberOrNull(m(r, k)));
    out.push_back(std::move(column));
  }
  return out;
}

}  // namespace flinq::mpc::json_values
