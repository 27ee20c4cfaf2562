// SPDX-License-Identifier: BSD-3-Clause
// The cost-term kinds of scenario files (docs/scenarios.md, "Cost terms"): each kind's keys,
// its reader and the factory of its term.
#include <algorithm>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "flinq/costs/basic_terms.hpp"
#include "flinq/costs/geometric_terms.hpp"
#include "registry.hpp"
#include "relative_quadratic_cost.hpp"

namespace flinq::scenario_detail {
namespace {

bool ReadOn(Reader& r, const Json& json, const std::string& path) {
  return r.OptionalChoice(json, path, "on", {"state", "input"}, "state") == "input";
}

std::optional<Side> ReadSide(Reader& r, const Json& json, const std::string& path) {
  const auto side = r.RequireChoice(json, path, "side", {"above", "below"});
  if (!side) return std::nullopt;
  return *side == "above" ? Side::kAbove : Side::kBelow;
}

// A dim name → its index in the vector the term reads: the joint state for a state term,
// the player's own input for an input term.
std::optional<int> ReadDim(Reader& r, const Json& value, const std::string& path,
                           const TermContext& context, bool on_input) {
  const auto name = r.String(value, path);
  if (!name) return std::nullopt;
  const Names& names = on_input ? context.inputs() : context.states();
  const auto it = std::find(names.begin(), names.end(), *name);
  if (it != names.end()) {
    const int local = static_cast<int>(it - names.begin());
    return on_input ? local : context.player->offset + local;
  }
  const Names& other = on_input ? context.states() : context.inputs();
  const std::string word = on_input ? context.input_word() : context.state_word();
  if (std::find(other.begin(), other.end(), *name) != other.end()) {
    const std::string other_word = on_input ? context.state_word() : context.input_word();
    r.Fail(path, Quote(*name) + " is " + WithArticle(other_word) + " of " + context.model_name() +
                     ", but this term reads " + word + "s" +
                     (on_input ? " (remove \"on\": \"input\")" : ""));
  } else {
    r.Fail(path, "unknown " + word + " " + Quote(*name) + " of " + context.model_name() +
                     KnownList(*name, names));
  }
  return std::nullopt;
}

// `count` > 0 demands exactly that many dims (norm terms); 0 asks for at least one.
std::optional<std::vector<int>> ReadDims(Reader& r, const Json& json, const std::string& path,
                                         const TermContext& context, bool on_input,
                                         std::size_t count) {
  const std::string dims_path = Join(path, "dims");
  const Json* list = r.Field(json, path, "dims", true);
  if (list == nullptr || !r.Array(*list, dims_path)) return std::nullopt;
  if (count > 0 && list->size() != count) {
    r.Fail(dims_path, "must have " + Entries(count) + ", got " + std::to_string(list->size()));
    return std::nullopt;
  }
  if (list->empty()) {
    r.Fail(dims_path, "must list at least one dim");
    return std::nullopt;
  }
  std::vector<int> dims;
  bool ok = true;
  for (std::size_t i = 0; i < list->size(); ++i) {
    const auto dim = ReadDim(r, (*list)[i], At(dims_path, i), context, on_input);
    if (!dim) {
      ok = false;
    } else if (std::find(dims.begin(), dims.end(), *dim) != dims.end()) {
      r.Fail(At(dims_path, i), "lists " + Describe((*list)[i]) + " a second time");
      ok = false;
    } else {
      dims.push_back(*dim);
    }
  }
  if (!ok) return std::nullopt;
  return dims;
}

// A number for every dim, or a list with one per dim; `count` < 0 when the dims are
// invalid (the entries are still checked).
std::optional<std::vector<double>> ReadNominal(Reader& r, const Json& json, const std::string& path,
                                               int count) {
  const std::string nominal_path = Join(path, "nominal");
  const Json* value = r.Field(json, path, "nominal", false);
  const std::size_t n = count < 0 ? 0 : static_cast<std::size_t>(count);
  if (value == nullptr) return std::vector<double>(n, 0.0);
  if (!value->is_array()) {
    if (!value->is_number()) {
      r.Fail(nominal_path, "must be a number or an array of numbers (one per dim), got " +
                               std::string(value->type_name()));
      return std::nullopt;
    }
    const auto number = r.Number(*value, nominal_path);
    if (!number) return std::nullopt;
    return std::vector<double>(n, *number);
  }
  if (count >= 0 && value->size() != n) {
    r.Fail(nominal_path,
           "must have " + Entries(n) + " (one per dim), got " + std::to_string(value->size()));
    return std::nullopt;
  }
  std::vector<double> nominal;
  bool ok = true;
  for (std::size_t i = 0; i < value->size(); ++i) {
    const auto number = r.Number((*value)[i], At(nominal_path, i));
    ok = ok && number.has_value();
    nominal.push_back(number.value_or(0.0));
  }
  if (!ok) return std::nullopt;
  return nominal;
}

// nullopt also for a polyline that is declared but invalid (reported where it is defined).
std::optional<std::shared_ptr<const Polyline2>> ReadPolylineRef(Reader& r, const Json& json,
                                                                const std::string& path,
                                                                const TermContext& context) {
  const std::string ref_path = Join(path, "polyline");
  const auto name = r.RequireString(json, path, "polyline");
  if (!name) return std::nullopt;
  if (const auto it = context.polylines->find(*name); it != context.polylines->end()) {
    return it->second;
  }
  if (context.declared_polylines->count(*name) > 0) return std::nullopt;
  if (context.declared_polylines->empty()) {
    r.Fail(ref_path, "unknown polyline " + Quote(*name) + " (the file defines no polylines)");
  } else {
    const Names known(context.declared_polylines->begin(), context.declared_polylines->end());
    r.Fail(ref_path, "unknown polyline " + Quote(*name) + KnownList(*name, known));
  }
  return std::nullopt;
}

// The player named by "other"; null when unknown, oneself (reported) or of an invalid model.
const PlayerSpec* ReadOtherPlayer(Reader& r, const Json& json, const std::string& path,
                                  const TermContext& context, const char* self_reason) {
  const std::string other_path = Join(path, "other");
  const auto name = r.RequireString(json, path, "other");
  if (!name) return nullptr;
  const auto it = context.player_index->find(*name);
  if (it == context.player_index->end()) {
    Names known;
    for (const PlayerSpec& player : *context.players) {
      if (!player.name.empty()) known.push_back(player.name);
    }
    r.Fail(other_path, "unknown player " + Quote(*name) + KnownList(*name, known));
    return nullptr;
  }
  if (it->second == context.index) {
    r.Fail(other_path, self_reason);
    return nullptr;
  }
  const PlayerSpec& other = (*context.players)[it->second];
  return other.model ? &other : nullptr;
}

// The state names of `player` that a term of `context`'s list reads (x or ξ).
const Names& StateNames(const PlayerSpec& player, const TermContext& context) {
  return context.flat ? player.model->flat_states : player.model->states;
}

// A plain quadratic, or with "other" the quadratic in the difference of the two players'
// same-named states.
TermFactory ReadQuadratic(Reader& r, const Json& json, const std::string& path,
                          const TermContext& context, bool* on_input) {
  *on_input = ReadOn(r, json, path);
  const auto dims = ReadDims(r, json, path, context, *on_input, 0);
  const auto nominal = ReadNominal(r, json, path, dims ? static_cast<int>(dims->size()) : -1);
  if (!json.contains("other")) {
    if (!dims || !nominal) return {};
    return [dims = *dims, nominal = *nominal](const std::string& name, double weight) {
      return std::make_shared<QuadraticCost>(name, weight, dims, nominal);
    };
  }
  if (*on_input) {
    r.Fail(Join(path, "other"),
           "only valid on states (a relative quadratic compares two "
           "players' states; remove \"on\": \"input\")");
    return {};
  }
  const PlayerSpec* other =
      ReadOtherPlayer(r, json, path, context,
                      "a quadratic relative to oneself: \"other\" must name another player");
  if (!dims || !nominal || other == nullptr) return {};
  const Names& own_names = StateNames(*context.player, context);
  const Names& other_names = StateNames(*other, context);
  std::vector<int> other_dims;
  for (std::size_t i = 0; i < dims->size(); ++i) {
    const std::string& dim = own_names[(*dims)[i] - context.player->offset];
    const auto it = std::find(other_names.begin(), other_names.end(), dim);
    if (it == other_names.end()) {
      r.Fail(At(Join(path, "dims"), i), Quote(dim) + " is no " + context.state_word() + " of " +
                                            Quote(other->name) + ", a " + other->model_name +
                                            KnownList(dim, other_names));
      return {};
    }
    other_dims.push_back(other->offset + static_cast<int>(it - other_names.begin()));
  }
  return [dims = *dims, other_dims, nominal = *nominal](const std::string& name, double weight) {
    return std::make_shared<RelativeQuadraticCost>(name, weight, dims, other_dims, nominal);
  };
}

TermFactory ReadSemiquadratic(Reader& r, const Json& json, const std::string& path,
                              const TermContext& context, bool* on_input) {
  *on_input = ReadOn(r, json, path);
  const Json* dim_json = r.Field(json, path, "dim", true);
  const auto dim =
      dim_json ? ReadDim(r, *dim_json, Join(path, "dim"), context, *on_input) : std::nullopt;
  const auto threshold = r.RequireNumber(json, path, "threshold");
  const auto side = ReadSide(r, json, path);
  if (!dim || !threshold || !side) return {};
  return
      [dim = *dim, threshold = *threshold, side = *side](const std::string& name, double weight) {
        return std::make_shared<SemiquadraticCost>(name, weight, dim, threshold, side);
      };
}

TermFactory ReadQuadraticNorm(Reader& r, const Json& json, const std::string& path,
                              const TermContext& context, bool* /*on_input*/) {
  const auto dims = ReadDims(r, json, path, context, false, 2);
  const double nominal = r.OptionalNumber(json, path, "nominal", 0.0);
  if (!dims) return {};
  return [dims = *dims, nominal](const std::string& name, double weight) {
    return std::make_shared<QuadraticNormCost>(name, weight, dims[0], dims[1], nominal);
  };
}

TermFactory ReadSemiquadraticNorm(Reader& r, const Json& json, const std::string& path,
                                  const TermContext& context, bool* /*on_input*/) {
  const auto dims = ReadDims(r, json, path, context, false, 2);
  const auto threshold = r.RequireNumber(json, path, "threshold");
  const auto side = ReadSide(r, json, path);
  if (!dims || !threshold || !side) return {};
  return [dims = *dims, threshold = *threshold, side = *side](const std::string& name,
                                                              double weight) {
    return std::make_shared<SemiquadraticNormCost>(name, weight, dims[0], dims[1], threshold, side);
  };
}

TermFactory ReadGoal(Reader& r, const Json& json, const std::string& path,
                     const TermContext& context, bool* /*on_input*/) {
  const PositionDims own = context.position();
  const auto goal = r.RequirePoint(json, path, "position");
  if (!goal) return {};
  return [own, goal = *goal](const std::string& name, double weight) {
    return std::make_shared<QuadraticCost>(name, weight, std::vector<int>{own.x, own.y},
                                           std::vector<double>{goal.x(), goal.y()});
  };
}

TermFactory ReadLaneCenter(Reader& r, const Json& json, const std::string& path,
                           const TermContext& context, bool* /*on_input*/) {
  const PositionDims own = context.position();
  const auto lane = ReadPolylineRef(r, json, path, context);
  if (!lane) return {};
  return [own, lane = *lane](const std::string& name, double weight) {
    return std::make_shared<LaneCenterCost>(name, weight, lane, own);
  };
}

TermFactory ReadLaneBoundary(Reader& r, const Json& json, const std::string& path,
                             const TermContext& context, bool* /*on_input*/) {
  const PositionDims own = context.position();
  const auto lane = ReadPolylineRef(r, json, path, context);
  const auto offset = r.RequireNumber(json, path, "offset");
  const auto side = ReadSide(r, json, path);
  if (!lane || !offset || !side) return {};
  return
      [own, lane = *lane, offset = *offset, side = *side](const std::string& name, double weight) {
        return std::make_shared<LaneBoundaryCost>(name, weight, lane, own, offset, side);
      };
}

TermFactory ReadRouteProgress(Reader& r, const Json& json, const std::string& path,
                              const TermContext& context, bool* /*on_input*/) {
  const PositionDims own = context.position();
  const auto route = ReadPolylineRef(r, json, path, context);
  const auto speed = r.RequireNumber(json, path, "speed");
  const double initial_time = r.OptionalNumber(json, path, "initial_time", 0.0);
  // Without one, the term starts at the projection of whatever start the game is solved from.
  std::optional<double> arc_length;
  const Json* given = r.Field(json, path, "initial_arc_length", false);
  if (given != nullptr) {
    arc_length = r.Number(*given, Join(path, "initial_arc_length"));
    if (!arc_length) return {};
  }
  if (!route || !speed) return {};
  return [own, route = *route, speed = *speed, arc_length, initial_time](
             const std::string& name, double weight) {
    return std::make_shared<RouteProgressCost>(name, weight, route, own, speed, arc_length,
                                               initial_time);
  };
}

TermFactory ReadProximity(Reader& r, const Json& json, const std::string& path,
                          const TermContext& context, bool* /*on_input*/) {
  const PositionDims own = context.position();
  const PlayerSpec* player = ReadOtherPlayer(
      r, json, path, context, "proximity to oneself: \"other\" must name another player");
  const auto threshold = r.RequireNumber(json, path, "threshold", Bound::kPositive);
  const std::optional<PositionDims> other =
      player != nullptr ? player->position(context.flat) : std::nullopt;
  if (player != nullptr && !other) {
    r.Fail(Join(path, "other"), Quote(player->name) + " is a " + player->model_name +
                                    ", which has no position (px, py)");
    return {};
  }
  if (player == nullptr || !threshold) return {};
  return [own, other = *other, threshold = *threshold](const std::string& name, double weight) {
    return std::make_shared<ProximityCost>(name, weight, own, other, threshold);
  };
}

}  // namespace

const Names kTermKeys = {"kind", "name", "weight", "start_time"};

// Never destroyed, as static storage must be trivially destructible.
const std::vector<TermKind>& TermKinds() {
  static const auto* const kinds = new std::vector<TermKind>{
      {"quadratic", {"dims", "nominal", "on", "other"}, false, ReadQuadratic},
      {"semiquadratic", {"dim", "threshold", "side", "on"}, false, ReadSemiquadratic},
      {"quadratic_norm", {"dims", "nominal"}, false, ReadQuadraticNorm},
      {"semiquadratic_norm", {"dims", "threshold", "side"}, false, ReadSemiquadraticNorm},
      {"goal", {"position"}, true, ReadGoal},
      {"lane_center", {"polyline"}, true, ReadLaneCenter},
      {"lane_boundary", {"polyline", "offset", "side"}, true, ReadLaneBoundary},
      {"route_progress",
       {"polyline", "speed", "initial_arc_length", "initial_time"},
       true,
       ReadRouteProgress},
      {"proximity", {"other", "threshold"}, true, ReadProximity},
  };
  return *kinds;
}

}  // namespace flinq::scenario_detail
