// SPDX-License-Identifier: BSD-3-Clause
// A game loaded from a scenario file (docs/scenarios.md), ready for both solvers.
#pragma once

#include <map>
#include <memory>
#include <string>
#include <variant>
#include <vector>

#include "flinq/core/check.hpp"
#include "flinq/costs/polyline.hpp"
#include "flinq/flat/flat_game.hpp"
#include "flinq/solver/game_problem.hpp"
#include "flinq/solver/ilq_options.hpp"

namespace flinq {

/// Thrown by the loader; what() lists every problem found, one per line, each as
/// "<source>: <json path>: <reason>".
class ScenarioError : public InvalidArgument {
 public:
  using InvalidArgument::InvalidArgument;
};

struct ScenarioPlayer {
  std::string name;
  std::string model;  ///< "Car6D" or "Unicycle4D"
  std::vector<std::string> state_names, input_names;
  std::vector<std::string> flat_state_names, flat_input_names;
  std::string lane;  ///< polyline of the player's lane_center cost ("" if none)
};

/// Everything a scenario file defines. `baseline` is the game on (x, u); `flat` the game on
/// (ξ, z) in the file's flat formulation. Immutable once loaded.
struct Scenario {
  std::string name;
  std::string description;
  std::string source;  ///< file path or "<bundled>/name"
  std::vector<ScenarioPlayer> players;
  std::map<std::string, std::shared_ptr<const Polyline2>> polylines;
  std::shared_ptr<const GameProblem> baseline;
  IlqOptions baseline_options;
  /// Empty `flat.problem` when the flat game cannot be built (a non-flat model or a singular
  /// initial state); `flat_unavailable` then says why, naming the player.
  FlatGame flat;
  std::string flat_unavailable;
  IlqOptions flat_options;
  std::string flat_formulation;  ///< "transform" or "direct"
};

/// A value given outside the file (a flinq flag) in place of the file's own, checked as the
/// file's would be and named `name` in messages instead of its path.
struct ScenarioOverride {
  /// "solver.KEY" (for both solvers: it replaces KEY in `solver` and removes it from
  /// `flat.solver`), "flat.solver.KEY", or "flat.KEY". "flat.formulation" "transform" removes
  /// every player's `flat_costs` (the transform ignores them); "direct" removes
  /// `flat.drop_control_state_terms` unless that is overridden too.
  std::string path;
  std::variant<double, bool, std::string> value;  ///< integers as doubles
  std::string name;                               ///< e.g. "--tolerance"
};
using ScenarioOverrides = std::vector<ScenarioOverride>;

/// Parses and validates scenario JSON text, with `overrides` applied; `source` names it in
/// messages. Throws ScenarioError listing every problem.
Scenario ParseScenario(const std::string& text, const std::string& source,
                       const ScenarioOverrides& overrides = {});
/// `text` with `overrides` applied, as JSON text (for callers that edit and re-parse it);
/// throws ScenarioError if it is not JSON. Parse it with ParseScenario to validate it.
std::string OverrideScenarioText(const std::string& text, const std::string& source,
                                 const ScenarioOverrides& overrides);
/// Reads a scenario file's text; a missing, unreadable or huge file is a ScenarioError.
std::string ReadScenarioFile(const std::string& path);
/// Reads a file and parses it; a missing or unreadable file is a ScenarioError too.
Scenario LoadScenarioFile(const std::string& path, const ScenarioOverrides& overrides = {});

}  // namespace flinq
