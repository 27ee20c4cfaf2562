// SPDX-License-Identifier: BSD-3-Clause
// The loader against hostile input (nesting, integration steps, co-located starts), the
// linear models and relative quadratics that make LQ games files, and the registry against
// scenarios/schema.json.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <vector>

#include "flinq/costs/player_cost.hpp"
#include "flinq/scenarios/scenario.hpp"
#include "flinq/scenarios/scenario_format.hpp"

namespace flinq {
namespace {

using Json = nlohmann::ordered_json;
using Names = std::vector<std::string>;

// A car and a walker; the walker keeps away from the car.
Json Base() {
  return Json::parse(R"({
    "name": "limits", "dt": 0.1, "horizon": 20,
    "players": [
      {"name": "car", "model": "Car6D", "initial_state": {"px": 0, "py": 0, "v": 5},
       "costs": [{"kind": "quadratic", "weight": 1, "dims": ["v"], "nominal": 5}]},
      {"name": "walker", "model": "Unicycle4D", "initial_state": {"px": 10, "py": 0, "v": 1},
       "costs": [{"kind": "proximity", "weight": 1, "other": "car", "threshold": 2}]}
    ]})");
}

// A point mass, a double integrator and a Linear player.
Json LinearBase() {
  return Json::parse(R"({
    "name": "linear", "dt": 0.1, "horizon": 10,
    "players": [
      {"name": "mass", "model": "PointMass", "initial_state": {"px": 1, "vy": 2},
       "costs": [{"kind": "goal", "weight": 1, "position": [3, 4]},
                 {"kind": "quadratic", "weight": 1, "on": "input", "dims": ["ax", "ay"]}]},
      {"name": "line", "model": "DoubleIntegrator", "initial_state": {"p": 1},
       "costs": [{"kind": "quadratic", "weight": 1, "dims": ["p"]}]},
      {"name": "lin", "model": "Linear", "A": [[0, 1], [-1, 0]], "B": [[0], [1]],
       "initial_state": {"x0": 1},
       "costs": [{"kind": "quadratic", "weight": 1, "dims": ["x0", "x1"]}]}
    ]})");
}

std::string ErrorOf(const std::string& text) {
  try {
    ParseScenario(text, "test.json");
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "(no ScenarioError)";
}

#define EXPECT_MESSAGE(text, expected)                                                   \
  do {                                                                                   \
    const std::string message_ = ErrorOf(text);                                          \
    EXPECT_NE(message_.find(std::string("test.json: ") + (expected)), std::string::npos) \
        << "expected: " << (expected) << "\ngot: " << message_;                          \
  } while (false)

TEST(LoaderLimits, RejectsDeepNestingWhileParsing) {
  // 200 000 levels overflowed the stack in the JSON library's copies; the depth is now
  // limited while parsing, so this returns at once with the path where it stopped.
  const std::string deep(200000, '[');
  const std::string text = "{\"players\": [{\"costs\": " + deep + std::string(200000, ']') + "}]}";
  const std::string message = ErrorOf(text);
  EXPECT_EQ(message.rfind("test.json: players[0].costs", 0), 0u) << message.substr(0, 300);
  EXPECT_NE(message.find("nested deeper than 64 levels"), std::string::npos)
      << message.substr(0, 300);
  std::string objects;
  for (int i = 0; i < 200000; ++i) objects += "{\"a\": ";
  EXPECT_NE(ErrorOf(objects).find("test.json: a.a.a."), std::string::npos);
  EXPECT_NE(ErrorOf(objects).find("nested deeper than 64"), std::string::npos);
  // Within the limit, nesting is only a type error of its own.
  EXPECT_MESSAGE("{\"description\": " + std::string(60, '[') + std::string(60, ']') + "}",
                 "description: must be a string, got array");
}

TEST(LoaderLimits, BoundsTheIntegrationStepsOfARollout) {
  Json json = Base();
  json["substeps"] = 1000000000;
  EXPECT_MESSAGE(json.dump(),
                 "substeps: horizon * substeps must be at most 1000000 integration steps per "
                 "rollout, got 20 * 1000000000");
  json["substeps"] = 50000;  // 20 · 50 000 = 10⁶: the bound itself is allowed
  EXPECT_NO_THROW(ParseScenario(json.dump(), "test.json"));
  json["substeps"] = 50001;
  EXPECT_MESSAGE(json.dump(), "substeps: horizon * substeps must be at most 1000000");
}

TEST(LoaderLimits, RejectsCoLocatedStartsOfPlayersWithAProximityCost) {
  Json json = Base();
  json["players"][1]["initial_state"] = {{"px", 0}, {"py", 0}, {"v", 1}};
  EXPECT_MESSAGE(json.dump(),
                 "players[1].initial_state: starts at the position (0, 0) of \"car\" "
                 "(players[0]): the proximity cost players[1].costs[0] between them has no "
                 "direction at zero distance");
  // Without a proximity cost between them, sharing a start is harmless.
  json["players"][1]["costs"][0] = {{"kind", "quadratic"}, {"weight", 1}, {"dims", {"v"}}};
  EXPECT_NO_THROW(ParseScenario(json.dump(), "test.json"));
}

TEST(LoaderLimits, SaysWhichSpeedIsBelowWhichMinSpeed) {
  Json json = Base();
  json["players"][0]["min_speed"] = 0.5;
  json["players"][0]["initial_state"]["v"] = 0.49999999;
  const Scenario s = ParseScenario(json.dump(), "test.json");
  EXPECT_EQ(s.flat.problem, nullptr);
  EXPECT_NE(s.flat_unavailable.find("player \"car\" (players[0]): the initial speed v = "
                                    "0.49999999 m/s is below min_speed = 0.5 m/s"),
            std::string::npos)
      << s.flat_unavailable;
}

TEST(LoaderLimits, BuildsLinearModels) {
  const Scenario s = ParseScenario(LinearBase().dump(), "test.json");
  ASSERT_NE(s.baseline, nullptr);
  EXPECT_EQ(s.baseline->dims().nx(), 8);
  EXPECT_EQ(s.baseline->dims().nu(), 4);
  EXPECT_EQ(s.players[0].state_names, (Names{"px", "py", "vx", "vy"}));
  EXPECT_EQ(s.players[0].input_names, (Names{"ax", "ay"}));
  EXPECT_EQ(s.players[2].state_names, (Names{"x0", "x1"}));
  EXPECT_EQ(s.players[2].model, "Linear");
  EXPECT_EQ(s.baseline->initial_state, (Vector(8) << 1, 0, 0, 2, 1, 0, 1, 0).finished());
  EXPECT_TRUE(s.baseline->dynamics->is_linear());
  EXPECT_EQ(s.flat.problem, nullptr);
  EXPECT_NE(s.flat_unavailable.find("\"mass\" (players[0]) is a PointMass, which has no "
                                    "feedback-linearized form"),
            std::string::npos)
      << s.flat_unavailable;
  // One step of ẋ = A x + B u, integrated by RK4, matches the exact rotation for small dt.
  Vector x = s.baseline->initial_state, next(8), u = Vector::Zero(4);
  auto data = s.baseline->dynamics->CreateData();
  s.baseline->dynamics->Step(x, u, next, *data);
  EXPECT_NEAR(next(6), std::cos(0.1), 1e-6);
  EXPECT_NEAR(next(7), -std::sin(0.1), 1e-6);
  EXPECT_NEAR(next(0), 1.0, 1e-15);
  EXPECT_NEAR(next(1), 0.2, 1e-12);  // py + vy dt
}

struct Bad {
  const char* pointer;
  const char* value;  // JSON text
  const char* expected;
};

const Bad kBadLinear[] = {
    {"/players/2/A", "[[0, 1]]", "players[2].A: must be square (n x n for n states), got 1 x 2"},
    {"/players/2/A", "[[0, 1], [0]]",
     "players[2].A[1]: must be a row of 2 entries, got an array "
     "of 1 entry"},
    {"/players/2/A", "[]",
     "players[2].A: must be a matrix (an array of rows, each an array of "
     "numbers), got an array of 0 entries"},
    {"/players/2/A/0/1", "\"one\"", "players[2].A[0][1]: must be a number, got string"},
    {"/players/2/B", "[[0]]", "players[2].B: must be a matrix (an array of 2 rows"},
    {"/players/2/time", "\"sampled\"",
     "players[2].time: must be one of \"continuous\", \"discrete\", got \"sampled\""},
    {"/players/1/A", "[[1]]",
     "players[1].A: only valid for a Linear (this player is a "
     "DoubleIntegrator)"},
    {"/players/0/min_speed", "1",
     "players[0].min_speed: only valid for a Car6D or a Unicycle4D (this player is a PointMass)"},
    {"/players/1/costs/0/kind", "\"goal\"",
     "players[1].costs[0].kind: \"goal\" reads the player's position (px, py), which a "
     "DoubleIntegrator has not"},
    {"/players/0/costs/1", R"({"kind": "proximity", "weight": 1, "other": "lin", "threshold": 1})",
     "players[0].costs[1].other: \"lin\" is a Linear, which has no position (px, py)"},
    {"/players/2/flat_costs", "[]",
     "players[2].flat_costs: a Linear has no flat form, so it has no flat costs"},
    {"/solver", R"({"trust_region_dims": "positions"})",
     "solver.trust_region_dims: \"positions\" needs every player's px, py, but \"line\" "
     "(players[1]) is a DoubleIntegrator, which has none"},
    {"/players/1/costs/0/other", "\"line\"",
     "players[1].costs[0].other: a quadratic relative to oneself"},
    {"/players/1/costs/0/other", "\"lin\"",
     "players[1].costs[0].dims[0]: \"p\" is no state of \"lin\", a Linear (known: x0, x1)"},
    {"/players/0/costs/1/other", "\"line\"", "players[0].costs[1].other: only valid on states"},
};

TEST(LoaderLimits, RejectsMalformedLinearModelsWithPathAndReason) {
  for (const Bad& bad : kBadLinear) {
    Json json = LinearBase();
    json[Json::json_pointer(bad.pointer)] = Json::parse(bad.value);
    EXPECT_MESSAGE(json.dump(), bad.expected);
  }
}

// "quadratic" with "other": ½w Σ_d (v_d − v^other_d − n_d)² on the same-named states, with
// exact derivatives (against central differences of its value).
TEST(LoaderLimits, RelativeQuadraticReadsBothPlayers) {
  Json json = LinearBase();
  Json second = json["players"][0];
  second["name"] = "mass2";
  second["initial_state"] = {{"px", 5}};
  second["costs"][0] = Json::parse(R"({"kind": "quadratic", "name": "follow", "weight": 3,
      "dims": ["px", "vy"], "other": "mass", "nominal": [0.5, 0]})");
  json["players"].push_back(second);
  const Scenario s = ParseScenario(json.dump(), "test.json");
  const auto& cost = dynamic_cast<const PlayerCost&>(*s.baseline->costs[3]);
  const CostTerm* term = nullptr;
  for (const auto& entry : cost.state_terms()) {
    if (entry.term->name() == "follow") term = entry.term.get();
  }
  ASSERT_NE(term, nullptr);
  // Joint state: mass (0–3), line (4, 5), lin (6, 7), mass2 (8–11).
  Vector v(12);
  v << 0.3, -1.2, 2.0, 0.7, 9.0, 8.0, 7.0, 6.0, 1.1, 0.4, -0.5, 2.5;
  EXPECT_NEAR(term->Evaluate(0.0, v),
              1.5 * ((1.1 - 0.3 - 0.5) * (1.1 - 0.3 - 0.5) + (2.5 - 0.7) * (2.5 - 0.7)), 1e-12);
  Vector grad = Vector::Zero(12);
  Matrix hess = Matrix::Zero(12, 12);
  term->AddDerivatives(0.0, v, grad, hess);
  const double h = 1e-5;
  for (int i = 0; i < 12; ++i) {
    Vector plus = v, minus = v;
    plus(i) += h;
    minus(i) -= h;
    EXPECT_NEAR(grad(i), (term->Evaluate(0.0, plus) - term->Evaluate(0.0, minus)) / (2 * h), 1e-7)
        << "dim " << i;
    Vector grad_plus = Vector::Zero(12), grad_minus = Vector::Zero(12);
    Matrix unused = Matrix::Zero(12, 12);
    term->AddDerivatives(0.0, plus, grad_plus, unused);
    term->AddDerivatives(0.0, minus, grad_minus, unused);
    EXPECT_LT((hess.col(i) - (grad_plus - grad_minus) / (2 * h)).norm(), 1e-7) << "column " << i;
  }
  EXPECT_NE(grad(0), 0.0);  // it reads the other player's px
}

// ---- scenarios/schema.json lists the registry's keys

Json LoadSchema() {
  std::ifstream file(std::filesystem::path(FLINQ_SOURCE_DIR) / "scenarios/schema.json");
  return Json::parse(file);
}

std::set<std::string> KeysOf(const Json& object) {
  std::set<std::string> keys;
  for (const auto& item : object.items()) keys.insert(item.key());
  return keys;
}

std::set<std::string> SetOf(const Names& names) { return {names.begin(), names.end()}; }

// The "#/$defs/<prefix><name>" of a oneOf, as names.
std::set<std::string> OneOfNames(const Json& one_of, const std::string& prefix) {
  std::set<std::string> names;
  for (const Json& entry : one_of) {
    names.insert(
        entry.at("$ref").get<std::string>().substr(std::string("#/$defs/").size() + prefix.size()));
  }
  return names;
}

TEST(ScenarioSchema, ListsTheKeysOfTheLoadersRegistry) {
  const Json schema = LoadSchema();
  const ScenarioFormat format = DescribeScenarioFormat();
  const Json& defs = schema.at("$defs");
  EXPECT_EQ(schema.at("$schema"), "https://json-schema.org/draft/2020-12/schema");
  EXPECT_EQ(KeysOf(schema.at("properties")), SetOf(format.top_keys));
  EXPECT_EQ(KeysOf(defs.at("flat").at("properties")), SetOf(format.flat_keys));
  EXPECT_EQ(KeysOf(defs.at("solver").at("properties")), SetOf(format.solver_keys));
  EXPECT_EQ(KeysOf(defs.at("player").at("properties")), SetOf(format.player_keys));
  EXPECT_EQ(KeysOf(defs.at("term").at("properties")), SetOf(format.term_keys));

  std::set<std::string> models, kinds;
  for (const auto& [model, keys] : format.model_keys) {
    models.insert(model);
    std::set<std::string> schema_keys = KeysOf(defs.at("player_" + model).at("properties"));
    EXPECT_EQ(schema_keys.erase("model"), 1u) << model;
    EXPECT_EQ(schema_keys, SetOf(keys)) << model;
  }
  for (const auto& [kind, keys] : format.kind_keys) {
    kinds.insert(kind);
    std::set<std::string> schema_keys = KeysOf(defs.at("term_" + kind).at("properties"));
    EXPECT_EQ(schema_keys.erase("kind"), 1u) << kind;
    EXPECT_EQ(schema_keys, SetOf(keys)) << kind;
  }
  EXPECT_EQ(OneOfNames(defs.at("player").at("oneOf"), "player_"), models);
  EXPECT_EQ(OneOfNames(defs.at("term").at("oneOf"), "term_"), kinds);
  const Json& model_enum = defs.at("player").at("properties").at("model").at("enum");
  EXPECT_EQ(std::set<std::string>(model_enum.begin(), model_enum.end()), models);
  const Json& kind_enum = defs.at("term").at("properties").at("kind").at("enum");
  EXPECT_EQ(std::set<std::string>(kind_enum.begin(), kind_enum.end()), kinds);
}

}  // namespace
}  // namespace flinq
