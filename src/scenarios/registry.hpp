// SPDX-License-Identifier: BSD-3-Clause
// The one registry of what a scenario file may name: the player models and the cost-term
// kinds, each with its keys, its reader and its factory. The loader, the key checks, the
// messages and DescribeScenarioFormat() (which tests compare with scenarios/schema.json) all
// read these tables, so a new model or kind is added here and nowhere else in C++.
#pragma once

#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "flinq/costs/cost_term.hpp"
#include "flinq/costs/geometric_terms.hpp"
#include "flinq/flat/flat_model.hpp"
#include "flinq/models/control_affine_dynamics.hpp"
#include "json_reader.hpp"

namespace flinq::scenario_detail {

// ---- models

/// A player's model as its file entry defines it.
struct ModelSpec {
  std::shared_ptr<const ControlAffineDynamics> dynamics;
  std::shared_ptr<const FlatModel> flat;  ///< null: the model has no feedback-linearized form
  Names states, inputs, flat_states, flat_inputs;
  double min_speed{0.0};  ///< m/s below which `flat` is singular

  /// The planar position in the player's x, or with `is_flat` in its ξ; nullopt when the
  /// model (or its flat form) has none.
  std::optional<PositionDims> position(bool is_flat) const {
    if (!is_flat) return dynamics->position();
    if (!flat) return std::nullopt;
    return flat->flat_position();
  }
};

struct ModelKind {
  const char* name;
  Names keys;  ///< player keys of this model besides kPlayerKeys (e.g. inter_axle_length)
  /// Reads those keys of the player object at `path` (recording problems in the reader) and
  /// builds the model; nullopt when a key is invalid. `dt` is nullopt when the file's is
  /// invalid (already reported).
  std::optional<ModelSpec> (*read)(Reader& r, const Json& player, const std::string& path,
                                   std::optional<double> dt);
};

/// Keys every player has, whatever its model.
extern const Names kPlayerKeys;
const std::vector<ModelKind>& ModelKinds();

// ---- cost terms

using TermFactory =
    std::function<std::shared_ptr<const CostTerm>(const std::string& name, double weight)>;

struct ParsedTerm {
  std::shared_ptr<const CostTerm> term;
  bool on_input;
  std::string path;
};

struct PlayerSpec {
  std::string path;
  std::string name;
  std::string model_name;          // as the file names it, e.g. "Car6D"
  std::optional<ModelSpec> model;  // nullopt when unknown or invalid: its names are unknown too
  Vector x0;
  int offset{0};  // of its state in the joint state (the same in x and ξ)
  std::vector<ParsedTerm> costs, flat_costs;
  std::string lane;  // polyline of its first lane_center term, if any

  /// Its model's position (ModelSpec::position) in the joint x or ξ.
  std::optional<PositionDims> position(bool is_flat) const {
    const std::optional<PositionDims> own = model ? model->position(is_flat) : std::nullopt;
    if (!own) return std::nullopt;
    return own->Shifted(offset);
  }
};

/// What a term's reader needs to know about its player, its list and the rest of the file.
struct TermContext {
  const PlayerSpec* player;
  int index;  ///< of the player in the file's list
  bool flat;  ///< a flat_costs list: names are ξ and z
  const std::vector<PlayerSpec>* players;
  const std::map<std::string, int>* player_index;                            ///< by name
  const std::map<std::string, std::shared_ptr<const Polyline2>>* polylines;  ///< valid ones
  const std::set<std::string>* declared_polylines;                           ///< valid or not

  const ModelSpec& model() const { return *player->model; }
  const Names& states() const { return flat ? model().flat_states : model().states; }
  const Names& inputs() const { return flat ? model().flat_inputs : model().inputs; }
  const std::string& model_name() const { return player->model_name; }
  std::string state_word() const { return flat ? "flat state" : "state"; }
  std::string input_word() const { return flat ? "flat input" : "input"; }
  /// Only for kinds that read the position, which the loader checks the model has.
  PositionDims position() const { return player->position(flat).value(); }
};

struct TermKind {
  const char* kind;
  Names keys;           ///< besides kTermKeys
  bool reads_position;  ///< needs a player whose model has a position (px, py)
  /// Reads the kind's own keys; returns the factory of the term, or an empty one when a key
  /// is invalid (reported). Sets *on_input for a term on the player's input.
  TermFactory (*read)(Reader& r, const Json& term, const std::string& path,
                      const TermContext& context, bool* on_input);
};

/// Keys every term has, whatever its kind.
extern const Names kTermKeys;
const std::vector<TermKind>& TermKinds();

/// The entry of `kinds` whose `name` member is `name`, or null.
template <typename Kind>
const Kind* FindByName(const std::vector<Kind>& kinds, const char* Kind::*member,
                       const std::string& name) {
  for (const Kind& kind : kinds) {
    if (kind.*member == name) return &kind;
  }
  return nullptr;
}

template <typename Kind>
Names NamesOf(const std::vector<Kind>& kinds, const char* Kind::*name) {
  Names names;
  for (const Kind& kind : kinds) names.push_back(kind.*name);
  return names;
}

}  // namespace flinq::scenario_detail
