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

/// A bundled game by name, or else a scenario file by path. Throws ScenarioError if neither
/// exists (listing the bundled names) or the file is invalid.
Scenario LoadScenario(const std::string& name_or_path);

}  // namespace flinq
