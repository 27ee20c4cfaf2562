// SPDX-License-Identifier: BSD-3-Clause
// `flinq simulate`'s library: a solve's result file read back and its strategies executed on the
// true dynamics. The σ = 0 run re-executes the saved equilibrium; perturbed runs are checked
// against the solver's own strategy form u = û − P (x − x̂), not against the file's.
#include "flinq/mpc/simulate.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "flinq/scenarios/bundled.hpp"
#include "support/expect_invalid.hpp"

namespace flinq::mpc {
namespace {

namespace fs = std::filesystem;
using flinq::testing::ExpectInvalid;

struct Solved {
  ScenarioSource game;
  SolveOutcome outcome;
  std::string path;
};

std::string Write(const std::string& name, const std::string& text) {
  const fs::path path = fs::temp_directory_path() / ("flinq_simulate_test_" + name + ".json");
  std::ofstream(path) << text;
  return path.string();
}

Solved Solve(const std::string& game, SolverKind kind) {
  Solved s{LoadScenarioSource(game), {}, ""};
  s.outcome =
      SolveScenario(s.game.nominal, kind, ResolveOptions(s.game.nominal, kind, OptionOverrides{}));
  EXPECT_TRUE(s.outcome.results.converged()) << s.outcome.results.message;
  s.path = Write(game + "_" + ToString(kind), ResultJson(s.game.nominal, s.outcome));
  return s;
}

double MaxAbs(const Matrix& a, const Matrix& b) { return (a - b).cwiseAbs().maxCoeff(); }

// With σ = 0 and no noise, the baseline's saved strategies on the true dynamics (the very
// dynamics it solved) reproduce the saved trajectory and its costs; so do the open-loop inputs.
TEST(Simulate, BaselineFeedbackFromTheSavedStartReproducesTheSavedTrajectory) {
  const Solved s = Solve("overtaking", SolverKind::kBaseline);
  const SavedSolve saved = ReadSavedSolve(s.path);
  const Simulation sim = Simulate(s.game, saved, SimulationOptions{});
  ASSERT_EQ(sim.runs.size(), 1u);
  EXPECT_LE(sim.reexecution_error, 1e-9);
  const Trajectory& nominal = s.outcome.nonlinear;
  for (const ExecutedPolicy* p : {&sim.runs[0].feedback, &sim.runs[0].open_loop}) {
    ASSERT_FALSE(p->aborted) << p->abort_reason;
    EXPECT_LE(MaxAbs(p->realized.states, nominal.states), 1e-9);
    EXPECT_LE(MaxAbs(p->realized.controls, nominal.controls), 1e-9);
    EXPECT_LE(p->max_deviation, 1e-9);
    for (int i = 0; i < p->costs.size(); ++i) {
      EXPECT_NEAR(p->costs(i), s.outcome.game_costs(i), 1e-9 * std::abs(s.outcome.game_costs(i)));
    }
    EXPECT_NEAR(p->minimum_distance, s.outcome.minimum_distance, 1e-9);
  }
}

// The flat solver's strategies reproduce its (ξ, z) trajectory on the flat model; on the true
// dynamics u is held over a step where the flat model holds z, so the path drifts a little.
TEST(Simulate, FlatStrategiesReexecuteOnTheFlatModelAndDriftLittleOnTheTrueDynamics) {
  const Solved s = Solve("two_unicycles", SolverKind::kFlat);
  const SavedSolve saved = ReadSavedSolve(s.path);
  EXPECT_LE(MaxAbs(saved.solver_states, s.outcome.results.trajectory.states), 1e-12);
  const Simulation sim = Simulate(s.game, saved, SimulationOptions{});
  EXPECT_LE(sim.reexecution_error, 1e-9);
  const ExecutedPolicy& feedback = sim.runs[0].feedback;
  ASSERT_FALSE(feedback.aborted) << feedback.abort_reason;
  EXPECT_GT(feedback.max_deviation, 1e-6);
  EXPECT_LT(feedback.max_deviation, 0.3);
}

// From a perturbed start the first input is the solver's strategy about its own nominal,
// u_0 = û_0 − P_0 (x_0 − x̂_0), and both policies see the same start and the same noise: at
// step 1 they differ only by their inputs at step 0.
TEST(Simulate, PerturbedRunsPlayTheSolversStrategyAndShareStartsAndNoise) {
  const Solved s = Solve("two_unicycles", SolverKind::kBaseline);
  const SavedSolve saved = ReadSavedSolve(s.path);
  SimulationOptions options;
  options.perturb_sigma = 0.5;
  options.disturbance_sigma = 0.1;
  options.runs = 4;
  options.seed = 3;
  const Simulation sim = Simulate(s.game, saved, options);
  ASSERT_EQ(sim.runs.size(), 4u);
  const IlqResults& r = s.outcome.results;
  const std::vector<Vector> starts = SampleInitialStates(s.game, 0.5, 4, 3);
  double feedback_deviation = 0.0, open_deviation = 0.0;
  for (const SimulationRun& run : sim.runs) {
    ASSERT_FALSE(run.feedback.aborted) << run.feedback.abort_reason;
    EXPECT_EQ(run.initial_state, starts[run.index]);
    EXPECT_GT((run.initial_state - saved.states.col(0)).norm(), 1e-3);
    const Vector expected = r.trajectory.controls.col(0) -
                            r.feedback[0] * (run.initial_state - r.trajectory.states.col(0));
    EXPECT_LE((run.feedback.realized.controls.col(0) - expected).cwiseAbs().maxCoeff(), 1e-9);
    // Same noise: rolling both from x_0 with their u_0 and no noise differs by the same amount.
    const auto dynamics = s.game.nominal.baseline->dynamics;
    auto data = dynamics->CreateData();
    Vector fb(saved.states.rows()), ol(saved.states.rows());
    dynamics->Step(run.initial_state, run.feedback.realized.controls.col(0), fb, *data);
    dynamics->Step(run.initial_state, run.open_loop.realized.controls.col(0), ol, *data);
    const Vector noise_fb = run.feedback.realized.states.col(1) - fb;
    const Vector noise_ol = run.open_loop.realized.states.col(1) - ol;
    EXPECT_GT(noise_fb.norm(), 1e-6);
    EXPECT_LE((noise_fb - noise_ol).cwiseAbs().maxCoeff(), 1e-12);
    feedback_deviation += run.feedback.max_deviation;
    open_deviation += run.open_loop.max_deviation;
  }
  // What the feedback buys: it pulls the perturbed runs back towards the saved path.
  EXPECT_LT(feedback_deviation, open_deviation);
  const PolicySummary summary = Summarize(sim, true);
  EXPECT_NEAR(summary.mean_max_deviation, feedback_deviation / 4, 1e-12);
}

TEST(Simulate, RefusesFilesThatAreNotASolveOfTheGame) {
  const Solved s = Solve("two_unicycles", SolverKind::kBaseline);
  ExpectInvalid([] { ReadSavedSolve("/nonexistent/result.json"); }, "/nonexistent/result.json");
  ExpectInvalid(
      [] { ReadSavedSolve(Write("deep", std::string(200000, '[') + std::string(200000, ']'))); },
      "nested deeper than");
  nlohmann::json json = nlohmann::json::parse(ResultJson(s.game.nominal, s.outcome));
  nlohmann::json mpc = {{"format", "flinq-mpc-1"}};
  ExpectInvalid([&] { ReadSavedSolve(Write("mpc", mpc.dump())); },
                std::vector<std::string>{"format: expected \"flinq-result\"", "flinq-mpc-1"});
  nlohmann::json wrong = json;
  wrong["players"][1]["strategy"]["P"][3][0].push_back(0.0);
  ExpectInvalid([&] { ReadSavedSolve(Write("wrong_gain", wrong.dump())); },
                "players[1].strategy.P[3][0]: expected 8 numbers, got 9");
  wrong = json;
  wrong["players"][0]["states"].erase(0);
  ExpectInvalid([&] { ReadSavedSolve(Write("short_states", wrong.dump())); },
                "players[0].states: expected 51 rows");
  wrong = json;
  wrong["players"][0].erase("strategy");
  ExpectInvalid([&] { ReadSavedSolve(Write("no_strategy", wrong.dump())); },
                "players[0].strategy: missing");
  wrong = json;
  wrong["players"][0]["states"][0][0] = 3.0;  // another start than the game's
  const SavedSolve moved = ReadSavedSolve(Write("moved", wrong.dump()));
  ExpectInvalid([&] { Simulate(s.game, moved, SimulationOptions{}); }, "states[0]");
  const SavedSolve saved = ReadSavedSolve(s.path);
  ExpectInvalid([&] { Simulate(LoadScenarioSource("overtaking"), saved, SimulationOptions{}); },
                "scenario: \"two_unicycles\"");
  SimulationOptions options;
  options.perturb_sigma = -1.0;
  ExpectInvalid([&] { Simulate(s.game, saved, options); }, "--perturb");
  options = SimulationOptions{};
  options.runs = 0;
  ExpectInvalid([&] { Simulate(s.game, saved, options); }, "--runs");
}

}  // namespace
}  // namespace flinq::mpc
