// SPDX-License-Identifier: BSD-3-Clause
// Scenario files (docs/scenarios.md). The loader reads the whole file before it reports
// anything, so that one run lists every problem with its JSON path; nothing is built unless
// the whole file is valid.
#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iomanip>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <utility>
#include <variant>

#include "flinq/costs/player_cost.hpp"
#include "flinq/flat/flat_joint_dynamics.hpp"
#include "flinq/flat/transformed_cost.hpp"
#include "flinq/models/joint_dynamics.hpp"
#include "flinq/scenarios/scenario.hpp"
#include "flinq/scenarios/scenario_format.hpp"
#include "game_assembly.hpp"
#include "json_reader.hpp"
#include "registry.hpp"
#include "solver_options.hpp"

namespace flinq {
namespace {

using namespace scenario_detail;  // NOLINT(build/namespaces): the loader's own parts

constexpr std::uintmax_t kMaxFileBytes = 64u << 20;  // far beyond any game; stops /dev/zero
constexpr double kTimeSlack = 1e-9;                  // as FinalTimeCost's rounding allowance
constexpr double kMinSegmentLength = 1e-9;           // as Polyline2's
// The solvers keep matrices for every step (tens of kB each for the bundled games), and
// count steps in int: longer games would exhaust memory or overflow.
constexpr int kMaxHorizon = 10000;
// A rollout integrates K · substeps steps before a solver first looks at its clock. At the
// bound, two unicycles (horizon 1000, substeps 1000, --max-time 0.001) took 18 s to reach
// time_limit on a loaded 2-core machine; without it 10⁹ steps would hang.
constexpr long long kMaxIntegrationSteps = 1000000;
// As ProximityCost's: closer than this, the direction between two players is undefined.
constexpr double kMinStartDistance = 1e-9;

const Names kTopKeys = {"name",     "description", "dt",      "horizon", "integrator",
                        "substeps", "polylines",   "players", "solver",  "flat"};
const Names kFlatKeys = {"formulation", "drop_control_state_terms", "solver"};

// ---------------------------------------------------------------------------------------
// The builder: reads the file into specs (collecting problems), then assembles the games.

/// The polyline of the first well-formed lane_center term in a cost list, or "".
std::string FirstLaneCenter(const Json& costs) {
  if (!costs.is_array()) return "";
  for (const Json& term : costs) {
    if (term.is_object() && term.contains("kind") && term["kind"] == "lane_center" &&
        term.contains("polyline") && term["polyline"].is_string()) {
      return term["polyline"].get<std::string>();
    }
  }
  return "";
}

class ScenarioBuilder {
 public:
  ScenarioBuilder(Reader& reader, const Json& root, std::string source)
      : r_(reader), root_(root), source_(std::move(source)) {}

  Scenario Build() {
    Scenario scenario;
    scenario.source = source_;
    r_.CheckKeys(root_, "", kTopKeys);
    scenario.name = r_.RequireString(root_, "", "name").value_or("");
    if (root_.contains("name") && root_["name"].is_string() && scenario.name.empty()) {
      r_.Fail("name", "must not be empty");
    }
    scenario.description = r_.OptionalString(root_, "", "description", "");
    ReadTimeGrid();
    ReadPolylines(scenario);
    ReadFlatSection();
    ReadPlayers();
    for (std::size_t i = 0; i < players_.size(); ++i) ReadCostLists(static_cast<int>(i));

    const Json* solver = r_.Field(root_, "", "solver", false);
    scenario.baseline_options =
        ReadSolverOptions(r_, solver, "solver", IlqOptions{}, false, players_);
    scenario.flat_options = ReadSolverOptions(r_, flat_solver_, "flat.solver",
                                              scenario.baseline_options, true, players_);
    // Each option was validated on its own; this catches what only their combination breaks.
    if (!r_.failed()) {
      ValidateSolverOptions(r_, scenario.baseline_options, "solver", nx_);
      ValidateSolverOptions(r_, scenario.flat_options, "flat.solver", nx_);
    }
    if (!r_.failed()) CheckColocatedStarts();
    scenario.flat_formulation = formulation_.value_or("transform");
    if (r_.failed()) r_.Throw();

    AssembleGames(r_,
                  ReadGame{*dt_, integrator_, substeps_, *horizon_, formulation_ == "direct",
                           drop_control_state_terms_, nx_, &players_},
                  scenario);
    if (r_.failed()) r_.Throw();
    return scenario;
  }

 private:
  // ---- top level

  void ReadTimeGrid() {
    dt_ = r_.RequireNumber(root_, "", "dt", Bound::kPositive);
    horizon_ = r_.RequireInteger(root_, "", "horizon", 1);
    if (horizon_ && *horizon_ > kMaxHorizon) {
      r_.Fail("horizon", "must be at most " + std::to_string(kMaxHorizon) + " steps, got " +
                             std::to_string(*horizon_));
      horizon_.reset();
    }
    // Every cost is evaluated at t_k = k·dt, which must stay a number.
    if (dt_ && horizon_ && !std::isfinite(*dt_ * *horizon_)) {
      r_.Fail("dt", "horizon * dt must be finite, got " + FormatNumber(*dt_) + " * " +
                        std::to_string(*horizon_));
      dt_.reset();
    }
    const auto integrator = r_.OptionalChoice(root_, "", "integrator", {"rk4", "euler"}, "rk4");
    integrator_ = integrator == "euler" ? Integrator::kEuler : Integrator::kRk4;
    substeps_ = r_.OptionalInteger(root_, "", "substeps", 1, 1);
    // Every rollout integrates K · substeps steps before the solver can look at its clock.
    if (horizon_ && static_cast<long long>(*horizon_) * substeps_ > kMaxIntegrationSteps) {
      r_.Fail("substeps", "horizon * substeps must be at most " +
                              std::to_string(kMaxIntegrationSteps) +
                              " integration steps per rollout, got " + std::to_string(*horizon_) +
                              " * " + std::to_string(substeps_));
    }
  }

  std::optional<double> FinalTime() const {
    if (!dt_ || !horizon_) return std::nullopt;
    return *dt_ * *horizon_;
  }

  void ReadPolylines(Scenario& scenario) {
    polylines_ = &scenario.polylines;
    const Json* section = r_.Field(root_, "", "polylines", false);
    if (section == nullptr || !r_.Object(*section, "polylines")) return;
    for (const auto& item : section->items()) {
      declared_polylines_.insert(item.key());
      const std::string path = Join("polylines", item.key());
      const Json& points = item.value();
      if (!r_.Array(points, path)) continue;
      if (points.size() < 2) {
        r_.Fail(path, "must have at least 2 points [x, y], got " + std::to_string(points.size()));
        continue;
      }
      std::vector<Point2> vertices;
      bool ok = true;
      for (std::size_t i = 0; i < points.size(); ++i) {
        const std::optional<Point2> point = r_.Point(points[i], At(path, i));
        if (!point) {
          ok = false;
        } else if (ok && !vertices.empty() &&
                   (*point - vertices.back()).norm() < kMinSegmentLength) {
          r_.Fail(At(path, i), "repeats the previous point, making a zero-length segment");
          ok = false;
        }
        if (point) vertices.push_back(*point);
      }
      if (!ok) continue;
      try {
        scenario.polylines[item.key()] = std::make_shared<const Polyline2>(std::move(vertices));
      } catch (const InvalidArgument& e) {
        r_.Fail(path, e.what());
      }
    }
  }

  void ReadFlatSection() {
    const Json* flat = r_.Field(root_, "", "flat", false);
    if (flat == nullptr) {
      formulation_ = "transform";
      return;
    }
    if (!r_.Object(*flat, "flat")) return;
    r_.CheckKeys(*flat, "flat", kFlatKeys);
    formulation_ =
        r_.OptionalChoice(*flat, "flat", "formulation", {"transform", "direct"}, "transform");
    drop_control_state_terms_ = r_.OptionalBool(*flat, "flat", "drop_control_state_terms", false);
    if (flat->contains("drop_control_state_terms") && formulation_ == "direct") {
      r_.Fail("flat.drop_control_state_terms",
              "only valid with " + r_.NameOf("flat.formulation") +
                  " \"transform\" (\"direct\" uses flat_costs as written)");
    }
    flat_solver_ = r_.Field(*flat, "flat", "solver", false);
  }

  // ---- players

  void ReadPlayers() {
    const Json* players = r_.Field(root_, "", "players", true);
    if (players == nullptr || !r_.Array(*players, "players")) return;
    if (players->empty()) r_.Fail("players", "must list at least one player");
    int offset = 0;
    for (std::size_t i = 0; i < players->size(); ++i) {
      PlayerSpec spec = ReadPlayer((*players)[i], At("players", i));
      spec.offset = offset;
      if (spec.model) offset += static_cast<int>(spec.model->states.size());
      players_.push_back(std::move(spec));
    }
    nx_ = offset;
  }

  PlayerSpec ReadPlayer(const Json& json, const std::string& path) {
    PlayerSpec spec;
    spec.path = path;
    if (!r_.Object(json, path)) return spec;
    r_.CheckKeys(json, path, AllPlayerKeys());
    spec.name = r_.RequireString(json, path, "name").value_or("");
    if (json.contains("name") && json["name"].is_string()) {
      if (spec.name.empty()) {
        r_.Fail(Join(path, "name"), "must not be empty");
      } else if (const auto it = player_paths_.find(spec.name); it != player_paths_.end()) {
        r_.Fail(Join(path, "name"),
                "duplicate player name " + Quote(spec.name) + " (also " + it->second + ")");
      } else {
        player_paths_.emplace(spec.name, path);
        player_index_.emplace(spec.name, static_cast<int>(players_.size()));
      }
    }
    const auto model =
        r_.RequireChoice(json, path, "model", NamesOf(ModelKinds(), &ModelKind::name), "model");
    if (!model) return spec;
    const ModelKind& kind = *FindByName(ModelKinds(), &ModelKind::name, *model);
    spec.model_name = kind.name;
    if (!CheckModelKeys(json, path, kind)) return spec;
    spec.model = kind.read(r_, json, path, dt_);
    if (!spec.model) return spec;

    spec.x0 = Vector::Zero(static_cast<int>(spec.model->states.size()));
    const std::string state_path = Join(path, "initial_state");
    const Json* state = r_.Field(json, path, "initial_state", true);
    if (state == nullptr || !r_.Object(*state, state_path)) return spec;
    for (const auto& item : state->items()) {
      const Names& names = spec.model->states;
      const auto it = std::find(names.begin(), names.end(), item.key());
      if (it == names.end()) {
        r_.Fail(state_path, "unknown state " + Quote(item.key()) + " of " + spec.model_name +
                                KnownList(item.key(), names));
        continue;
      }
      if (const auto value = r_.Number(item.value(), Join(state_path, item.key()))) {
        spec.x0(static_cast<int>(it - names.begin())) = *value;
      }
    }
    return spec;
  }

  void ReadCostLists(int index) {
    PlayerSpec& spec = players_[index];
    const Json* json = PlayerJson(index);
    if (json == nullptr || !spec.model) return;
    const std::string costs_path = Join(spec.path, "costs");
    if (const Json* costs = r_.Field(*json, spec.path, "costs", true)) {
      spec.costs = ReadCostList(*costs, costs_path, Context(index, false));
      spec.lane = FirstLaneCenter(*costs);
    }
    const std::string flat_path = Join(spec.path, "flat_costs");
    const Json* flat_costs = r_.Field(*json, spec.path, "flat_costs", false);
    if (spec.model->flat == nullptr) {
      // Such a player makes the flat game unavailable (Assemble says so); "direct" is no error.
      if (flat_costs != nullptr) {
        r_.Fail(flat_path, "a " + spec.model_name + " has no flat form, so it has no flat costs");
      }
    } else if (flat_costs != nullptr) {
      spec.flat_costs = ReadCostList(*flat_costs, flat_path, Context(index, true));
      if (formulation_ == "transform") {
        r_.Fail(flat_path,
                "would be ignored: flat.formulation is \"transform\", which transforms \"costs\" "
                "(set it to \"direct\" to use flat_costs, or remove them)");
      }
    } else if (formulation_ == "direct") {
      r_.Fail(flat_path, "missing; " + r_.NameOf("flat.formulation") +
                             " \"direct\" needs flat costs for every player");
    }
  }

  const Json* PlayerJson(int index) const {
    const auto it = root_.find("players");
    if (it == root_.end() || !it->is_array() || !(*it)[index].is_object()) return nullptr;
    return &(*it)[index];
  }

  // ---- cost terms

  std::vector<ParsedTerm> ReadCostList(const Json& list, const std::string& path,
                                       const TermContext& context) {
    std::vector<ParsedTerm> terms;
    if (!r_.Array(list, path)) return terms;
    std::map<std::string, std::string> names;  // term name → path of its first use
    for (std::size_t i = 0; i < list.size(); ++i) {
      if (auto term = ReadTerm(list[i], At(path, i), context, names)) {
        terms.push_back(std::move(*term));
      }
    }
    return terms;
  }

  std::optional<ParsedTerm> ReadTerm(const Json& json, const std::string& path,
                                     const TermContext& context,
                                     std::map<std::string, std::string>& names) {
    if (!r_.Object(json, path)) return std::nullopt;
    const std::size_t problems_before = r_.num_problems();
    // The allowed keys depend on the kind; without a valid one the rest cannot be checked.
    const auto kind =
        r_.RequireChoice(json, path, "kind", NamesOf(TermKinds(), &TermKind::kind), "kind");
    if (!kind) return std::nullopt;
    const TermKind& entry = *FindByName(TermKinds(), &TermKind::kind, *kind);
    Names keys = kTermKeys;
    keys.insert(keys.end(), entry.keys.begin(), entry.keys.end());
    r_.CheckKeys(json, path, keys);
    const auto weight = r_.RequireNumber(json, path, "weight", Bound::kNonNegative);

    const bool named = json.contains("name");
    const std::string name = r_.OptionalString(json, path, "name", *kind);
    const std::string name_path = named ? Join(path, "name") : path;
    if (name.empty()) {
      r_.Fail(name_path, "must not be empty");
    } else if (const auto it = names.find(name); it != names.end()) {
      r_.Fail(name_path, "duplicate cost name " + Quote(name) + " (also " + it->second + ")" +
                             (named ? "" : "; give each term a distinct \"name\""));
    } else {
      names.emplace(name, path);
    }

    std::optional<double> start_time;
    if (const Json* value = r_.Field(json, path, "start_time", false)) {
      const std::string time_path = Join(path, "start_time");
      start_time = r_.Number(*value, time_path, Bound::kNonNegative);
      const std::optional<double> final_time = FinalTime();
      if (start_time && final_time && *start_time > *final_time + kTimeSlack) {
        r_.Fail(time_path, "is after the game's end (horizon * dt = " + FormatNumber(*final_time) +
                               " s), so the term would never count");
      }
    }

    bool on_input = false;
    if (entry.reads_position && !context.player->position(context.flat)) {
      r_.Fail(Join(path, "kind"), Quote(*kind) + " reads the player's position (px, py), which " +
                                      WithArticle(context.model_name()) + " has not");
      return std::nullopt;
    }
    const TermFactory make = entry.read(r_, json, path, context, &on_input);
    if (!make || r_.num_problems() != problems_before) return std::nullopt;
    try {
      std::shared_ptr<const CostTerm> term = make(name, *weight);
      if (start_time) term = std::make_shared<FinalTimeCost>(std::move(term), *start_time);
      return ParsedTerm{std::move(term), on_input, path};
    } catch (const InvalidArgument& e) {
      r_.Fail(path, e.what());
      return std::nullopt;
    }
  }

  // Two players who start at the same point leave a proximity cost between them without a
  // direction (ProximityCost's gradient is 0 there), so the solvers could not separate them.
  void CheckColocatedStarts() {
    for (std::size_t i = 0; i < players_.size(); ++i) {
      const Json& costs = (*PlayerJson(static_cast<int>(i)))["costs"];
      for (std::size_t t = 0; t < costs.size(); ++t) {
        if (costs[t]["kind"] != "proximity") continue;
        const PlayerSpec& player = players_[i];
        const PlayerSpec& other = players_[player_index_.at(costs[t]["other"].get<std::string>())];
        // A proximity term was read, so both models have a position.
        const PositionDims a = player.model->position(false).value();
        const PositionDims b = other.model->position(false).value();
        const Vector p{{player.x0(a.x), player.x0(a.y)}};
        const Vector q{{other.x0(b.x), other.x0(b.y)}};
        if (std::hypot(p(0) - q(0), p(1) - q(1)) >= kMinStartDistance) continue;
        r_.Fail(Join(player.path, "initial_state"),
                "starts at the position (" + FormatNumber(p(0)) + ", " + FormatNumber(p(1)) +
                    ") of " + Quote(other.name) + " (" + other.path + "): the proximity cost " +
                    At(Join(player.path, "costs"), t) +
                    " between them has no direction at zero distance; move one start");
        return;
      }
    }
  }

  TermContext Context(int index, bool flat) const {
    return TermContext{&players_[index],    index, flat, &players_, &player_index_, polylines_,
                       &declared_polylines_};
  }

  // Keys of every model are known keys (so that a typo gets a suggestion); a key of another
  // model than the player's is reported as such.
  static const Names& AllPlayerKeys() {
    static const auto* const keys = [] {
      auto* all = new Names{kPlayerKeys[0], kPlayerKeys[1]};
      for (const ModelKind& kind : ModelKinds()) {
        for (const std::string& key : kind.keys) {
          if (std::find(all->begin(), all->end(), key) == all->end()) all->push_back(key);
        }
      }
      all->insert(all->end(), kPlayerKeys.begin() + 2, kPlayerKeys.end());
      return all;
    }();
    return *keys;
  }

  bool CheckModelKeys(const Json& json, const std::string& path, const ModelKind& kind) {
    bool ok = true;
    for (const ModelKind& other : ModelKinds()) {
      for (const std::string& key : other.keys) {
        if (!json.contains(key) ||
            std::find(kind.keys.begin(), kind.keys.end(), key) != kind.keys.end()) {
          continue;
        }
        Names owners;
        for (const ModelKind& owner : ModelKinds()) {
          if (std::find(owner.keys.begin(), owner.keys.end(), key) != owner.keys.end()) {
            owners.push_back(owner.name);
          }
        }
        std::string models;
        for (const std::string& owner : owners) {
          models += (models.empty() ? "" : " or ") + WithArticle(owner);
        }
        r_.Fail(Join(path, key),
                "only valid for " + models + " (this player is " + WithArticle(kind.name) + ")");
        ok = false;
      }
    }
    return ok;
  }

  Reader& r_;
  const Json& root_;
  std::string source_;

  std::optional<double> dt_;
  std::optional<int> horizon_;
  Integrator integrator_{Integrator::kRk4};
  int substeps_{1};
  const std::map<std::string, std::shared_ptr<const Polyline2>>* polylines_{nullptr};
  std::set<std::string> declared_polylines_;  // valid or not
  std::optional<std::string> formulation_;    // nullopt when invalid
  bool drop_control_state_terms_{false};
  const Json* flat_solver_{nullptr};
  std::vector<PlayerSpec> players_;
  std::map<std::string, std::string> player_paths_;
  std::map<std::string, int> player_index_;
  int nx_{0};
};

// ---------------------------------------------------------------------------------------
// Overrides (ScenarioOverride): values put into the file's JSON before it is read, so that
// they are checked, and reported, as the file's own.

/// The object at the dotted `path` ("" for the root), made where absent if `make`; nullptr
/// where there is none, or the file has something else there (the builder reports that).
Json* ObjectAt(Json& root, const std::string& path, bool make) {
  Json* node = &root;
  for (std::size_t start = 0; start < path.size();) {
    const std::size_t dot = std::min(path.find('.', start), path.size());
    const std::string key = path.substr(start, dot - start);
    if (!make && !node->contains(key)) return nullptr;
    Json& child = (*node)[key];
    if (child.is_null()) child = Json::object();
    if (!child.is_object()) return nullptr;
    node = &child;
    start = dot + 1;
  }
  return node;
}

const ScenarioOverride* FindOverride(const ScenarioOverrides& overrides, const std::string& path) {
  const auto it = std::find_if(overrides.begin(), overrides.end(),
                               [&](const ScenarioOverride& o) { return o.path == path; });
  return it == overrides.end() ? nullptr : &*it;
}

void ApplyOverrides(Json& root, const ScenarioOverrides& overrides, Reader& reader) {
  for (const ScenarioOverride& o : overrides) {
    reader.Rename(o.path, o.name);
    const std::size_t dot = o.path.rfind('.');
    const std::string parent = dot == std::string::npos ? "" : o.path.substr(0, dot);
    const std::string key = o.path.substr(parent.empty() ? 0 : dot + 1);
    Json* object = ObjectAt(root, parent, true);
    if (object == nullptr) continue;
    (*object)[key] = std::visit([](const auto& value) { return Json(value); }, o.value);
    // A `solver` value is for both solvers: the flat solver's own would replace it.
    Json* flat_solver = parent == "solver" ? ObjectAt(root, "flat.solver", false) : nullptr;
    if (flat_solver != nullptr) flat_solver->erase(key);
  }
  // What the chosen formulation would ignore goes: flat_costs under the transform, and the
  // transform's drop_control_state_terms under "direct" (unless given too).
  const ScenarioOverride* formulation = FindOverride(overrides, "flat.formulation");
  const auto* chosen = formulation ? std::get_if<std::string>(&formulation->value) : nullptr;
  if (chosen == nullptr) return;
  Json* flat = ObjectAt(root, "flat", false);
  if (*chosen == "direct" && flat != nullptr &&
      FindOverride(overrides, "flat.drop_control_state_terms") == nullptr) {
    flat->erase("drop_control_state_terms");
  }
  const auto players = root.find("players");
  if (*chosen != "transform" || players == root.end() || !players->is_array()) return;
  for (Json& player : *players) {
    if (player.is_object()) player.erase("flat_costs");
  }
}

Scenario Parse(const std::string& text, const std::string& source,
               const ScenarioOverrides& overrides) {
  Reader reader(source);
  Json root = ParseJson(text, source, reader);
  ApplyOverrides(root, overrides, reader);
  return ScenarioBuilder(reader, root, source).Build();
}

}  // namespace

Scenario ParseScenario(const std::string& text, const std::string& source,
                       const ScenarioOverrides& overrides) {
  // Whatever goes wrong inside, callers see one exception type with the source named.
  try {
    return Parse(text, source, overrides);
  } catch (const ScenarioError&) {
    throw;
  } catch (const std::exception& e) {
    throw ScenarioError(source + ": " + e.what());
  }
}

std::string OverrideScenarioText(const std::string& text, const std::string& source,
                                 const ScenarioOverrides& overrides) {
  Reader reader(source);
  Json root = ParseJson(text, source, reader);
  ApplyOverrides(root, overrides, reader);
  return root.dump();
}

std::string ReadScenarioFile(const std::string& path) {
  std::error_code error;
  if (std::filesystem::is_directory(path, error)) {
    throw ScenarioError(path + ": cannot read: it is a directory");
  }
  std::ifstream file(path, std::ios::binary);
  if (!file) {
    throw ScenarioError(path + ": cannot open: " + std::strerror(errno));
  }
  std::string text;
  char buffer[1 << 16];
  while (file.read(buffer, sizeof buffer) || file.gcount() > 0) {
    text.append(buffer, static_cast<std::size_t>(file.gcount()));
    if (text.size() > kMaxFileBytes) {
      throw ScenarioError(path + ": larger than " + std::to_string(kMaxFileBytes >> 20) +
                          " MiB, which is no scenario file");
    }
  }
  if (file.bad()) throw ScenarioError(path + ": cannot read: " + std::strerror(errno));
  return text;
}

Scenario LoadScenarioFile(const std::string& path, const ScenarioOverrides& overrides) {
  return ParseScenario(ReadScenarioFile(path), path, overrides);
}

ScenarioFormat DescribeScenarioFormat() {
  ScenarioFormat format{kTopKeys, kPlayerKeys, kTermKeys, kFlatKeys, kSolverKeys, {}, {}};
  for (const ModelKind& kind : ModelKinds()) format.model_keys[kind.name] = kind.keys;
  for (const TermKind& kind : TermKinds()) format.kind_keys[kind.kind] = kind.keys;
  return format;
}

}  // namespace flinq
