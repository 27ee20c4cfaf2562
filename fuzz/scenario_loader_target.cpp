// SPDX-License-Identifier: BSD-3-Clause
#include <exception>

#include "flinq/scenarios/scenario.hpp"
#include "fuzz_targets.hpp"

namespace flinq::fuzz {

std::string CheckScenarioLoader(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  Scenario scenario;
  try {
    scenario = ParseScenario(text, "<fuzz>");
  } catch (const InvalidArgument&) {
    return "";  // ScenarioError derives from it: a rejected file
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
