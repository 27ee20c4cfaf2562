// SPDX-License-Identifier: BSD-3-Clause
// Scenario files (docs/scenarios.md). The loader reads the whole file before it reports
// anything, so that one run lists every problem with its JSON path; nothing is built unless
// the whole file is valid.
#include <algorithm>
#include <cerrno>
#include <climits>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <sstream>
#include <utility>

#include "flinq/costs/basic_terms.hpp"
#include "flinq/costs/geometric_terms.hpp"
#include "flinq/costs/player_cost.hpp"
#include "flinq/flat/transformed_cost.hpp"
#include "flinq/models/car_6d.hpp"
#include "flinq/models/flat_car_6d.hpp"
#include "flinq/models/flat_joint_dynamics.hpp"
#include "flinq/models/flat_unicycle_4d.hpp"
#include "flinq/models/joint_dynamics.hpp"
#include "flinq/models/unicycle_4d.hpp"
#include "flinq/scenarios/scenario.hpp"

namespace flinq {
namespace {

// Keeps keys in file order, so that problems are listed in the order a reader meets them.
using Json = nlohmann::ordered_json;
using Names = std::vector<std::string>;

constexpr std::size_t kMaxListedProblems = 100;
constexpr std::uintmax_t kMaxFileBytes = 64u << 20;  // far beyond any game; stops /dev/zero
constexpr double kTimeSlack = 1e-9;                  // as FinalTimeCost's rounding allowance
constexpr double kMinSegmentLength = 1e-9;           // as Polyline2's
// The solvers keep matrices for every step (tens of kB each for the bundled games), and
// count steps in int: longer games would exhaust memory or overflow.
constexpr int kMaxHorizon = 10000;

// ---------------------------------------------------------------------------------------
// Message formatting

std::string Join(const std::string& path, const std::string& key) {
  return path.empty() ? key : path + "." + key;
}

std::string At(const std::string& path, std::size_t index) {
  return path + "[" + std::to_string(index) + "]";
}

// A user string in quotes, shortened (at a UTF-8 boundary) so a huge value cannot flood
// the report.
std::string Quote(const std::string& text) {
  constexpr std::size_t kMaxChars = 40;
  if (text.size() <= kMaxChars) return "\"" + text + "\"";
  std::size_t end = kMaxChars;
  while (end > 0 && (static_cast<unsigned char>(text[end]) & 0xC0) == 0x80) --end;
  return "\"" + text.substr(0, end) + "...\"";
}

std::string List(const Names& names) {
  std::string out;
  for (const std::string& name : names) out += (out.empty() ? "" : ", ") + name;
  return out;
}

std::string QuotedList(const Names& names) {
  std::string out;
  for (const std::string& name : names) out += (out.empty() ? "" : ", ") + Quote(name);
  return out;
}

// "1 entry", "3 entries".
std::string Entries(std::size_t count) {
  return std::to_string(count) + (count == 1 ? " entry" : " entries");
}

// "a state", "an input".
std::string WithArticle(const std::string& word) {
  const bool vowel = !word.empty() && std::string("aeiou").find(word[0]) != std::string::npos;
  return (vowel ? "an " : "a ") + word;
}

std::string FormatNumber(double value) {
  std::ostringstream out;
  out << value;
  return out.str();
}

// A JSON value as it appears in a message: scalars as written, containers by their type.
std::string Describe(const Json& value) {
  if (value.is_number_float()) return FormatNumber(value.get<double>());
  if (value.is_number() || value.is_boolean() || value.is_null()) return value.dump();
  if (value.is_string()) return Quote(value.get<std::string>());
  return value.type_name();
}

// Optimal string alignment distance, so that a transposition ("wieght") is one edit.
std::size_t EditDistance(const std::string& a, const std::string& b) {
  std::vector<std::vector<std::size_t>> d(a.size() + 1, std::vector<std::size_t>(b.size() + 1));
  for (std::size_t i = 0; i <= a.size(); ++i) d[i][0] = i;
  for (std::size_t j = 0; j <= b.size(); ++j) d[0][j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t cost = a[i - 1] == b[j - 1] ? 0 : 1;
      d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + cost});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1]) {
        d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
      }
    }
  }
  return d[a.size()][b.size()];
}

// " (did you mean "x"? known: a, b)" or " (known: a, b)". A suggestion is made only when one
// known word is closest: "lane9" is as close to "lane1" as to "lane2".
std::string KnownList(const std::string& word, const Names& known) {
  constexpr std::size_t kMaxSuggestedLength = 64;  // longer words are not typos of ours
  std::size_t best = word.size() <= 4 ? 1 : 2;     // farther words are no suggestion
  std::vector<const std::string*> closest;
  if (word.size() <= kMaxSuggestedLength) {
    for (const std::string& candidate : known) {
      const std::size_t distance = EditDistance(word, candidate);
      if (distance > best) continue;
      if (distance < best) closest.clear();
      best = distance;
      closest.push_back(&candidate);
    }
  }
  const std::string hint = closest.size() == 1 ? "did you mean " + Quote(*closest[0]) + "? " : "";
  return " (" + hint + "known: " + List(known) + ")";
}

// nlohmann's message without its "[json.exception.…] " prefix, and ASCII only: it may quote
// the offending (possibly ill-formed UTF-8) bytes.
std::string JsonMessage(const std::exception& error) {
  std::string message = error.what();
  const std::size_t prefix_end = message.find("] ");
  if (message.rfind("[json.exception.", 0) == 0 && prefix_end != std::string::npos) {
    message.erase(0, prefix_end + 2);
  }
  for (char& c : message) {
    if (static_cast<unsigned char>(c) >= 0x80) c = '?';
  }
  return message;
}

// ---------------------------------------------------------------------------------------
// Reader: typed access to JSON values that records every problem with its path.

enum class Bound { kAny, kPositive, kNonNegative };

class Reader {
 public:
  explicit Reader(std::string source) : source_(std::move(source)) {}

  void Fail(const std::string& path, const std::string& reason) {
    problems_.push_back((path.empty() ? "top level" : path) + ": " + reason);
  }
  std::size_t num_problems() const { return problems_.size(); }
  bool failed() const { return !problems_.empty(); }

  [[noreturn]] void Throw() const {
    std::string text;
    const std::size_t listed = std::min(problems_.size(), kMaxListedProblems);
    for (std::size_t i = 0; i < listed; ++i) {
      text += (i == 0 ? "" : "\n") + source_ + ": " + problems_[i];
    }
    if (problems_.size() > listed) {
      text += "\n" + source_ + ": ... and " + std::to_string(problems_.size() - listed) +
              " more problems";
    }
    throw ScenarioError(text);
  }

  // Checks of one value at `path`; each reports its own problem and returns false/nullopt.

  bool Object(const Json& value, const std::string& path) {
    if (value.is_object()) return true;
    Fail(path, "must be an object, got " + std::string(value.type_name()));
    return false;
  }

  bool Array(const Json& value, const std::string& path) {
    if (value.is_array()) return true;
    Fail(path, "must be an array, got " + std::string(value.type_name()));
    return false;
  }

  std::optional<double> Number(const Json& value, const std::string& path,
                               Bound bound = Bound::kAny) {
    static const char* const kWanted[] = {"a finite number", "a positive finite number",
                                          "a non-negative finite number"};
    const std::string wanted = kWanted[static_cast<int>(bound)];
    if (!value.is_number()) {
      Fail(path, "must be a number, got " + std::string(value.type_name()));
      return std::nullopt;
    }
    const double number = value.get<double>();
    const bool ok = std::isfinite(number) && (bound != Bound::kPositive || number > 0.0) &&
                    (bound != Bound::kNonNegative || number >= 0.0);
    if (!ok) {
      Fail(path, "must be " + wanted + ", got " + Describe(value));
      return std::nullopt;
    }
    return number;
  }

  std::optional<int> Integer(const Json& value, const std::string& path, int min = INT_MIN) {
    const std::string wanted =
        "must be an integer" + (min == INT_MIN ? std::string() : " >= " + std::to_string(min));
    if (!value.is_number()) {
      Fail(path, wanted + ", got " + std::string(value.type_name()));
      return std::nullopt;
    }
    // A double holds every int exactly; larger integers fail the range check anyway.
    const double number = value.get<double>();
    if (!std::isfinite(number) || number != std::floor(number) || number < min ||
        number > INT_MAX) {
      Fail(path, wanted + (number > INT_MAX ? " and at most " + std::to_string(INT_MAX) : "") +
                     ", got " + Describe(value));
      return std::nullopt;
    }
    return static_cast<int>(number);
  }

  std::optional<std::string> String(const Json& value, const std::string& path) {
    if (value.is_string()) return value.get<std::string>();
    Fail(path, "must be a string, got " + std::string(value.type_name()));
    return std::nullopt;
  }

  std::optional<bool> Bool(const Json& value, const std::string& path) {
    if (value.is_boolean()) return value.get<bool>();
    Fail(path, "must be true or false, got " + Describe(value));
    return std::nullopt;
  }

  // One of `choices`; `what` (e.g. "model") words the message as "unknown model …".
  std::optional<std::string> Choice(const Json& value, const std::string& path,
                                    const Names& choices, const char* what = nullptr) {
    const std::optional<std::string> text = String(value, path);
    if (!text) return std::nullopt;
    if (std::find(choices.begin(), choices.end(), *text) != choices.end()) return text;
    if (what != nullptr) {
      Fail(path, "unknown " + std::string(what) + " " + Quote(*text) + KnownList(*text, choices));
    } else {
      Fail(path, "must be one of " + QuotedList(choices) + ", got " + Quote(*text));
    }
    return std::nullopt;
  }

  std::optional<Point2> Point(const Json& value, const std::string& path) {
    if (!value.is_array() || value.size() != 2) {
      Fail(path, "must be a point [x, y], got " + (value.is_array()
                                                       ? "an array of " + Entries(value.size())
                                                       : std::string(value.type_name())));
      return std::nullopt;
    }
    const std::optional<double> x = Number(value[0], At(path, 0));
    const std::optional<double> y = Number(value[1], At(path, 1));
    if (!x || !y) return std::nullopt;
    return Point2(*x, *y);
  }

  // Keyed access in the object `object` at `path`.

  // The value of `key`, or nullptr when absent (a problem if `required`).
  const Json* Field(const Json& object, const std::string& path, const char* key, bool required) {
    const auto it = object.find(key);
    if (it != object.end()) return &*it;
    if (required) Fail(Join(path, key), "missing (required)");
    return nullptr;
  }

  void CheckKeys(const Json& object, const std::string& path, const Names& allowed) {
    for (const auto& item : object.items()) {
      if (std::find(allowed.begin(), allowed.end(), item.key()) == allowed.end()) {
        Fail(path, "unknown key " + Quote(item.key()) + KnownList(item.key(), allowed));
      }
    }
  }

  std::optional<double> RequireNumber(const Json& object, const std::string& path, const char* key,
                                      Bound bound = Bound::kAny) {
    const Json* value = Field(object, path, key, true);
    return value ? Number(*value, Join(path, key), bound) : std::nullopt;
  }
  double OptionalNumber(const Json& object, const std::string& path, const char* key,
                        double fallback, Bound bound = Bound::kAny) {
    const Json* value = Field(object, path, key, false);
    return value ? Number(*value, Join(path, key), bound).value_or(fallback) : fallback;
  }
  std::optional<int> RequireInteger(const Json& object, const std::string& path, const char* key,
                                    int min) {
    const Json* value = Field(object, path, key, true);
    return value ? Integer(*value, Join(path, key), min) : std::nullopt;
  }
  int OptionalInteger(const Json& object, const std::string& path, const char* key, int fallback,
                      int min) {
    const Json* value = Field(object, path, key, false);
    return value ? Integer(*value, Join(path, key), min).value_or(fallback) : fallback;
  }
  std::optional<std::string> RequireString(const Json& object, const std::string& path,
                                           const char* key) {
    const Json* value = Field(object, path, key, true);
    return value ? String(*value, Join(path, key)) : std::nullopt;
  }
  std::string OptionalString(const Json& object, const std::string& path, const char* key,
                             const std::string& fallback) {
    const Json* value = Field(object, path, key, false);
    return value ? String(*value, Join(path, key)).value_or(fallback) : fallback;
  }
  bool OptionalBool(const Json& object, const std::string& path, const char* key, bool fallback) {
    const Json* value = Field(object, path, key, false);
    return value ? Bool(*value, Join(path, key)).value_or(fallback) : fallback;
  }
  std::optional<std::string> RequireChoice(const Json& object, const std::string& path,
                                           const char* key, const Names& choices,
                                           const char* what = nullptr) {
    const Json* value = Field(object, path, key, true);
    return value ? Choice(*value, Join(path, key), choices, what) : std::nullopt;
  }
  // The fallback on absence; nullopt only for an invalid value.
  std::optional<std::string> OptionalChoice(const Json& object, const std::string& path,
                                            const char* key, const Names& choices,
                                            const std::string& fallback) {
    const Json* value = Field(object, path, key, false);
    return value ? Choice(*value, Join(path, key), choices) : fallback;
  }
  std::optional<Point2> RequirePoint(const Json& object, const std::string& path, const char* key) {
    const Json* value = Field(object, path, key, true);
    return value ? Point(*value, Join(path, key)) : std::nullopt;
  }

 private:
  std::string source_;
  std::vector<std::string> problems_;
};

// ---------------------------------------------------------------------------------------
// Parsing. JSON itself keeps only the last of repeated keys; a repeated key is a typo (or a
// forgotten edit) that must not be silently ignored, so the parser callback reports it.

class JsonPathTracker {
 public:
  explicit JsonPathTracker(Reader& reader) : reader_(reader) {}

  bool operator()(int /*depth*/, Json::parse_event_t event, Json& parsed) {
    using Event = Json::parse_event_t;
    switch (event) {
      case Event::object_start:
      case Event::array_start:
        stack_.push_back(Frame{event == Event::object_start, {}, {}, 0});
        break;
      case Event::object_end:
      case Event::array_end:
        if (!stack_.empty()) stack_.pop_back();
        NextEntry();
        break;
      case Event::key: {
        Frame& top = stack_.back();
        top.key = parsed.get<std::string>();
        if (!top.keys.insert(top.key).second) {
          reader_.Fail(
              PathTo(stack_.size() - 1),
              "duplicate key " + Quote(top.key) + " (JSON would silently keep only the last one)");
        }
        break;
      }
      case Event::value:
        NextEntry();
        break;
    }
    return true;
  }

  // Path of the value being parsed (where the parser stopped, after an exception).
  std::string CurrentPath() const { return PathTo(stack_.size()); }

 private:
  // Only the last key or index of each level is kept, and paths are put together on demand,
  // so that deep nesting costs linear memory.
  struct Frame {
    bool is_object;
    std::set<std::string> keys;
    std::string key;    // of the entry being parsed
    std::size_t index;  // of the entry being parsed
  };

  void NextEntry() {
    if (!stack_.empty() && !stack_.back().is_object) ++stack_.back().index;
  }

  // Path of the container `depth` levels down (the root at 0).
  std::string PathTo(std::size_t depth) const {
    std::string path;
    for (std::size_t i = 0; i < depth && i < stack_.size(); ++i) {
      path = stack_[i].is_object ? Join(path, stack_[i].key) : At(path, stack_[i].index);
    }
    return path;
  }

  Reader& reader_;
  std::vector<Frame> stack_;
};

// ---------------------------------------------------------------------------------------
// The schema

struct ModelInfo {
  std::string name;
  bool is_car;
  Names states, inputs, flat_states, flat_inputs;
};

// Never destroyed, as static storage must be trivially destructible.
const std::vector<ModelInfo>& Models() {
  static const auto* const models = new std::vector<ModelInfo>{
      {"Car6D",
       true,
       Car6D().state_names(),
       Car6D().input_names(),
       {"px", "py", "vx", "vy", "ax", "ay"},
       {"zx", "zy"}},
      {"Unicycle4D",
       false,
       Unicycle4D().state_names(),
       Unicycle4D().input_names(),
       {"px", "py", "vx", "vy"},
       {"zx", "zy"}},
  };
  return *models;
}

Names ModelNames() {
  Names names;
  for (const ModelInfo& model : Models()) names.push_back(model.name);
  return names;
}

const ModelInfo* FindModel(const std::string& name) {
  for (const ModelInfo& model : Models()) {
    if (model.name == name) return &model;
  }
  return nullptr;
}

template <std::size_t N>
Names ToNames(const char* const (&names)[N]) {
  return Names(std::begin(names), std::end(names));
}

constexpr const char* kTopKeys[] = {"name",     "description", "dt",      "horizon", "integrator",
                                    "substeps", "polylines",   "players", "solver",  "flat"};
constexpr const char* kPlayerKeys[] = {"name",          "model", "inter_axle_length", "min_speed",
                                       "initial_state", "costs", "flat_costs"};
constexpr const char* kFlatKeys[] = {"formulation", "drop_control_state_terms", "solver"};
constexpr const char* kCommonTermKeys[] = {"kind", "name", "weight", "start_time"};

struct KindInfo {
  std::string kind;
  Names keys;  // besides kCommonTermKeys
};

const std::vector<KindInfo>& Kinds() {
  static const auto* const kinds = new std::vector<KindInfo>{
      {"quadratic", {"dims", "nominal", "on"}},
      {"semiquadratic", {"dim", "threshold", "side", "on"}},
      {"quadratic_norm", {"dims", "nominal"}},
      {"semiquadratic_norm", {"dims", "threshold", "side"}},
      {"goal", {"position"}},
      {"lane_center", {"polyline"}},
      {"lane_boundary", {"polyline", "offset", "side"}},
      {"route_progress", {"polyline", "speed", "initial_arc_length", "initial_time"}},
      {"proximity", {"other", "threshold"}},
  };
  return *kinds;
}

Names KindNames() {
  Names names;
  for (const KindInfo& info : Kinds()) names.push_back(info.kind);
  return names;
}

Names TermKeys(const std::string& kind) {
  Names keys = ToNames(kCommonTermKeys);
  for (const KindInfo& info : Kinds()) {
    if (info.kind == kind) keys.insert(keys.end(), info.keys.begin(), info.keys.end());
  }
  return keys;
}

// Solver options read as numbers, each with where it goes in IlqOptions.
struct NumberOption {
  const char* key;
  void (*set)(IlqOptions&, double);
};
const NumberOption kNumberOptions[] = {
    {"eta0", [](IlqOptions& o, double v) { o.initial_step = v; }},
    {"epsilon", [](IlqOptions& o, double v) { o.trust_region = v; }},
    {"tolerance", [](IlqOptions& o, double v) { o.convergence_tolerance = v; }},
    {"step_decay", [](IlqOptions& o, double v) { o.step_decay = v; }},
    {"control_regularization", [](IlqOptions& o, double v) { o.control_regularization = v; }},
    {"max_time_s", [](IlqOptions& o, double v) { o.max_time_s = v; }},
};
struct IntegerOption {
  const char* key;
  void (*set)(IlqOptions&, int);
};
const IntegerOption kIntegerOptions[] = {
    {"max_iterations", [](IlqOptions& o, int v) { o.max_iterations = v; }},
    {"max_backtracks", [](IlqOptions& o, int v) { o.max_backtracks = v; }},
};
constexpr const char* kSolverKeys[] = {"eta0",
                                       "epsilon",
                                       "trust_region_dims",
                                       "trust_region_in_x",
                                       "tolerance",
                                       "max_iterations",
                                       "max_backtracks",
                                       "step_decay",
                                       "control_regularization",
                                       "max_time_s"};

// ---------------------------------------------------------------------------------------
// The builder: reads the file into specs (collecting problems), then assembles the games.

using TermFactory =
    std::function<std::shared_ptr<const CostTerm>(const std::string& name, double weight)>;

struct ParsedTerm {
  std::shared_ptr<const CostTerm> term;
  bool on_input;
  std::string path;
};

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

struct PlayerSpec {
  std::string path;
  std::string name;
  const ModelInfo* model{nullptr};  // null when unknown: its state names are unknown too
  double inter_axle_length{4.0};
  double min_speed{0.01};
  Vector x0;
  int offset{0};  // of its state in the joint state (the same in x and ξ)
  std::vector<ParsedTerm> costs, flat_costs;
  std::string lane;  // polyline of its first lane_center term, if any
};

// What a cost list's terms need to know about their player and its list.
struct TermContext {
  const PlayerSpec* player;
  int index;  // of the player in the file's list
  bool flat;  // a flat_costs list: names are ξ and z
  const std::string& model_name() const { return player->model->name; }
  const Names& states() const { return flat ? player->model->flat_states : player->model->states; }
  const Names& inputs() const { return flat ? player->model->flat_inputs : player->model->inputs; }
  std::string state_word() const { return flat ? "flat state" : "state"; }
  std::string input_word() const { return flat ? "flat input" : "input"; }
  PositionDims position() const { return {player->offset, player->offset + 1}; }
};

class ScenarioBuilder {
 public:
  ScenarioBuilder(Reader& reader, const Json& root, std::string source)
      : r_(reader), root_(root), source_(std::move(source)) {}

  Scenario Build() {
    Scenario scenario;
    scenario.source = source_;
    r_.CheckKeys(root_, "", ToNames(kTopKeys));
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
    scenario.baseline_options = ReadOptions(solver, "solver", IlqOptions{}, false);
    scenario.flat_options =
        ReadOptions(flat_solver_, "flat.solver", scenario.baseline_options, true);
    // Each option was validated on its own; this catches what only their combination breaks.
    if (!r_.failed()) {
      ValidateOptions(scenario.baseline_options, "solver");
      ValidateOptions(scenario.flat_options, "flat.solver");
    }
    scenario.flat_formulation = formulation_.value_or("transform");
    if (r_.failed()) r_.Throw();

    Assemble(scenario);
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
    r_.CheckKeys(*flat, "flat", ToNames(kFlatKeys));
    formulation_ =
        r_.OptionalChoice(*flat, "flat", "formulation", {"transform", "direct"}, "transform");
    drop_control_state_terms_ = r_.OptionalBool(*flat, "flat", "drop_control_state_terms", false);
    if (flat->contains("drop_control_state_terms") && formulation_ == "direct") {
      r_.Fail("flat.drop_control_state_terms",
              "only valid with flat.formulation \"transform\" (\"direct\" uses flat_costs as "
              "written)");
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
      if (spec.model != nullptr) offset += static_cast<int>(spec.model->states.size());
      players_.push_back(std::move(spec));
    }
    nx_ = offset;
  }

  PlayerSpec ReadPlayer(const Json& json, const std::string& path) {
    PlayerSpec spec;
    spec.path = path;
    if (!r_.Object(json, path)) return spec;
    r_.CheckKeys(json, path, ToNames(kPlayerKeys));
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
    if (const auto model = r_.RequireChoice(json, path, "model", ModelNames(), "model")) {
      spec.model = FindModel(*model);
    }
    if (const Json* length = r_.Field(json, path, "inter_axle_length", false)) {
      if (spec.model != nullptr && !spec.model->is_car) {
        r_.Fail(Join(path, "inter_axle_length"),
                "only valid for a Car6D (this player is a " + spec.model->name + ")");
      } else {
        spec.inter_axle_length =
            r_.Number(*length, Join(path, "inter_axle_length"), Bound::kPositive).value_or(4.0);
      }
    }
    spec.min_speed = r_.OptionalNumber(json, path, "min_speed", 0.01, Bound::kPositive);
    if (spec.model == nullptr) return spec;

    spec.x0 = Vector::Zero(static_cast<int>(spec.model->states.size()));
    const std::string state_path = Join(path, "initial_state");
    const Json* state = r_.Field(json, path, "initial_state", true);
    if (state == nullptr || !r_.Object(*state, state_path)) return spec;
    for (const auto& item : state->items()) {
      const Names& names = spec.model->states;
      const auto it = std::find(names.begin(), names.end(), item.key());
      if (it == names.end()) {
        r_.Fail(state_path, "unknown state " + Quote(item.key()) + " of " + spec.model->name +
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
    if (json == nullptr || spec.model == nullptr) return;
    const std::string costs_path = Join(spec.path, "costs");
    if (const Json* costs = r_.Field(*json, spec.path, "costs", true)) {
      spec.costs = ReadCostList(*costs, costs_path, TermContext{&spec, index, false});
      spec.lane = FirstLaneCenter(*costs);
    }
    const std::string flat_path = Join(spec.path, "flat_costs");
    const Json* flat_costs = r_.Field(*json, spec.path, "flat_costs", false);
    if (flat_costs != nullptr) {
      spec.flat_costs = ReadCostList(*flat_costs, flat_path, TermContext{&spec, index, true});
      if (formulation_ == "transform") {
        r_.Fail(flat_path,
                "would be ignored: flat.formulation is \"transform\", which transforms \"costs\" "
                "(set it to \"direct\" to use flat_costs, or remove them)");
      }
    } else if (formulation_ == "direct") {
      r_.Fail(flat_path, "missing; flat.formulation \"direct\" needs flat costs for every player");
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
    const auto kind = r_.RequireChoice(json, path, "kind", KindNames(), "kind");
    if (!kind) return std::nullopt;
    r_.CheckKeys(json, path, TermKeys(*kind));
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
    const TermFactory make = ReadKind(*kind, json, path, context, &on_input);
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

  // Reads the kind's own keys; an empty factory when any is invalid (already reported).
  TermFactory ReadKind(const std::string& kind, const Json& json, const std::string& path,
                       const TermContext& context, bool* on_input) {
    const PositionDims own = context.position();
    if (kind == "quadratic") {
      *on_input = ReadOn(json, path);
      const auto dims = ReadDims(json, path, context, *on_input, 0);
      const auto nominal = ReadNominal(json, path, dims ? static_cast<int>(dims->size()) : -1);
      if (!dims || !nominal) return {};
      return [dims = *dims, nominal = *nominal](const std::string& name, double weight) {
        return std::make_shared<QuadraticCost>(name, weight, dims, nominal);
      };
    }
    if (kind == "semiquadratic") {
      *on_input = ReadOn(json, path);
      const Json* dim_json = r_.Field(json, path, "dim", true);
      const auto dim =
          dim_json ? ReadDim(*dim_json, Join(path, "dim"), context, *on_input) : std::nullopt;
      const auto threshold = r_.RequireNumber(json, path, "threshold");
      const auto side = ReadSide(json, path);
      if (!dim || !threshold || !side) return {};
      return [dim = *dim, threshold = *threshold, side = *side](const std::string& name,
                                                                double weight) {
        return std::make_shared<SemiquadraticCost>(name, weight, dim, threshold, side);
      };
    }
    if (kind == "quadratic_norm") {
      const auto dims = ReadDims(json, path, context, false, 2);
      const double nominal = r_.OptionalNumber(json, path, "nominal", 0.0);
      if (!dims) return {};
      return [dims = *dims, nominal](const std::string& name, double weight) {
        return std::make_shared<QuadraticNormCost>(name, weight, dims[0], dims[1], nominal);
      };
    }
    if (kind == "semiquadratic_norm") {
      const auto dims = ReadDims(json, path, context, false, 2);
      const auto threshold = r_.RequireNumber(json, path, "threshold");
      const auto side = ReadSide(json, path);
      if (!dims || !threshold || !side) return {};
      return [dims = *dims, threshold = *threshold, side = *side](const std::string& name,
                                                                  double weight) {
        return std::make_shared<SemiquadraticNormCost>(name, weight, dims[0], dims[1], threshold,
                                                       side);
      };
    }
    if (kind == "goal") {
      const auto goal = r_.RequirePoint(json, path, "position");
      if (!goal) return {};
      return [own, goal = *goal](const std::string& name, double weight) {
        return std::make_shared<QuadraticCost>(name, weight, std::vector<int>{own.x, own.y},
                                               std::vector<double>{goal.x(), goal.y()});
      };
    }
    if (kind == "lane_center") {
      const auto lane = ReadPolylineRef(json, path);
      if (!lane) return {};
      return [own, lane = *lane](const std::string& name, double weight) {
        return std::make_shared<LaneCenterCost>(name, weight, lane, own);
      };
    }
    if (kind == "lane_boundary") {
      const auto lane = ReadPolylineRef(json, path);
      const auto offset = r_.RequireNumber(json, path, "offset");
      const auto side = ReadSide(json, path);
      if (!lane || !offset || !side) return {};
      return [own, lane = *lane, offset = *offset, side = *side](const std::string& name,
                                                                 double weight) {
        return std::make_shared<LaneBoundaryCost>(name, weight, lane, own, offset, side);
      };
    }
    if (kind == "route_progress") {
      const auto route = ReadPolylineRef(json, path);
      const auto speed = r_.RequireNumber(json, path, "speed");
      const double initial_time = r_.OptionalNumber(json, path, "initial_time", 0.0);
      std::optional<double> arc_length;
      if (const Json* value = r_.Field(json, path, "initial_arc_length", false)) {
        arc_length = r_.Number(*value, Join(path, "initial_arc_length"));
      } else if (route) {
        // The start's projection; positions are the same entries of x and ξ.
        const Vector& x0 = context.player->x0;
        arc_length = (*route)->Project(Point2(x0(0), x0(1))).arc_length;
      }
      if (!route || !speed || !arc_length) return {};
      return [own, route = *route, speed = *speed, arc_length = *arc_length, initial_time](
                 const std::string& name, double weight) {
        return std::make_shared<RouteProgressCost>(name, weight, route, own, speed, arc_length,
                                                   initial_time);
      };
    }
    if (kind == "proximity") {
      const auto other = ReadOtherPlayer(json, path, context);
      const auto threshold = r_.RequireNumber(json, path, "threshold", Bound::kPositive);
      if (!other || !threshold) return {};
      return [own, other = *other, threshold = *threshold](const std::string& name, double weight) {
        return std::make_shared<ProximityCost>(name, weight, own, other, threshold);
      };
    }
    return {};
  }

  bool ReadOn(const Json& json, const std::string& path) {
    return r_.OptionalChoice(json, path, "on", {"state", "input"}, "state") == "input";
  }

  std::optional<Side> ReadSide(const Json& json, const std::string& path) {
    const auto side = r_.RequireChoice(json, path, "side", {"above", "below"});
    if (!side) return std::nullopt;
    return *side == "above" ? Side::kAbove : Side::kBelow;
  }

  // A dim name → its index in the vector the term reads: the joint state for a state term,
  // the player's own input for an input term.
  std::optional<int> ReadDim(const Json& value, const std::string& path, const TermContext& context,
                             bool on_input) {
    const auto name = r_.String(value, path);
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
      r_.Fail(path, Quote(*name) + " is " + WithArticle(other_word) + " of " +
                        context.model_name() + ", but this term reads " + word + "s" +
                        (on_input ? " (remove \"on\": \"input\")" : ""));
    } else {
      r_.Fail(path, "unknown " + word + " " + Quote(*name) + " of " + context.model_name() +
                        KnownList(*name, names));
    }
    return std::nullopt;
  }

  // `count` > 0 demands exactly that many dims (norm terms); 0 asks for at least one.
  std::optional<std::vector<int>> ReadDims(const Json& json, const std::string& path,
                                           const TermContext& context, bool on_input,
                                           std::size_t count) {
    const std::string dims_path = Join(path, "dims");
    const Json* list = r_.Field(json, path, "dims", true);
    if (list == nullptr || !r_.Array(*list, dims_path)) return std::nullopt;
    if (count > 0 && list->size() != count) {
      r_.Fail(dims_path, "must have " + Entries(count) + ", got " + std::to_string(list->size()));
      return std::nullopt;
    }
    if (list->empty()) {
      r_.Fail(dims_path, "must list at least one dim");
      return std::nullopt;
    }
    std::vector<int> dims;
    bool ok = true;
    for (std::size_t i = 0; i < list->size(); ++i) {
      const auto dim = ReadDim((*list)[i], At(dims_path, i), context, on_input);
      if (!dim) {
        ok = false;
      } else if (std::find(dims.begin(), dims.end(), *dim) != dims.end()) {
        r_.Fail(At(dims_path, i), "lists " + Describe((*list)[i]) + " a second time");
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
  std::optional<std::vector<double>> ReadNominal(const Json& json, const std::string& path,
                                                 int count) {
    const std::string nominal_path = Join(path, "nominal");
    const Json* value = r_.Field(json, path, "nominal", false);
    const std::size_t n = count < 0 ? 0 : static_cast<std::size_t>(count);
    if (value == nullptr) return std::vector<double>(n, 0.0);
    if (!value->is_array()) {
      if (!value->is_number()) {
        r_.Fail(nominal_path, "must be a number or an array of numbers (one per dim), got " +
                                  std::string(value->type_name()));
        return std::nullopt;
      }
      const auto number = r_.Number(*value, nominal_path);
      if (!number) return std::nullopt;
      return std::vector<double>(n, *number);
    }
    if (count >= 0 && value->size() != n) {
      r_.Fail(nominal_path,
              "must have " + Entries(n) + " (one per dim), got " + std::to_string(value->size()));
      return std::nullopt;
    }
    std::vector<double> nominal;
    bool ok = true;
    for (std::size_t i = 0; i < value->size(); ++i) {
      const auto number = r_.Number((*value)[i], At(nominal_path, i));
      ok = ok && number.has_value();
      nominal.push_back(number.value_or(0.0));
    }
    if (!ok) return std::nullopt;
    return nominal;
  }

  // nullopt also for a polyline that is declared but invalid (reported where it is defined).
  std::optional<std::shared_ptr<const Polyline2>> ReadPolylineRef(const Json& json,
                                                                  const std::string& path) {
    const std::string ref_path = Join(path, "polyline");
    const auto name = r_.RequireString(json, path, "polyline");
    if (!name) return std::nullopt;
    if (polylines_ != nullptr) {
      if (const auto it = polylines_->find(*name); it != polylines_->end()) return it->second;
    }
    if (declared_polylines_.count(*name) > 0) return std::nullopt;
    if (declared_polylines_.empty()) {
      r_.Fail(ref_path, "unknown polyline " + Quote(*name) + " (the file defines no polylines)");
    } else {
      const Names known(declared_polylines_.begin(), declared_polylines_.end());
      r_.Fail(ref_path, "unknown polyline " + Quote(*name) + KnownList(*name, known));
    }
    return std::nullopt;
  }

  // The other player's position dims; nullopt also when that player's model is invalid.
  std::optional<PositionDims> ReadOtherPlayer(const Json& json, const std::string& path,
                                              const TermContext& context) {
    const std::string other_path = Join(path, "other");
    const auto name = r_.RequireString(json, path, "other");
    if (!name) return std::nullopt;
    const auto it = player_index_.find(*name);
    if (it == player_index_.end()) {
      Names known;
      for (const PlayerSpec& player : players_) {
        if (!player.name.empty()) known.push_back(player.name);
      }
      r_.Fail(other_path, "unknown player " + Quote(*name) + KnownList(*name, known));
      return std::nullopt;
    }
    if (it->second == context.index) {
      r_.Fail(other_path, "proximity to oneself: \"other\" must name another player");
      return std::nullopt;
    }
    const PlayerSpec& other = players_[it->second];
    if (other.model == nullptr) return std::nullopt;
    return PositionDims{other.offset, other.offset + 1};
  }

  // ---- solver options

  IlqOptions ReadOptions(const Json* section, const std::string& path, IlqOptions options,
                         bool flat) {
    if (section == nullptr || !r_.Object(*section, path)) return options;
    r_.CheckKeys(*section, path, ToNames(kSolverKeys));
    for (const NumberOption& option : kNumberOptions) {
      const Json* value = r_.Field(*section, path, option.key, false);
      if (value == nullptr) continue;
      const std::string key_path = Join(path, option.key);
      if (const auto number = r_.Number(*value, key_path)) {
        if (ValidOption(key_path, [&](IlqOptions& o) { option.set(o, *number); })) {
          option.set(options, *number);
        }
      }
    }
    for (const IntegerOption& option : kIntegerOptions) {
      const Json* value = r_.Field(*section, path, option.key, false);
      if (value == nullptr) continue;
      const std::string key_path = Join(path, option.key);
      if (const auto number = r_.Integer(*value, key_path)) {
        if (ValidOption(key_path, [&](IlqOptions& o) { option.set(o, *number); })) {
          option.set(options, *number);
        }
      }
    }
    if (const Json* value = r_.Field(*section, path, "trust_region_dims", false)) {
      const auto dims = r_.Choice(*value, Join(path, "trust_region_dims"), {"all", "positions"});
      if (dims) options.trust_region_dims.clear();
      if (dims == "positions") {
        for (const PlayerSpec& player : players_) {
          if (player.model == nullptr) continue;
          options.trust_region_dims.push_back(player.offset);
          options.trust_region_dims.push_back(player.offset + 1);
        }
      }
    }
    if (section->contains("trust_region_in_x")) {
      if (flat) {
        options.trust_region_in_nonlinear_state =
            r_.OptionalBool(*section, path, "trust_region_in_x", false);
      } else {
        r_.Fail(Join(path, "trust_region_in_x"),
                "only valid under flat.solver (it concerns the flat solver only)");
      }
    }
    return options;
  }

  // Applies one option to the defaults, so that IlqOptions::Validate names just that option
  // and every bad option is reported, not only the first.
  bool ValidOption(const std::string& path, const std::function<void(IlqOptions&)>& apply) {
    IlqOptions probe;
    apply(probe);
    return ValidateOptions(probe, path);
  }

  bool ValidateOptions(const IlqOptions& options, const std::string& path) {
    try {
      options.Validate(std::max(nx_, 1));
      return true;
    } catch (const InvalidArgument& e) {
      r_.Fail(path, e.what());
      return false;
    }
  }

  // ---- assembly of a valid file

  std::shared_ptr<const PlayerCost> MakePlayerCost(const GameDims& dims, int player,
                                                   const std::vector<ParsedTerm>& terms) {
    auto cost = std::make_shared<PlayerCost>(dims);
    for (const ParsedTerm& term : terms) {
      try {
        if (term.on_input) {
          cost->AddControlTerm(player, term.term);
        } else {
          cost->AddStateTerm(term.term);
        }
      } catch (const InvalidArgument& e) {
        r_.Fail(term.path, e.what());
      }
    }
    return cost;
  }

  void Assemble(Scenario& scenario) {
    std::vector<std::shared_ptr<const ControlAffineDynamics>> models;
    std::vector<std::shared_ptr<const FlatModel>> flat_models;
    Vector x0(nx_);
    for (const PlayerSpec& player : players_) {
      const ModelInfo& model = *player.model;
      if (model.is_car) {
        models.push_back(std::make_shared<Car6D>(player.inter_axle_length));
        flat_models.push_back(
            std::make_shared<FlatCar6D>(player.inter_axle_length, player.min_speed));
      } else {
        models.push_back(std::make_shared<Unicycle4D>());
        flat_models.push_back(std::make_shared<FlatUnicycle4D>(player.min_speed));
      }
      x0.segment(player.offset, player.x0.size()) = player.x0;
      scenario.players.push_back(ScenarioPlayer{player.name, model.name, model.states, model.inputs,
                                                model.flat_states, model.flat_inputs, player.lane});
    }
    auto dynamics = std::make_shared<JointDynamics>(std::move(models),
                                                    Discretization{*dt_, integrator_, substeps_});
    // The flat system has the same dims, so one GameDims serves both cost sets.
    const GameDims& dims = dynamics->dims();
    const bool direct = formulation_ == "direct";
    std::vector<std::shared_ptr<const PlayerCostModel>> costs, flat_costs;
    for (std::size_t i = 0; i < players_.size(); ++i) {
      const int index = static_cast<int>(i);
      costs.push_back(MakePlayerCost(dims, index, players_[i].costs));
      if (direct) flat_costs.push_back(MakePlayerCost(dims, index, players_[i].flat_costs));
    }
    if (r_.failed()) return;

    auto baseline = std::make_shared<GameProblem>();
    baseline->dynamics = dynamics;
    baseline->costs = costs;
    baseline->initial_state = x0;
    baseline->horizon = *horizon_;
    baseline->Validate();
    scenario.baseline = baseline;

    auto flat = std::make_shared<FlatJointDynamics>(flat_models, *dt_);
    scenario.flat_unavailable = SingularityReason(*flat, x0);
    if (!scenario.flat_unavailable.empty()) return;
    if (!direct) {
      // Built here rather than by MakeTransformedFlatGame, which would drop each player's
      // min_speed for the default.
      for (const auto& cost : costs) {
        flat_costs.push_back(
            std::make_shared<TransformedCost>(cost, flat, drop_control_state_terms_));
      }
    }
    try {
      scenario.flat = MakeFlatGame(flat, std::move(flat_costs), x0, *horizon_);
    } catch (const InvalidArgument& e) {
      scenario.flat = FlatGame{};
      scenario.flat_unavailable = e.what();
    }
  }

  // Why ξ(x0) is singular, naming the player; empty when it is not.
  std::string SingularityReason(const FlatJointDynamics& flat, const Vector& x0) const {
    const GameDims& dims = flat.dims();
    for (int i = 0; i < flat.num_players(); ++i) {
      const FlatModel& model = flat.player(i);
      Vector xi(dims.state_dim(i));
      model.ToFlatState(x0.segment(dims.state_offset(i), dims.state_dim(i)), xi);
      std::string why;
      if (model.IsSingular(xi, &why)) {
        return "player " + Quote(players_[i].name) + " (" + players_[i].path +
               "): the initial state is singular for " + model.name() + ": " + why;
      }
    }
    return "";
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

Scenario Parse(const std::string& text, const std::string& source) {
  Reader reader(source);
  JsonPathTracker tracker(reader);
  Json root;
  try {
    root = Json::parse(text, std::ref(tracker));
  } catch (const Json::parse_error& e) {
    throw ScenarioError(source + ": invalid JSON: " + JsonMessage(e));
  } catch (const Json::exception& e) {
    // nlohmann rejects numbers beyond a double's range (e.g. 1e999) with no position; the
    // tracker knows where the parser was.
    const std::string path = tracker.CurrentPath();
    throw ScenarioError(source + ": " + (path.empty() ? "top level" : path) +
                        ": invalid JSON: " + JsonMessage(e) + " (numbers must be finite)");
  }
  if (!root.is_object()) {
    throw ScenarioError(source + ": top level: must be an object, got " +
                        std::string(root.type_name()));
  }
  return ScenarioBuilder(reader, root, source).Build();
}

}  // namespace

Scenario ParseScenario(const std::string& text, const std::string& source) {
  // Whatever goes wrong inside, callers see one exception type with the source named.
  try {
    return Parse(text, source);
  } catch (const ScenarioError&) {
    throw;
  } catch (const std::exception& e) {
    throw ScenarioError(source + ": " + e.what());
  }
}

Scenario LoadScenarioFile(const std::string& path) {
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
  return ParseScenario(text, path);
}

}  // namespace flinq
