// SPDX-License-Identifier: BSD-3-Clause
#include "flinq/scenarios/bundled.hpp"

#include <fstream>

namespace flinq {

ScenarioText ReadScenarioText(const std::string& name_or_path) {
  for (const BundledScenario& bundled : BundledScenarios()) {
    if (name_or_path == bundled.name) {
      return {bundled.text, std::string("<bundled>/") + bundled.name};
    }
  }
  if (!std::ifstream(name_or_path).good()) {
    std::string names;
    for (const BundledScenario& bundled : BundledScenarios()) {
      names += names.empty() ? "" : ", ";
      names += bundled.name;
    }
    throw ScenarioError(name_or_path + ": no such file, and not a bundled game (" + names + ")");
  }
  return {ReadScenarioFile(name_or_path), name_or_path};
}

Scenario LoadScenario(const std::string& name_or_path, const ScenarioOverrides& overrides) {
  const ScenarioText game = ReadScenarioText(name_or_path);
  return ParseScenario(game.text, game.source, overrides);
}

}  // namespace flinq
