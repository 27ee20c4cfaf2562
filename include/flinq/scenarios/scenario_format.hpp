// SPDX-License-Identifier: BSD-3-Clause
// The keys of the scenario format as the loader knows them, so that tests can hold
// scenarios/schema.json (the format for editors) to the loader.
#pragma once

#include <map>
#include <string>
#include <vector>

namespace flinq {

struct ScenarioFormat {
  using Names = std::vector<std::string>;
  Names top_keys;                           ///< of the file's object
  Names player_keys;                        ///< of every player, whatever its model
  Names term_keys;                          ///< of every cost term, whatever its kind
  Names flat_keys;                          ///< of `flat`
  Names solver_keys;                        ///< of `solver` and `flat.solver`
  std::map<std::string, Names> model_keys;  ///< model → its own player keys
  std::map<std::string, Names> kind_keys;   ///< cost-term kind → its own keys
};

/// Read from the loader's registry of models and cost-term kinds.
ScenarioFormat DescribeScenarioFormat();

}  // namespace flinq
