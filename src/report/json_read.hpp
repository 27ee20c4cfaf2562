// SPDX-License-Identifier: BSD-3-Clause
// Reading the report's input files, with messages that name the file and the JSON path.
#pragma once

#include <cstddef>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <utility>

namespace flinq::report_detail {

using Json = nlohmann::json;

/// object[key]; `where` ("file: json.path") names the object in messages.
const Json& At(const Json& object, const std::string& key, const std::string& where);
/// object[key] is present and not null.
bool Has(const Json& object, const std::string& key);
double FiniteNumber(const Json& value, const std::string& where);
/// A finite number, or nullopt for null (JSON's NaN and ∞).
std::optional<double> NumberOrNull(const Json& value, const std::string& where);
/// object[key] when present and not null.
std::optional<double> OptionalNumber(const Json& object, const char* key, const std::string& where);
int Integer(const Json& value, const std::string& where);
std::string String(const Json& value, const std::string& where);
/// The finite number or null, as JSON, with null for NaN and ∞.
Json OrNull(const std::optional<double>& value);

/// Positions are shown at pixel scale: millimetres are plenty and keep the page small.
double Round3(double v);
/// [x, y] from a state row or a position, or null when either is not finite (NaN is stored as
/// null in JSON).
Json Point(const Json& row, const std::string& where);
/// Point of columns x and y of a state row; throws naming `where` and what the row is
/// (`kind`, e.g. "joint state") if the row is shorter.
Json PointAt(const Json& row, std::size_t x, std::size_t y, const char* kind,
             const std::string& where);
/// The columns of the states named px and py in a player's array of state names (how a file
/// without position indices says where its positions are); throws naming `where`.
std::pair<std::size_t, std::size_t> NamedPositionColumns(const Json& names,
                                                         const std::string& where);

}  // namespace flinq::report_detail
