// SPDX-License-Identifier: BSD-3-Clause
// The scenario loader's JSON layer: parsing with a depth limit and repeated-key detection, and
// a Reader that checks values and records every problem with its JSON path, so that one run
// lists every problem of a file.
#pragma once

#include <algorithm>
#include <climits>
#include <cmath>
#include <cstddef>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "flinq/core/types.hpp"
#include "flinq/costs/polyline.hpp"
#include "flinq/scenarios/scenario.hpp"

namespace flinq::scenario_detail {

// Keeps keys in file order, so that problems are listed in the order a reader meets them.
using Json = nlohmann::ordered_json;
using Names = std::vector<std::string>;

// ---- message formatting

std::string Join(const std::string& path, const std::string& key);  // "a.b"
std::string At(const std::string& path, std::size_t index);         // "a[3]"
std::string Quote(const std::string& text);  // in quotes, shortened so a huge value cannot flood
std::string List(const Names& names);        // "a, b"
std::string QuotedList(const Names& names);  // "\"a\", \"b\""
std::string Entries(std::size_t count);      // "1 entry", "3 entries"
std::string WithArticle(const std::string& word);  // "a state", "an input"
std::string FormatNumber(double value);            // as few digits as the value needs
std::string Describe(const Json& value);           // scalars as written, containers by their type
// " (did you mean "x"? known: a, b)" or " (known: a, b)".
std::string KnownList(const std::string& word, const Names& known);

enum class Bound { kAny, kPositive, kNonNegative };

class Reader {
 public:
  explicit Reader(std::string source) : source_(std::move(source)) {}

  void Fail(const std::string& path, const std::string& reason) {
    problems_.push_back((path.empty() ? "top level" : NameOf(path)) + ": " + reason);
  }
  /// Problems at `path` are reported under `name` (the flag that gave the value there).
  void Rename(const std::string& path, const std::string& name) {
    renames_.emplace_back(path, name);
  }
  /// What messages call the value at `path`: its Rename, else the path itself.
  std::string NameOf(const std::string& path) const;
  std::size_t num_problems() const { return problems_.size(); }
  bool failed() const { return !problems_.empty(); }

  /// Throws ScenarioError listing the problems (at most 100), each as "source: path: reason".
  [[noreturn]] void Throw() const;

  // Checks of one value at `path`; each reports its own problem and returns false/nullopt.

  bool Object(const Json& value, const std::string& path) {
    if (value.is_object()) return true;
    Fail(path, "must be an object, got " + std::string(value.type_name()));
    return false;
  }

  bool Array(const Json& value, const std::string& path) {
    if (value.is_array()) return true;
    Fail(path, "must be an array, got " + std::string(value.type_name()));
    return false;
  }

  std::optional<double> Number(const Json& value, const std::string& path,
                               Bound bound = Bound::kAny) {
    static const char* const kWanted[] = {"a finite number", "a positive finite number",
                                          "a non-negative finite number"};
    const std::string wanted = kWanted[static_cast<int>(bound)];
    if (!value.is_number()) {
      Fail(path, "must be a number, got " + std::string(value.type_name()));
      return std::nullopt;
    }
    const double number = value.get<double>();
    const bool ok = std::isfinite(number) && (bound != Bound::kPositive || number > 0.0) &&
                    (bound != Bound::kNonNegative || number >= 0.0);
    if (!ok) {
      Fail(path, "must be " + wanted + ", got " + Describe(value));
      return std::nullopt;
    }
    return number;
  }

  std::optional<int> Integer(const Json& value, const std::string& path, int min = INT_MIN) {
    const std::string wanted =
        "must be an integer" + (min == INT_MIN ? std::string() : " >= " + std::to_string(min));
    if (!value.is_number()) {
      Fail(path, wanted + ", got " + std::string(value.type_name()));
      return std::nullopt;
    }
    // A double holds every int exactly; larger integers fail the range check anyway.
    const double number = value.get<double>();
    if (!std::isfinite(number) || number != std::floor(number) || number < min ||
        number > INT_MAX) {
      Fail(path, wanted + (number > INT_MAX ? " and at most " + std::to_string(INT_MAX) : "") +
                     ", got " + Describe(value));
      return std::nullopt;
    }
    return static_cast<int>(number);
  }

  std::optional<std::string> String(const Json& value, const std::string& path) {
    if (value.is_string()) return value.get<std::string>();
    Fail(path, "must be a string, got " + std::string(value.type_name()));
    return std::nullopt;
  }

  std::optional<bool> Bool(const Json& value, const std::string& path) {
    if (value.is_boolean()) return value.get<bool>();
    Fail(path, "must be true or false, got " + Describe(value));
    return std::nullopt;
  }

  // One of `choices`; `what` (e.g. "model") words the message as "unknown model …".
  std::optional<std::string> Choice(const Json& value, const std::string& path,
                                    const Names& choices, const char* what = nullptr) {
    const std::optional<std::string> text = String(value, path);
    if (!text) return std::nullopt;
    if (std::find(choices.begin(), choices.end(), *text) != choices.end()) return text;
    if (what != nullptr) {
      Fail(path, "unknown " + std::string(what) + " " + Quote(*text) + KnownList(*text, choices));
    } else {
      Fail(path, "must be one of " + QuotedList(choices) + ", got " + Quote(*text));
    }
    return std::nullopt;
  }

  std::optional<Point2> Point(const Json& value, const std::string& path) {
    if (!value.is_array() || value.size() != 2) {
      Fail(path, "must be a point [x, y], got " + (value.is_array()
                                                       ? "an array of " + Entries(value.size())
                                                       : std::string(value.type_name())));
      return std::nullopt;
    }
    const std::optional<double> x = Number(value[0], At(path, 0));
    const std::optional<double> y = Number(value[1], At(path, 1));
    if (!x || !y) return std::nullopt;
    return Point2(*x, *y);
  }

  // An array of `rows` arrays of equal length (`cols` of them unless cols < 0); rows < 0
  // accepts any number of rows.
  std::optional<Matrix> MatrixValue(const Json& value, const std::string& path, int rows, int cols);

  // Keyed access in the object `object` at `path`.

  // The value of `key`, or nullptr when absent (a problem if `required`).
  const Json* Field(const Json& object, const std::string& path, const char* key, bool required) {
    const auto it = object.find(key);
    if (it != object.end()) return &*it;
    if (required) Fail(Join(path, key), "missing (required)");
    return nullptr;
  }

  void CheckKeys(const Json& object, const std::string& path, const Names& allowed) {
    for (const auto& item : object.items()) {
      if (std::find(allowed.begin(), allowed.end(), item.key()) == allowed.end()) {
        Fail(path, "unknown key " + Quote(item.key()) + KnownList(item.key(), allowed));
      }
    }
  }

  std::optional<double> RequireNumber(const Json& object, const std::string& path, const char* key,
                                      Bound bound = Bound::kAny) {
    const Json* value = Field(object, path, key, true);
    return value ? Number(*value, Join(path, key), bound) : std::nullopt;
  }
  double OptionalNumber(const Json& object, const std::string& path, const char* key,
                        double fallback, Bound bound = Bound::kAny) {
    const Json* value = Field(object, path, key, false);
    return value ? Number(*value, Join(path, key), bound).value_or(fallback) : fallback;
  }
  std::optional<int> RequireInteger(const Json& object, const std::string& path, const char* key,
                                    int min) {
    const Json* value = Field(object, path, key, true);
    return value ? Integer(*value, Join(path, key), min) : std::nullopt;
  }
  int OptionalInteger(const Json& object, const std::string& path, const char* key, int fallback,
                      int min) {
    const Json* value = Field(object, path, key, false);
    return value ? Integer(*value, Join(path, key), min).value_or(fallback) : fallback;
  }
  std::optional<std::string> RequireString(const Json& object, const std::string& path,
                                           const char* key) {
    const Json* value = Field(object, path, key, true);
    return value ? String(*value, Join(path, key)) : std::nullopt;
  }
  std::string OptionalString(const Json& object, const std::string& path, const char* key,
                             const std::string& fallback) {
    const Json* value = Field(object, path, key, false);
    return value ? String(*value, Join(path, key)).value_or(fallback) : fallback;
  }
  bool OptionalBool(const Json& object, const std::string& path, const char* key, bool fallback) {
    const Json* value = Field(object, path, key, false);
    return value ? Bool(*value, Join(path, key)).value_or(fallback) : fallback;
  }
  std::optional<std::string> RequireChoice(const Json& object, const std::string& path,
                                           const char* key, const Names& choices,
                                           const char* what = nullptr) {
    const Json* value = Field(object, path, key, true);
    return value ? Choice(*value, Join(path, key), choices, what) : std::nullopt;
  }
  // The fallback on absence; nullopt only for an invalid value.
  std::optional<std::string> OptionalChoice(const Json& object, const std::string& path,
                                            const char* key, const Names& choices,
                                            const std::string& fallback) {
    const Json* value = Field(object, path, key, false);
    return value ? Choice(*value, Join(path, key), choices) : fallback;
  }
  std::optional<Point2> RequirePoint(const Json& object, const std::string& path, const char* key) {
    const Json* value = Field(object, path, key, true);
    return value ? Point(*value, Join(path, key)) : std::nullopt;
  }

 private:
  std::string source_;
  std::vector<std::string> problems_;
  std::vector<std::pair<std::string, std::string>> renames_;  // path → name
};

/// No scenario nests deeper than a handful of levels; deeper input is rejected while it is
/// parsed, before the JSON library builds (and recursively copies) it.
constexpr int kMaxJsonDepth = 64;

/// Parses `text`; repeated keys are recorded in `reader` (JSON would keep only the last one).
/// Throws ScenarioError for invalid JSON, nesting deeper than kMaxJsonDepth, or a root that
/// is not an object.
Json ParseJson(const std::string& text, const std::string& source, Reader& reader);

}  // namespace flinq::scenario_detail
