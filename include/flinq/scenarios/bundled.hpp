// SPDX-License-Identifier: BSD-3-Clause
// The games shipped in scenarios/, compiled into the library so they work from anywhere.
#pragma once

#include <string>
#include <vector>

#include "flinq/scenarios/scenario.hpp"

namespace flinq {

struct BundledScenario {
  const char* name;  ///< file name without .json, e.g. "intersection"
  const char* text;  ///< the file's JSON
};

const std::vector<BundledScenario>& BundledScenarios();

/// A scenario's JSON text and what messages call it: "<bundled>/NAME" or the file's path.
struct ScenarioText {
  std::string text, source;
};

/// The text of a bundled game by name, or else of a scenario file by path. Throws
/// ScenarioError if neither exists (listing the bundled names) or the file cannot be read.
ScenarioText ReadScenarioText(const std::string& name_or_path);

/// ReadScenarioText parsed with `overrides` applied. Throws ScenarioError for an invalid game.
Scenario LoadScenario(const std::string& name_or_path, const ScenarioOverrides& overrides = {});

}  // namespace flinq
