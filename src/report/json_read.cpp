// SPDX-License-Identifier: BSD-3-Clause
#include "json_read.hpp"

#include <algorithm>
#include <cmath>

#include "flinq/core/check.hpp"

namespace flinq::report_detail {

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

Json OrNull(const std::optional<double>& value) {
  return value && std::isfinite(*value) ? Json(*value) : Json();
}

double Round3(double v) { return std::round(v * 1000.0) / 1000.0; }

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

Json PointAt(const Json& row, std::size_t x, std::size_t y, const char* kind,
             const std::string& where) {
  FLINQ_THROW_UNLESS(row.is_array() && row.size() > std::max(x, y),
                     where << ": expected a " << kind << " of at least " << std::max(x, y) + 1
                           << " numbers");
  return Point(Json::array({row[x], row[y]}), where);
}

std::pair<std::size_t, std::size_t> NamedPositionColumns(const Json& names,
                                                         const std::string& where) {
  FLINQ_THROW_UNLESS(names.is_array(), where << ": expected an array of names");
  const auto px = std::find(names.begin(), names.end(), "px");
  const auto py = std::find(names.begin(), names.end(), "py");
  FLINQ_THROW_UNLESS(px != names.end() && py != names.end(),
                     where << ": expected the states px and py (positions to draw)");
  return {static_cast<std::size_t>(px - names.begin()),
          static_cast<std::size_t>(py - names.begin())};
}

}  // namespace flinq::report_detail
