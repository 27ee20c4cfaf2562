// SPDX-License-Identifier: BSD-3-Clause
#include <exception>
#include <iterator>
#include <nlohmann/json.hpp>
#include <sstream>
#include <vector>

#include "flinq/scenarios/scenario.hpp"
#include "fuzz_targets.hpp"

namespace flinq::fuzz {
namespace {

constexpr const char* kSource = "<fuzz>";

/// The scenario file's top-level keys (docs/scenarios.md): a missing one is named by its path.
const char* const kTopLevelKeys[] = {"name",      "description", "dt",      "horizon", "integrator",
                                     "substeps",  "polylines",   "players", "solver",  "flat"};

/// A key as a ScenarioError shows it: a problem is one line, so a newline, return
/// or tab is escaped and any other control character becomes '?'.
std::string Shown(const std::string& key) {
  std::string shown;
  for (const char c : key) {
    if (c == '\n' || c == '\r' || c == '\t') {
      shown += c == '\n' ? "\\n" : c == '\r' ? "\\r" : "\\t";
    } else {
      shown += (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) ? '?' : c;
    }
  }
  return shown;
}

/// Whether `path` is "top level" or starts at one of the root object's keys or the file's
/// top-level keys: the problem is located in the file, not a library's message passed through.
bool IsJsonPath(const std::string& path, const nlohmann::json& root) {
  if (path == "top level") return true;
  if (root.is_array()) return path.compare(0, 1, "[") == 0;  // only a too deep one gets a path
  if (!root.is_object()) return false;
  std::vector<std::string> keys(std::begin(kTopLevelKeys), std::end(kTopLevelKeys));
  for (const auto& item : root.items()) keys.push_back(Shown(item.key()));
  for (const std::string& key : keys) {
    if (path.compare(0, key.size(), key) != 0) continue;
    if (path.size() == key.size() || path[key.size()] == '.' || path[key.size()] == '[') {
      return true;
    }
  }
  return false;
}

/// "" when every line of a ScenarioError's message is "<source>: <json path>: <reason>" (or,
/// for text that is not JSON, the parser's "invalid JSON" or "nested deeper" problem).
std::string CheckMessage(const std::string& message, const std::string& text) {
  nlohmann::json root;
  bool is_json = true;
  try {
    root = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception&) {
    is_json = false;
  }
  const std::string prefix = std::string(kSource) + ": ";
  std::istringstream lines(message);
  int count = 0;
  for (std::string line; std::getline(lines, line); ++count) {
    const std::string quoted = "ScenarioError line \"" + line + "\" of \"" + message + "\"";
    if (line.compare(0, prefix.size(), prefix) != 0) return quoted + " does not name the source";
    const std::string rest = line.substr(prefix.size());
    if (rest.compare(0, 8, "... and ") == 0) continue;  // the count of problems not listed
    // Text that is not JSON has no paths to check: the parser names what it found.
    if (!is_json && (rest.find("invalid JSON: ") != std::string::npos ||
                     rest.find(": nested deeper than ") != std::string::npos)) {
      continue;
    }
    // The path may hold ": " itself (a user's key), so any split that names a place will do.
    bool located = false;
    for (std::size_t at = rest.find(": "); at != std::string::npos && !located;
         at = rest.find(": ", at + 1)) {
      located = at + 2 < rest.size() && IsJsonPath(rest.substr(0, at), root);
    }
    if (!located) return quoted + " is not \"path: reason\" with a path into the file";
  }
  if (count == 0) return "ScenarioError with an empty message";
  return "";
}

}  // namespace

std::string CheckScenarioLoader(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  Scenario scenario;
  try {
    scenario = ParseScenario(text, kSource);
  } catch (const ScenarioError& e) {
    return CheckMessage(e.what(), text);  // a rejected file: it must say where and why
  } catch (const std::exception& e) {
    return std::string("ParseScenario threw something other than ScenarioError: ") + e.what();
  }
  // A loaded scenario must be complete: a valid baseline game, and a flat game or the reason
  // why there is none.
  if (scenario.baseline == nullptr) return "loaded scenario has no baseline game";
  try {
    scenario.baseline->Validate();
    scenario.baseline_options.Validate(scenario.baseline->dims().nx());
    scenario.flat_options.Validate(scenario.baseline->dims().nx());
  } catch (const std::exception& e) {
    return std::string("loaded scenario does not validate: ") + e.what();
  }
  if ((scenario.flat.problem == nullptr) == scenario.flat_unavailable.empty()) {
    return "loaded scenario has neither a flat game nor a reason for its absence";
  }
  return "";
}

}  // namespace flinq::fuzz
