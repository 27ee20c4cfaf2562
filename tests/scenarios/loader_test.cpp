// SPDX-License-Identifier: BSD-3-Clause
// The scenario loader: a valid file builds both games as written, every malformed file is
// rejected with each problem's JSON path and reason, and nothing but ScenarioError escapes.
// Over 600 lines because the table of malformed files (94 cases) reads best in one place.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <ostream>
#include <string>
#include <vector>

#include "flinq/costs/geometric_terms.hpp"
#include "flinq/costs/player_cost.hpp"
#include "flinq/flat/transformed_cost.hpp"
#include "flinq/models/car_6d.hpp"
#include "flinq/models/joint_dynamics.hpp"
#include "flinq/scenarios/bundled.hpp"
#include "flinq/scenarios/scenario.hpp"
#include "flinq/scenarios/two_unicycles.hpp"
#include "flinq/solver/ilq_solver.hpp"

namespace flinq {
namespace {

using Json = nlohmann::ordered_json;
using Names = std::vector<std::string>;

constexpr const char* kSource = "test.json";

// Two cars and a pedestrian with every cost kind, in the "direct" flat formulation.
constexpr const char* kBase = R"json({
  "name": "merge",
  "description": "Two cars and a pedestrian.",
  "dt": 0.1,
  "horizon": 20,
  "integrator": "euler",
  "substeps": 2,
  "polylines": {
    "lane1": [[0, 0], [50, 0], [100, 5]],
    "lane2": [[0, 4], [100, 4]]
  },
  "players": [
    {
      "name": "car1",
      "model": "Car6D",
      "inter_axle_length": 3.5,
      "min_speed": 0.05,
      "initial_state": {"px": 1, "py": 0.5, "theta": 0.1, "phi": 0.02, "v": 5, "accel": 0.3},
      "costs": [
        {"kind": "quadratic", "name": "effort", "weight": 1, "on": "input",
         "dims": ["omega", "jerk"], "nominal": [0, 0.1]},
        {"kind": "semiquadratic", "name": "max_speed", "weight": 2, "dim": "v", "threshold": 10,
         "side": "above"},
        {"kind": "lane_center", "weight": 1, "polyline": "lane1"},
        {"kind": "lane_boundary", "name": "right", "weight": 5, "polyline": "lane1",
         "offset": 2, "side": "above"},
        {"kind": "route_progress", "weight": 1, "polyline": "lane1", "speed": 5},
        {"kind": "proximity", "weight": 10, "other": "car2", "threshold": 3},
        {"kind": "goal", "weight": 10, "position": [60, 0], "start_time": 1.5}
      ],
      "flat_costs": [
        {"kind": "quadratic_norm", "name": "speed", "weight": 1, "dims": ["vx", "vy"],
         "nominal": 5},
        {"kind": "quadratic", "name": "jerk", "weight": 1, "on": "input", "dims": ["zx", "zy"]},
        {"kind": "lane_center", "weight": 1, "polyline": "lane1"}
      ]
    },
    {
      "name": "car2",
      "model": "Car6D",
      "initial_state": {"px": 0, "py": 4, "v": 6},
      "costs": [
        {"kind": "quadratic", "name": "speed", "weight": 1, "dims": ["v"], "nominal": 6},
        {"kind": "quadratic_norm", "name": "steer_accel", "weight": 1, "dims": ["phi", "accel"]},
        {"kind": "semiquadratic_norm", "name": "stay_near", "weight": 1, "dims": ["px", "py"],
         "threshold": 200, "side": "above"},
        {"kind": "lane_center", "weight": 1, "polyline": "lane2"},
        {"kind": "quadratic", "name": "controls", "weight": 0.5, "on": "input",
         "dims": ["omega", "jerk"]}
      ],
      "flat_costs": [
        {"kind": "semiquadratic_norm", "name": "max_speed", "weight": 1, "dims": ["vx", "vy"],
         "threshold": 8, "side": "above"},
        {"kind": "semiquadratic", "name": "accel_x", "weight": 1, "dim": "ax", "threshold": 3,
         "side": "above"},
        {"kind": "route_progress", "weight": 1, "polyline": "lane2", "speed": 6,
         "initial_arc_length": 0, "initial_time": 0},
        {"kind": "quadratic", "name": "jerk", "weight": 1, "on": "input", "dims": ["zx", "zy"]}
      ]
    },
    {
      "name": "walker",
      "model": "Unicycle4D",
      "initial_state": {"px": 20, "py": -5, "theta": 1.5707963267948966, "v": 1.2},
      "costs": [
        {"kind": "goal", "weight": 1, "position": [20, 10]},
        {"kind": "proximity", "name": "avoid_car1", "weight": 10, "other": "car1",
         "threshold": 4},
        {"kind": "semiquadratic", "name": "turn_limit", "weight": 1, "on": "input",
         "dim": "omega", "threshold": -1, "side": "below"},
        {"kind": "quadratic", "name": "effort", "weight": 1, "on": "input",
         "dims": ["omega", "accel"]}
      ],
      "flat_costs": [
        {"kind": "goal", "weight": 1, "position": [20, 10]},
        {"kind": "proximity", "name": "avoid_car1", "weight": 10, "other": "car1",
         "threshold": 4},
        {"kind": "quadratic", "name": "effort", "weight": 1, "on": "input", "dims": ["zx", "zy"]}
      ]
    }
  ],
  "solver": {"eta0": 0.5, "epsilon": 5, "trust_region_dims": "positions", "tolerance": 0.05,
             "max_iterations": 200, "max_backtracks": 20, "step_decay": 0.6,
             "control_regularization": 0.1, "adaptive_damping": false, "stall_damping": 1,
             "convexify_steps": true, "damp_overlong_steps": false,
             "max_time_s": 30},
  "flat": {"formulation": "direct",
           "solver": {"eta0": 0.9, "trust_region_in_x": true, "trust_region_dims": "all"}}
})json";

Json Base() { return Json::parse(kBase); }

// The base game in the "transform" formulation (which must not have flat_costs).
Json TransformBase() {
  Json json = Base();
  json["flat"] = Json::parse(R"({"formulation": "transform", "drop_control_state_terms": true})");
  for (Json& player : json["players"]) player.erase("flat_costs");
  return json;
}

// A value to be replaced by raw text after dumping, so that a mutation can write anything
// JSON can hold only as text (1e999) or cannot hold at all.
constexpr const char* kRawMarker = "@@raw@@";

struct Mutation {
  const char* pointer;  // JSON pointer of the value to set
  const char* raw;      // its new text; nullptr removes it
};

std::string Mutated(Json json, const std::vector<Mutation>& mutations) {
  std::vector<std::string> raws;
  for (const Mutation& m : mutations) {
    const Json::json_pointer pointer(m.pointer);
    if (m.raw != nullptr) {
      json[pointer] = kRawMarker + std::to_string(raws.size());
      raws.push_back(m.raw);
      continue;
    }
    Json& parent = json[pointer.parent_pointer()];
    if (parent.is_array()) {
      parent.erase(std::stoul(pointer.back()));
    } else {
      parent.erase(pointer.back());
    }
  }
  std::string text = json.dump(2);
  for (std::size_t i = 0; i < raws.size(); ++i) {
    const std::string marker = "\"" + std::string(kRawMarker) + std::to_string(i) + "\"";
    text.replace(text.find(marker), marker.size(), raws[i]);
  }
  return text;
}

// what() of the ScenarioError that ParseScenario throws, or a note that it threw none.
std::string ErrorOf(const std::string& text) {
  try {
    ParseScenario(text, kSource);
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "(no ScenarioError)";
}

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> lines;
  std::size_t start = 0;
  while (start <= text.size()) {
    const std::size_t end = std::min(text.find('\n', start), text.size());
    lines.push_back(text.substr(start, end - start));
    start = end + 1;
  }
  return lines;
}

const PlayerCost& CostOf(const GameProblem& problem, int player) {
  return dynamic_cast<const PlayerCost&>(*problem.costs[player]);
}

std::shared_ptr<const CostTerm> StateTerm(const PlayerCost& cost, const std::string& name) {
  for (const auto& entry : cost.state_terms()) {
    if (entry.term->name() == name) return entry.term;
  }
  return nullptr;
}

TEST(ScenarioLoader, BuildsTheBaselineGameAsWritten) {
  const Scenario s = ParseScenario(kBase, "base.json");
  EXPECT_EQ(s.name, "merge");
  EXPECT_EQ(s.description, "Two cars and a pedestrian.");
  EXPECT_EQ(s.source, "base.json");

  ASSERT_EQ(s.players.size(), 3u);
  EXPECT_EQ(s.players[0].name, "car1");
  EXPECT_EQ(s.players[1].name, "car2");
  EXPECT_EQ(s.players[2].name, "walker");
  EXPECT_EQ(s.players[0].model, "Car6D");
  EXPECT_EQ(s.players[2].model, "Unicycle4D");
  EXPECT_EQ(s.players[0].state_names, (Names{"px", "py", "theta", "phi", "v", "accel"}));
  EXPECT_EQ(s.players[0].input_names, (Names{"omega", "jerk"}));
  EXPECT_EQ(s.players[0].flat_state_names, (Names{"px", "py", "vx", "vy", "ax", "ay"}));
  EXPECT_EQ(s.players[2].state_names, (Names{"px", "py", "theta", "v"}));
  EXPECT_EQ(s.players[2].input_names, (Names{"omega", "accel"}));
  EXPECT_EQ(s.players[2].flat_state_names, (Names{"px", "py", "vx", "vy"}));
  EXPECT_EQ(s.players[2].flat_input_names, (Names{"zx", "zy"}));

  ASSERT_NE(s.baseline, nullptr);
  const GameProblem& game = *s.baseline;
  EXPECT_EQ(game.dims().nx(), 16);
  EXPECT_EQ(game.dims().nu(), 6);
  EXPECT_EQ(game.dims().state_offset(2), 12);
  EXPECT_EQ(game.horizon, 20);
  EXPECT_DOUBLE_EQ(game.dt(), 0.1);
  const auto& joint = dynamic_cast<const JointDynamics&>(*game.dynamics);
  EXPECT_EQ(joint.discretization().integrator, Integrator::kEuler);
  EXPECT_EQ(joint.discretization().substeps, 2);
  EXPECT_DOUBLE_EQ(dynamic_cast<const Car6D&>(joint.player(0)).inter_axle_length(), 3.5);
  EXPECT_DOUBLE_EQ(dynamic_cast<const Car6D&>(joint.player(1)).inter_axle_length(), 4.0);

  Vector x0(16);
  x0 << 1, 0.5, 0.1, 0.02, 5, 0.3,  // car1
      0, 4, 0, 0, 6, 0,             // car2: names not given are 0
      20, -5, kPi / 2, 1.2;         // walker
  EXPECT_TRUE(game.initial_state.isApprox(x0, 1e-15)) << game.initial_state.transpose();

  const int state_terms[3] = {6, 4, 2}, control_terms[3] = {1, 1, 2};
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(CostOf(game, i).state_terms().size(), static_cast<std::size_t>(state_terms[i]));
    EXPECT_EQ(CostOf(game, i).control_terms().size(), static_cast<std::size_t>(control_terms[i]));
    for (const auto& entry : CostOf(game, i).control_terms()) EXPECT_EQ(entry.player, i);
  }
  // Default names are the kind.
  EXPECT_NE(StateTerm(CostOf(game, 0), "lane_center"), nullptr);
  EXPECT_NE(StateTerm(CostOf(game, 0), "right"), nullptr);

  ASSERT_EQ(s.polylines.size(), 2u);
  ASSERT_EQ(s.polylines.count("lane1"), 1u);
  EXPECT_EQ(s.polylines.at("lane1")->vertices().size(), 3u);
  EXPECT_NEAR(s.polylines.at("lane1")->length(), 50 + std::hypot(50, 5), 1e-12);
  EXPECT_NEAR(s.polylines.at("lane2")->length(), 100, 1e-12);
}

TEST(ScenarioLoader, TermsReadThePlayersOwnDimsAndTheOthers) {
  const Scenario s = ParseScenario(kBase, kSource);
  const PlayerCost& car1 = CostOf(*s.baseline, 0);
  Vector x = s.baseline->initial_state;

  // The route's target starts at the projection of the start (1, 0.5) on lane1.
  const auto route =
      std::dynamic_pointer_cast<const RouteProgressCost>(StateTerm(car1, "route_progress"));
  ASSERT_NE(route, nullptr);
  ASSERT_TRUE(route->depends_on_start());
  const double s0 = route->StartParameter(x);
  EXPECT_TRUE(route->TargetAt(s0, 0.0).isApprox(Point2(1, 0), 1e-12));
  EXPECT_TRUE(route->TargetAt(s0, 1.0).isApprox(Point2(6, 0), 1e-12));

  // A goal with start_time counts from then on only.
  const auto goal = StateTerm(car1, "goal");
  ASSERT_NE(goal, nullptr);
  EXPECT_EQ(goal->Evaluate(1.4, x), 0.0);
  EXPECT_NEAR(goal->Evaluate(1.5, x), 0.5 * 10 * (59 * 59 + 0.25), 1e-9);

  // Proximity reads car1 (dims 0, 1) against car2 (dims 6, 7), and walker (12, 13) against car1.
  x.segment(6, 2) << 1.0, 1.5;  // car2 1 m from car1
  EXPECT_NEAR(StateTerm(car1, "proximity")->Evaluate(0.0, x), 0.5 * 10 * 2 * 2, 1e-12);
  x.segment(12, 2) << 1.0, 3.5;  // walker 3 m from car1
  EXPECT_NEAR(StateTerm(CostOf(*s.baseline, 2), "avoid_car1")->Evaluate(0.0, x), 0.5 * 10 * 1,
              1e-12);

  // Nominal per dim: "speed" of car2 reads its v at joint index 10.
  x(10) = 8.0;
  EXPECT_NEAR(StateTerm(CostOf(*s.baseline, 1), "speed")->Evaluate(0.0, x), 0.5 * 2 * 2, 1e-12);
}

TEST(ScenarioLoader, MapsSolverOptions) {
  const Scenario s = ParseScenario(kBase, kSource);
  const IlqOptions& o = s.baseline_options;
  EXPECT_DOUBLE_EQ(o.initial_step, 0.5);
  EXPECT_DOUBLE_EQ(o.trust_region, 5.0);
  EXPECT_EQ(o.trust_region_dims, (std::vector<int>{0, 1, 6, 7, 12, 13}));
  EXPECT_DOUBLE_EQ(o.convergence_tolerance, 0.05);
  EXPECT_EQ(o.max_iterations, 200);
  EXPECT_EQ(o.max_backtracks, 20);
  EXPECT_DOUBLE_EQ(o.step_decay, 0.6);
  EXPECT_DOUBLE_EQ(o.control_regularization, 0.1);
  EXPECT_DOUBLE_EQ(o.max_time_s, 30.0);
  EXPECT_FALSE(o.adaptive_damping);
  EXPECT_TRUE(o.convexify_steps);
  EXPECT_FALSE(o.damp_overlong_steps);
  EXPECT_EQ(o.stall_damping, 1);
  EXPECT_FALSE(o.trust_region_in_nonlinear_state);

  // flat.solver overrides some keys and inherits the rest.
  const IlqOptions& f = s.flat_options;
  EXPECT_DOUBLE_EQ(f.initial_step, 0.9);
  EXPECT_TRUE(f.trust_region_in_nonlinear_state);
  EXPECT_TRUE(f.trust_region_dims.empty());
  EXPECT_DOUBLE_EQ(f.trust_region, 5.0);
  EXPECT_EQ(f.max_iterations, 200);

  // Without a solver section the defaults apply to both.
  Json json = Base();
  json.erase("solver");
  json["flat"].erase("solver");
  const Scenario d = ParseScenario(json.dump(), kSource);
  const IlqOptions defaults;
  EXPECT_EQ(d.baseline_options.initial_step, defaults.initial_step);
  EXPECT_EQ(d.baseline_options.max_iterations, defaults.max_iterations);
  EXPECT_TRUE(d.baseline_options.trust_region_dims.empty());
  EXPECT_EQ(d.flat_options.trust_region, defaults.trust_region);
}

TEST(ScenarioLoader, BuildsTheDirectFlatGameFromFlatCosts) {
  const Scenario s = ParseScenario(kBase, kSource);
  EXPECT_EQ(s.flat_formulation, "direct");
  EXPECT_TRUE(s.flat_unavailable.empty()) << s.flat_unavailable;
  ASSERT_NE(s.flat.problem, nullptr);
  ASSERT_NE(s.flat.flat, nullptr);
  const GameProblem& flat = *s.flat.problem;
  EXPECT_EQ(flat.dims(), s.baseline->dims());
  EXPECT_EQ(flat.horizon, 20);
  EXPECT_DOUBLE_EQ(flat.dt(), 0.1);

  // ξ0 = ξ(x0): (px, py, v cosθ, v sinθ, …) per player.
  const Vector& xi0 = flat.initial_state;
  EXPECT_DOUBLE_EQ(xi0(0), 1.0);
  EXPECT_DOUBLE_EQ(xi0(1), 0.5);
  EXPECT_NEAR(xi0(2), 5 * std::cos(0.1), 1e-12);
  EXPECT_NEAR(xi0(3), 5 * std::sin(0.1), 1e-12);
  EXPECT_NEAR(xi0(8), 6.0, 1e-12);   // car2 vx
  EXPECT_NEAR(xi0(14), 0.0, 1e-12);  // walker vx
  EXPECT_NEAR(xi0(15), 1.2, 1e-12);  // walker vy

  const int state_terms[3] = {2, 3, 2};
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(CostOf(flat, i).state_terms().size(), static_cast<std::size_t>(state_terms[i]));
    EXPECT_EQ(CostOf(flat, i).control_terms().size(), 1u);
  }
  // "speed" is ‖(vx, vy)‖ of car1 against 5: zero at ξ0, where the speed is 5.
  EXPECT_NEAR(StateTerm(CostOf(flat, 0), "speed")->Evaluate(0.0, xi0), 0.0, 1e-20);
}

TEST(ScenarioLoader, BuildsTheTransformedFlatGame) {
  const Scenario s = ParseScenario(TransformBase().dump(), kSource);
  EXPECT_EQ(s.flat_formulation, "transform");
  ASSERT_NE(s.flat.problem, nullptr) << s.flat_unavailable;
  const GameProblem& flat = *s.flat.problem;
  EXPECT_NEAR(flat.initial_state(3), 5 * std::sin(0.1), 1e-12);  // car1 vy = v sinθ
  // The transformed costs take the same values at ξ0 as the costs at x0, both started there
  // (car1's route progress starts at the projection of its start, which the transformed cost
  // takes from λ(ξ0)).
  for (int i = 0; i < 3; ++i) {
    ASSERT_NE(std::dynamic_pointer_cast<const TransformedCost>(flat.costs[i]), nullptr);
    auto flat_data = flat.costs[i]->CreateData();
    auto data = s.baseline->costs[i]->CreateData();
    flat.costs[i]->Start(flat.initial_state, *flat_data);
    s.baseline->costs[i]->Start(s.baseline->initial_state, *data);
    EXPECT_NEAR(flat.costs[i]->TerminalCost(2.0, flat.initial_state, *flat_data),
                s.baseline->costs[i]->TerminalCost(2.0, s.baseline->initial_state, *data), 1e-9);
  }
}

// The game is written twice, as scenarios/two_unicycles.json and MakeTwoUnicycles(); the two
// must stay one game.
TEST(ScenarioLoader, TheBundledFileIsTheBuiltInGameAndItsSolverConverges) {
  const Scenario s = LoadScenario("two_unicycles");
  const auto reference = MakeTwoUnicycles();
  ASSERT_TRUE(s.baseline->initial_state.isApprox(reference->initial_state, 1e-15));
  Vector x = reference->initial_state, u(4);
  u << 0.1, -0.2, 0.3, 0.05;
  for (int i = 0; i < 2; ++i) {
    for (double t : {0.0, 3.9, 4.0, 5.0}) {
      x(4) = 1.0 + t;  // bring the players within the proximity threshold at times
      EXPECT_NEAR(CostOf(*s.baseline, i).StageCost(t, x, u),
                  CostOf(*reference, i).StageCost(t, x, u), 1e-12)
          << "player " << i << " at t = " << t;
    }
  }
  IlqSolver solver(s.baseline, s.baseline_options);
  const IlqResults& results = solver.Solve();
  EXPECT_TRUE(results.converged()) << results.message;
}

TEST(ScenarioLoader, LeavesTheFlatGameOutAtASingularStart) {
  for (const Json& base : {Base(), TransformBase()}) {
    const Scenario s = ParseScenario(Mutated(base, {{"/players/2/initial_state/v", "0"}}), kSource);
    ASSERT_NE(s.baseline, nullptr);
    EXPECT_EQ(s.flat.problem, nullptr);
    EXPECT_NE(s.flat_unavailable.find("singular"), std::string::npos) << s.flat_unavailable;
    EXPECT_NE(s.flat_unavailable.find("walker"), std::string::npos) << s.flat_unavailable;
  }
  // Each player's min_speed counts: car1's 0.05 m/s makes 0.03 m/s singular.
  const Scenario slow =
      ParseScenario(Mutated(Base(), {{"/players/0/initial_state/v", "0.03"}}), kSource);
  EXPECT_EQ(slow.flat.problem, nullptr);
  EXPECT_NE(slow.flat_unavailable.find("car1"), std::string::npos) << slow.flat_unavailable;
}

// One mutation of the base file and the message (path: reason) it must produce.
struct Malformed {
  Mutation mutation;
  const char* expected;
};

const Malformed kMalformed[] = {
    // top level
    {{"/horizn", "20"}, "top level: unknown key \"horizn\" (did you mean \"horizon\"?"},
    {{"/name", nullptr}, "name: missing (required)"},
    {{"/description", "3"}, "description: must be a string, got number"},
    {{"/dt", nullptr}, "dt: missing (required)"},
    {{"/dt", "\"fast\""}, "dt: must be a number, got string"},
    {{"/dt", "0"}, "dt: must be a positive finite number, got 0"},
    {{"/dt", "-0.1"}, "dt: must be a positive finite number, got -0.1"},
    {{"/dt", "1e999"}, "dt: invalid JSON: number overflow parsing '1e999'"},
    {{"/horizon", "10.5"}, "horizon: must be an integer >= 1, got 10.5"},
    {{"/horizon", "0"}, "horizon: must be an integer >= 1, got 0"},
    {{"/horizon", "1e10"}, "horizon: must be an integer >= 1 and at most 2147483647"},
    {{"/substeps", "0"}, "substeps: must be an integer >= 1, got 0"},
    {{"/integrator", "\"rk5\""}, "integrator: must be one of \"rk4\", \"euler\", got \"rk5\""},
    // polylines
    {{"/polylines", "[]"}, "polylines: must be an object, got array"},
    {{"/polylines/lane1/1", "[50, 0, 1]"},
     "polylines.lane1[1]: must be a point [x, y], got an array of 3 entries"},
    {{"/polylines/lane1/1", "[0, 0]"},
     "polylines.lane1[1]: repeats the previous point, making a zero-length segment"},
    {{"/polylines/lane2", "[[0, 4]]"},
     "polylines.lane2: must have at least 2 points [x, y], got 1"},
    {{"/polylines/lane2/1/0", "\"far\""}, "polylines.lane2[1][0]: must be a number, got string"},
    {{"/polylines/lane2/1/0", "-1e400"}, "polylines.lane2[1][0]: invalid JSON: number overflow"},
    // players
    {{"/players", nullptr}, "players: missing (required)"},
    {{"/players", "[]"}, "players: must list at least one player"},
    {{"/players/2", "3"}, "players[2]: must be an object, got number"},
    {{"/players/2/nmae", "\"w\""},
     "players[2]: unknown key \"nmae\" (did you mean \"name\"? known: name, model"},
    {{"/players/0/name", "\"\""}, "players[0].name: must not be empty"},
    {{"/players/1/name", "\"car1\""},
     "players[1].name: duplicate player name \"car1\" (also players[0])"},
    {{"/players/1/model", "\"Bicycle\""},
     "players[1].model: unknown model \"Bicycle\" (known: Car6D, Unicycle4D, PointMass, "
     "DoubleIntegrator, Linear)"},
    {{"/players/2/model", nullptr}, "players[2].model: missing (required)"},
    {{"/players/2/inter_axle_length", "4"},
     "players[2].inter_axle_length: only valid for a Car6D (this player is a Unicycle4D)"},
    {{"/players/0/inter_axle_length", "0"},
     "players[0].inter_axle_length: must be a positive finite number, got 0"},
    {{"/players/0/min_speed", "-1"}, "players[0].min_speed: must be a positive finite number"},
    {{"/players/2/initial_state", nullptr}, "players[2].initial_state: missing (required)"},
    {{"/players/2/initial_state", "[20, -5]"},
     "players[2].initial_state: must be an object, got array"},
    {{"/players/0/initial_state/thetaa", "0.1"},
     "players[0].initial_state: unknown state \"thetaa\" of Car6D (did you mean \"theta\"? "
     "known: px, py, theta, phi, v, accel)"},
    {{"/players/0/initial_state/v", "\"fast\""},
     "players[0].initial_state.v: must be a number, got string"},
    {{"/players/0/initial_state/v", "1e999"},
     "players[0].initial_state.v: invalid JSON: number overflow"},
    {{"/players/0/costs", nullptr}, "players[0].costs: missing (required)"},
    {{"/players/0/costs", "{}"}, "players[0].costs: must be an array, got object"},
    // cost terms: common keys
    {{"/players/0/costs/1", "\"max_speed\""}, "players[0].costs[1]: must be an object, got string"},
    {{"/players/0/costs/1/wieght", "2"},
     "players[0].costs[1]: unknown key \"wieght\" (did you mean \"weight\"?"},
    {{"/players/0/costs/1/weight", "-1"},
     "players[0].costs[1].weight: must be a non-negative finite number, got -1"},
    {{"/players/0/costs/1/weight", "\"heavy\""},
     "players[0].costs[1].weight: must be a number, got string"},
    {{"/players/0/costs/1/weight", nullptr}, "players[0].costs[1].weight: missing (required)"},
    {{"/players/0/costs/1/weight", "1e999"},
     "players[0].costs[1].weight: invalid JSON: number overflow"},
    {{"/players/0/costs/2/kind", "\"lane_centre\""},
     "players[0].costs[2].kind: unknown kind \"lane_centre\" (did you mean \"lane_center\"? "
     "known: quadratic, semiquadratic, quadratic_norm, semiquadratic_norm, goal, lane_center, "
     "lane_boundary, route_progress, proximity)"},
    {{"/players/0/costs/2/kind", nullptr}, "players[0].costs[2].kind: missing (required)"},
    {{"/players/0/costs/3/name", "\"effort\""},
     "players[0].costs[3].name: duplicate cost name \"effort\" (also players[0].costs[0])"},
    {{"/players/0/costs/7", R"({"kind": "lane_center", "weight": 1, "polyline": "lane2"})"},
     "players[0].costs[7]: duplicate cost name \"lane_center\" (also players[0].costs[2]); give "
     "each term a distinct \"name\""},
    {{"/players/0/costs/6/start_time", "3"},
     "players[0].costs[6].start_time: is after the game's end (horizon * dt = 2 s)"},
    {{"/players/0/costs/6/start_time", "-1"},
     "players[0].costs[6].start_time: must be a non-negative finite number, got -1"},
    // cost terms: dims and names
    {{"/players/1/costs/0/dims/0", "\"speed\""},
     "players[1].costs[0].dims[0]: unknown state \"speed\" of Car6D (known: px, py, theta, phi, "
     "v, accel)"},
    {{"/players/0/costs/0/dims/1", "\"steer\""},
     "players[0].costs[0].dims[1]: unknown input \"steer\" of Car6D (known: omega, jerk)"},
    {{"/players/0/costs/0/dims/1", "\"v\""},
     "players[0].costs[0].dims[1]: \"v\" is a state of Car6D, but this term reads inputs"},
    {{"/players/1/costs/0/dims/0", "\"jerk\""},
     "players[1].costs[0].dims[0]: \"jerk\" is an input of Car6D, but this term reads states"},
    {{"/players/0/flat_costs/0/dims/0", "\"v\""},
     "players[0].flat_costs[0].dims[0]: unknown flat state \"v\" of Car6D (known: px, py, vx, vy, "
     "ax, ay)"},
    {{"/players/2/flat_costs/2/dims/1", "\"accel\""},
     "players[2].flat_costs[2].dims[1]: unknown flat input \"accel\" of Unicycle4D (known: zx, "
     "zy)"},
    {{"/players/2/costs/2/dim", "\"ax\""},
     "players[2].costs[2].dim: unknown input \"ax\" of Unicycle4D"},
    {{"/players/0/costs/1/dim", "[\"v\"]"}, "players[0].costs[1].dim: must be a string, got array"},
    {{"/players/0/costs/0/dims", "[]"}, "players[0].costs[0].dims: must list at least one dim"},
    {{"/players/0/costs/0/dims", "\"omega\""},
     "players[0].costs[0].dims: must be an array, got string"},
    {{"/players/1/costs/1/dims", R"(["phi", "accel", "v"])"},
     "players[1].costs[1].dims: must have 2 entries, got 3"},
    {{"/players/1/costs/1/dims/1", "\"phi\""},
     "players[1].costs[1].dims[1]: lists \"phi\" a second time"},
    {{"/players/0/costs/0/nominal", "[0]"},
     "players[0].costs[0].nominal: must have 2 entries (one per dim), got 1"},
    {{"/players/1/costs/0/nominal", "\"six\""},
     "players[1].costs[0].nominal: must be a number or an array of numbers"},
    {{"/players/0/costs/0/on", "\"output\""},
     "players[0].costs[0].on: must be one of \"state\", \"input\", got \"output\""},
    // cost terms: kind-specific keys
    {{"/players/0/costs/1/side", "\"left\""},
     "players[0].costs[1].side: must be one of \"above\", \"below\", got \"left\""},
    {{"/players/0/costs/1/threshold", nullptr},
     "players[0].costs[1].threshold: missing (required)"},
    {{"/players/0/costs/6/position", "[60]"},
     "players[0].costs[6].position: must be a point [x, y], got an array of 1 entry"},
    {{"/players/0/costs/6/position/1", "null"},
     "players[0].costs[6].position[1]: must be a number, got null"},
    {{"/players/0/costs/2/polyline", "\"lane9\""},
     "players[0].costs[2].polyline: unknown polyline \"lane9\" (known: lane1, lane2)"},
    {{"/players/0/costs/3/offset", "true"},
     "players[0].costs[3].offset: must be a number, got boolean"},
    {{"/players/0/costs/4/speed", nullptr}, "players[0].costs[4].speed: missing (required)"},
    {{"/players/1/flat_costs/2/initial_arc_length", "\"start\""},
     "players[1].flat_costs[2].initial_arc_length: must be a number, got string"},
    {{"/players/0/costs/5/other", "\"bus\""},
     "players[0].costs[5].other: unknown player \"bus\" (known: car1, car2, walker)"},
    {{"/players/0/costs/5/other", "\"car1\""}, "players[0].costs[5].other: proximity to oneself"},
    {{"/players/0/costs/5/threshold", "0"},
     "players[0].costs[5].threshold: must be a positive finite number, got 0"},
    {{"/players/0/costs/5/polyline", "\"lane1\""},
     "players[0].costs[5]: unknown key \"polyline\" (known: kind, name, weight, start_time, "
     "other, threshold)"},
    // the flat formulation
    {{"/flat", "\"direct\""}, "flat: must be an object, got string"},
    {{"/flat/formulation", "\"exact\""},
     "flat.formulation: must be one of \"transform\", \"direct\", got \"exact\""},
    {{"/players/1/flat_costs", nullptr},
     "players[1].flat_costs: missing; flat.formulation \"direct\" needs flat costs for every "
     "player"},
    {{"/flat/formulation", "\"transform\""},
     "players[0].flat_costs: would be ignored: flat.formulation is \"transform\""},
    {{"/flat/drop_control_state_terms", "true"},
     "flat.drop_control_state_terms: only valid with flat.formulation \"transform\""},
    {{"/flat/drop_control_state_terms", "\"yes\""},
     "flat.drop_control_state_terms: must be true or false, got \"yes\""},
    // solver options
    {{"/solver", "0.5"}, "solver: must be an object, got number"},
    {{"/solver/eta", "0.5"}, "solver: unknown key \"eta\" (did you mean \"eta0\"?"},
    {{"/solver/eta0", "2"}, "solver.eta0: initial_step (eta0) must lie in (0, 1], got 2"},
    {{"/solver/eta0", "\"big\""}, "solver.eta0: must be a number, got string"},
    {{"/solver/epsilon", "-1"}, "solver.epsilon: trust_region (epsilon) must be positive"},
    {{"/solver/step_decay", "1"}, "solver.step_decay: step_decay must lie in (0, 1), got 1"},
    {{"/solver/max_backtracks", "2.5"}, "solver.max_backtracks: must be an integer, got 2.5"},
    {{"/solver/trust_region_dims", "\"velocities\""},
     "solver.trust_region_dims: must be one of \"all\", \"positions\", got \"velocities\""},
    {{"/solver/trust_region_in_x", "true"},
     "solver.trust_region_in_x: only valid under flat.solver"},
    {{"/flat/solver", "[]"}, "flat.solver: must be an object, got array"},
    {{"/flat/solver/max_iterations", "0"},
     "flat.solver.max_iterations: max_iterations must be at least 1, got 0"},
    {{"/flat/solver/trust_region_in_x", "1"},
     "flat.solver.trust_region_in_x: must be true or false, got 1"},
};

void PrintTo(const Malformed& m, std::ostream* out) {
  *out << m.mutation.pointer << " = " << (m.mutation.raw ? m.mutation.raw : "(removed)");
}

class MalformedScenario : public ::testing::TestWithParam<Malformed> {};

TEST_P(MalformedScenario, IsRejectedWithPathAndReason) {
  const Malformed& m = GetParam();
  const std::string message = ErrorOf(Mutated(Base(), {m.mutation}));
  EXPECT_NE(message.find(std::string(kSource) + ": " + m.expected), std::string::npos)
      << "mutation " << m.mutation.pointer << " = "
      << (m.mutation.raw ? m.mutation.raw : "(removed)") << "\nexpected: " << m.expected
      << "\ngot:\n"
      << message;
}

INSTANTIATE_TEST_SUITE_P(ScenarioLoader, MalformedScenario, ::testing::ValuesIn(kMalformed));

TEST(ScenarioLoader, ReportsEveryProblemOnItsOwnLine) {
  const std::vector<Mutation> mutations = {
      {"/dt", "0"},
      {"/polylines/lane1/1", "[0, 0]"},
      {"/players/0/costs/1/weight", "-1"},
      {"/players/0/costs/2/polyline", "\"lane9\""},
      {"/players/2/initial_state/speed", "1"},
      {"/solver/eta0", "2"},
      {"/solver/step_decay", "0"},
  };
  const std::string message = ErrorOf(Mutated(Base(), mutations));
  const std::vector<std::string> lines = Lines(message);
  EXPECT_EQ(lines.size(), mutations.size()) << message;
  for (const std::string& line : lines) {
    EXPECT_EQ(line.rfind(std::string(kSource) + ": ", 0), 0u) << line;
  }
  for (const char* expected : {"dt: ", "polylines.lane1[1]: ", "players[0].costs[1].weight: ",
                               "players[0].costs[2].polyline: ", "players[2].initial_state: ",
                               "solver.eta0: ", "solver.step_decay: "}) {
    EXPECT_NE(message.find(std::string(kSource) + ": " + expected), std::string::npos)
        << expected << "\n"
        << message;
  }
}

TEST(ScenarioLoader, SkipsChecksThatDependOnAnUnknownModel) {
  // Its state names are unknown, so its initial state and costs are not checked; a proximity
  // to it is not an error of its own.
  const std::string message =
      ErrorOf(Mutated(Base(), {{"/players/1/model", "\"Bicycle\""},
                               {"/players/1/initial_state/speed", "1"},
                               {"/players/1/costs/0/dims/0", "\"speed\""}}));
  EXPECT_EQ(Lines(message).size(), 1u) << message;
  EXPECT_NE(message.find("players[1].model: unknown model"), std::string::npos) << message;
}

TEST(ScenarioLoader, ReportsAReferenceToABrokenPolylineOnlyWhereItIsDefined) {
  const std::string message = ErrorOf(Mutated(Base(), {{"/polylines/lane1/2", "[50, 0]"}}));
  EXPECT_EQ(Lines(message).size(), 1u) << message;
  EXPECT_NE(message.find("polylines.lane1[2]: repeats the previous point"), std::string::npos)
      << message;
}

TEST(ScenarioLoader, ReportsInvalidJsonWithItsPosition) {
  const std::string message = ErrorOf("{\n  \"name\": \"x\",\n  \"dt\": ,\n}");
  EXPECT_EQ(message.rfind("test.json: invalid JSON: parse error at line 3, column", 0), 0u)
      << message;
  EXPECT_EQ(Lines(message).size(), 1u) << message;
  EXPECT_NE(ErrorOf("").find("test.json: invalid JSON"), std::string::npos);
  EXPECT_NE(ErrorOf("{\"name\": \"\xff\"}").find("test.json: invalid JSON"), std::string::npos);
  EXPECT_EQ(ErrorOf("[1, 2]"), "test.json: top level: must be an object, got array");
  EXPECT_EQ(ErrorOf("null"), "test.json: top level: must be an object, got null");
}

TEST(ScenarioLoader, ReportsRepeatedKeys) {
  std::string text = kBase;
  text.replace(text.find("\"dt\": 0.1,"), 10, "\"dt\": 0.1, \"dt\": 0.2,");
  text.replace(text.find("\"threshold\": 10,"), 16, "\"threshold\": 10, \"threshold\": 12,");
  const std::string message = ErrorOf(text);
  EXPECT_EQ(Lines(message).size(), 2u) << message;
  EXPECT_NE(message.find("test.json: top level: duplicate key \"dt\""), std::string::npos)
      << message;
  EXPECT_NE(message.find("test.json: players[0].costs[1]: duplicate key \"threshold\""),
            std::string::npos)
      << message;
}

TEST(ScenarioLoader, ShortensHugeValuesInMessages) {
  const std::string huge(100000, 'k');
  const std::string message =
      ErrorOf(Mutated(Base(), {{"/players/0/model", ("\"" + huge + "\"").c_str()}}));
  EXPECT_LT(message.size(), 300u);
  EXPECT_NE(message.find("players[0].model: unknown model \"kkkk"), std::string::npos);
}

// Every value of the base file replaced by values of every type, and every value removed:
// the loader must answer with a Scenario or a ScenarioError, never anything else.
void CollectPointers(const Json& json, const std::string& pointer, std::vector<std::string>& out) {
  if (!pointer.empty()) out.push_back(pointer);
  if (json.is_object()) {
    for (const auto& item : json.items())
      CollectPointers(item.value(), pointer + "/" + item.key(), out);
  } else if (json.is_array()) {
    for (std::size_t i = 0; i < json.size(); ++i) {
      CollectPointers(json[i], pointer + "/" + std::to_string(i), out);
    }
  }
}

TEST(ScenarioLoader, NeverThrowsAnythingButScenarioError) {
  std::vector<std::string> pointers;
  CollectPointers(Base(), "", pointers);
  ASSERT_GT(pointers.size(), 200u);
  const char* const values[] = {
      nullptr, "null", "true",      "-1",    "0",    "1e999", "\"x\"",    "\"\"",
      "[]",    "{}",   "[1, 2, 3]", "1e308", "-0.0", "0.5",   "\"car1\"", "[[0, 0], [0, 0]]"};
  int valid = 0, rejected = 0;
  for (const std::string& pointer : pointers) {
    for (const char* value : values) {
      const std::string text = Mutated(Base(), {{pointer.c_str(), value}});
      try {
        ParseScenario(text, kSource);
        ++valid;
      } catch (const ScenarioError& e) {
        ++rejected;
        EXPECT_GT(std::string(e.what()).size(), 0u);
      } catch (...) {
        ADD_FAILURE() << "not a ScenarioError for " << pointer << " = "
                      << (value ? value : "(removed)");
      }
    }
  }
  EXPECT_GT(valid, 0);
  EXPECT_GT(rejected, 0);

  // Every prefix of the file, and deep nesting where a string belongs.
  const std::string text = kBase;
  for (std::size_t n = 0; n < text.size(); n += 3) {
    EXPECT_THROW(ParseScenario(text.substr(0, n), kSource), ScenarioError);
  }
  const std::string deep(100000, '[');
  const std::string nested =
      std::string("{\"description\": ") + deep + std::string(100000, ']') + "}";
  EXPECT_THROW(ParseScenario(nested, kSource), ScenarioError);
  EXPECT_THROW(ParseScenario("{\"description\": " + deep, kSource), ScenarioError);
}

TEST(ScenarioLoader, LoadsFilesAndNamesTheMissingOnes) {
  const std::string missing = "/nonexistent/flinq/none.json";
  try {
    LoadScenarioFile(missing);
    ADD_FAILURE() << "no error for a missing file";
  } catch (const ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find(missing), std::string::npos) << e.what();
  }
  const std::string directory = ::testing::TempDir();
  EXPECT_THROW(LoadScenarioFile(directory), ScenarioError);

  const std::string path = directory + "/flinq_loader_test.json";
  {
    std::ofstream file(path);
    file << kBase;
  }
  const Scenario s = LoadScenarioFile(path);
  EXPECT_EQ(s.source, path);
  EXPECT_EQ(s.name, "merge");
  {
    std::ofstream file(path);
    file << "{\"name\": 1}";
  }
  try {
    LoadScenarioFile(path);
    ADD_FAILURE() << "no error for an invalid file";
  } catch (const ScenarioError& e) {
    EXPECT_EQ(std::string(e.what()).rfind(path + ": name: must be a string, got number", 0), 0u)
        << e.what();
  }
  std::filesystem::remove(path);
}

TEST(ScenarioLoader, LoadsTheBundledScenarios) {
  const std::filesystem::path folder = std::filesystem::path(FLINQ_SOURCE_DIR) / "scenarios";
  ASSERT_TRUE(std::filesystem::is_directory(folder)) << folder;
  int loaded = 0;
  for (const auto& entry : std::filesystem::directory_iterator(folder)) {
    if (entry.path().extension() != ".json" || entry.path().filename() == "schema.json") continue;
    try {
      const Scenario s = LoadScenarioFile(entry.path().string());
      EXPECT_NE(s.baseline, nullptr);
      EXPECT_NE(s.flat.problem, nullptr) << entry.path() << ": " << s.flat_unavailable;
      ++loaded;
    } catch (const ScenarioError& e) {
      ADD_FAILURE() << e.what();
    }
  }
  EXPECT_GT(loaded, 0);
}

}  // namespace
}  // namespace flinq
