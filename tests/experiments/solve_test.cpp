// SPDX-License-Identifier: BSD-3-Clause
// Solving scenarios through the experiments layer, and the result JSON's round trip.
#include "flinq/experiments/solve.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "flinq/models/joint_dynamics.hpp"
#include "flinq/models/linear_dynamics.hpp"
#include "flinq/scenarios/bundled.hpp"

namespace flinq {
namespace {

TEST(SolveScenario, ResultJsonRoundTripsWithTheRightShapes) {
  const Scenario scenario = LoadScenario("two_unicycles");
  for (SolverKind kind : {SolverKind::kBaseline, SolverKind::kFlat}) {
    const SolveOutcome outcome =
        SolveScenario(scenario, kind, ResolveOptions(scenario, kind, OptionOverrides{}));
    ASSERT_TRUE(outcome.results.converged()) << outcome.results.message;
    const nlohmann::json json = nlohmann::json::parse(ResultJson(scenario, outcome));
    EXPECT_EQ(json.at("scenario"), "two_unicycles");
    EXPECT_EQ(json.at("solver"), ToString(kind));
    EXPECT_EQ(json.at("status"), "converged");
    EXPECT_EQ(json.at("iterations"), outcome.results.iterations);
    EXPECT_DOUBLE_EQ(json.at("dt").get<double>(), 0.1);
    EXPECT_EQ(json.at("log").size(), outcome.results.log.size());
    EXPECT_EQ(json.at("log")[0].at("costs").size(), 2u);
    const int K = scenario.baseline->horizon;
    ASSERT_EQ(json.at("players").size(), 2u);
    for (const auto& player : json.at("players")) {
      EXPECT_EQ(player.at("model"), "Unicycle4D");
      EXPECT_EQ(player.at("states").size(), static_cast<std::size_t>(K + 1));
      EXPECT_EQ(player.at("states")[0].size(), 4u);
      EXPECT_EQ(player.at("controls").size(), static_cast<std::size_t>(K));
      EXPECT_EQ(player.at("controls")[0].size(), 2u);
      EXPECT_EQ(player.contains("flat_states"), kind == SolverKind::kFlat);
      if (kind == SolverKind::kFlat) {
        EXPECT_EQ(player.at("flat_states").size(), static_cast<std::size_t>(K + 1));
        EXPECT_EQ(player.at("flat_controls")[0].size(), 2u);
      }
    }
    // The first state is the scenario's initial state.
    EXPECT_DOUBLE_EQ(json.at("players")[1].at("states")[0][0].get<double>(), 10.0);
    EXPECT_GT(json.at("minimum_distance").get<double>(), 1.0);
  }
}

/// Column k of `rows` (a JSON array of equal-length number arrays) stacked per player into
/// rows [offset, offset + rows[k].size()) of `out`.
void ReadRows(const nlohmann::json& rows, int offset, Matrix& out) {
  for (std::size_t k = 0; k < rows.size(); ++k) {
    for (std::size_t r = 0; r < rows[k].size(); ++r) {
      out(offset + static_cast<int>(r), static_cast<int>(k)) = rows[k][r].get<double>();
    }
  }
}

/// The result file's strategies u_i,k = −P_i,k s_k − α_i,k rolled out from its first state
/// through the dynamics of the game the solver solved, against the file's own trajectory.
void ExpectSavedStrategiesReproduceTheSavedTrajectory(const std::string& game, SolverKind kind) {
  SCOPED_TRACE(game + " " + ToString(kind));
  const Scenario scenario = LoadScenario(game);
  const SolveOutcome outcome =
      SolveScenario(scenario, kind, ResolveOptions(scenario, kind, OptionOverrides{}));
  ASSERT_TRUE(outcome.results.converged()) << outcome.results.message;
  const nlohmann::json json = nlohmann::json::parse(ResultJson(scenario, outcome));
  const bool flat = kind == SolverKind::kFlat;
  EXPECT_EQ(json.at("coordinates"), flat ? "xi_z" : "x_u");
  const GameProblem& solved = flat ? *scenario.flat.problem : *scenario.baseline;
  const GameDims& d = solved.dims();
  const int K = json.at("horizon").get<int>();
  ASSERT_EQ(K, solved.horizon);
  Matrix saved_states(d.nx(), K + 1), saved_controls(d.nu(), K), alpha(d.nu(), K);
  std::vector<Matrix> P(K, Matrix(d.nu(), d.nx()));
  for (int i = 0; i < d.num_players(); ++i) {
    const nlohmann::json& player = json.at("players").at(i);
    ReadRows(player.at(flat ? "flat_states" : "states"), d.state_offset(i), saved_states);
    ReadRows(player.at(flat ? "flat_controls" : "controls"), d.input_offset(i), saved_controls);
    const nlohmann::json& strategy = player.at("strategy");
    ReadRows(strategy.at("alpha"), d.input_offset(i), alpha);
    ASSERT_EQ(strategy.at("P").size(), static_cast<std::size_t>(K));
    for (int k = 0; k < K; ++k) {
      const nlohmann::json& gain = strategy.at("P")[k];  // k_i rows of nx entries
      ASSERT_EQ(gain.size(), static_cast<std::size_t>(d.input_dim(i)));
      for (int r = 0; r < d.input_dim(i); ++r) {
        ASSERT_EQ(gain[r].size(), static_cast<std::size_t>(d.nx()));
        for (int c = 0; c < d.nx(); ++c) P[k](d.input_offset(i) + r, c) = gain[r][c].get<double>();
      }
    }
  }
  // The strategies are not trivial: some player reacts to the state.
  double largest_gain = 0.0;
  for (const Matrix& gain : P) largest_gain = std::max(largest_gain, gain.cwiseAbs().maxCoeff());
  EXPECT_GT(largest_gain, 1e-3);

  auto data = solved.dynamics->CreateData();
  Vector s = saved_states.col(0), s_next(d.nx());
  for (int k = 0; k < K; ++k) {
    const Vector u = -P[k] * s - alpha.col(k);
    const double scale = std::max(1.0, saved_controls.col(k).cwiseAbs().maxCoeff());
    ASSERT_LE((u - saved_controls.col(k)).cwiseAbs().maxCoeff(), 1e-9 * scale) << "step " << k;
    solved.dynamics->Step(s, u, s_next, *data);
    s = s_next;
    const double state_scale = std::max(1.0, saved_states.col(k + 1).cwiseAbs().maxCoeff());
    ASSERT_LE((s - saved_states.col(k + 1)).cwiseAbs().maxCoeff(), 1e-9 * state_scale)
        << "step " << k + 1;
  }
}

TEST(ResultJson, SavedStrategiesReproduceTheSavedTrajectory) {
  for (SolverKind kind : {SolverKind::kBaseline, SolverKind::kFlat}) {
    ExpectSavedStrategiesReproduceTheSavedTrajectory("two_unicycles", kind);
    ExpectSavedStrategiesReproduceTheSavedTrajectory("overtaking", kind);
  }
}

TEST(ResultJson, CostsAreTheOriginalGamesAndSumOverTheNamedTerms) {
  for (const char* game : {"two_unicycles", "intersection"}) {
    const Scenario scenario = LoadScenario(game);
    for (SolverKind kind : {SolverKind::kBaseline, SolverKind::kFlat}) {
      SCOPED_TRACE(std::string(game) + " " + ToString(kind));
      const SolveOutcome outcome =
          SolveScenario(scenario, kind, ResolveOptions(scenario, kind, OptionOverrides{}));
      const nlohmann::json json = nlohmann::json::parse(ResultJson(scenario, outcome));
      const bool flat = kind == SolverKind::kFlat;
      for (std::size_t i = 0; i < scenario.players.size(); ++i) {
        const nlohmann::json& player = json.at("players")[i];
        const double cost = player.at("cost").get<double>();
        const double solver_cost = outcome.results.player_costs(static_cast<int>(i));
        double sum = 0.0;
        ASSERT_FALSE(player.at("cost_terms").empty());
        for (const nlohmann::json& term : player.at("cost_terms"))
          sum += term.at("value").get<double>();
        EXPECT_NEAR(sum, cost, 1e-9 * std::abs(cost)) << "player " << i;
        EXPECT_EQ(player.contains("flat_game_cost"), flat);
        if (!flat) {
          // The baseline's own J_i is the original game's.
          EXPECT_NEAR(cost, solver_cost, 1e-9 * std::abs(cost)) << "player " << i;
        } else if (scenario.flat_formulation == "transform") {
          // Transformed costs are the original ones through x = λ(ξ), u = u(x, z): the same
          // number computed on the other trajectory.
          EXPECT_NEAR(cost, solver_cost, 1e-9 * std::abs(cost)) << "player " << i;
          EXPECT_DOUBLE_EQ(player.at("flat_game_cost").get<double>(), solver_cost);
        } else {
          // Costs written on (ξ, z) are another game's: the file keeps both, labelled.
          EXPECT_GT(std::abs(cost - solver_cost), 1e-3 * std::abs(cost)) << "player " << i;
          EXPECT_DOUBLE_EQ(player.at("flat_game_cost").get<double>(), solver_cost);
        }
      }
    }
  }
}

TEST(ResultJson, LaneDeviationIsTheDistanceFromTheLaneCentre) {
  // The overtaking's lanes are the lines x = const: the deviation is max_k |p_x − const|.
  const Scenario scenario = LoadScenario("overtaking");
  const SolveOutcome outcome =
      SolveScenario(scenario, SolverKind::kBaseline,
                    ResolveOptions(scenario, SolverKind::kBaseline, OptionOverrides{}));
  const nlohmann::json json = nlohmann::json::parse(ResultJson(scenario, outcome));
  const GameDims& d = scenario.baseline->dims();
  double largest = 0.0;
  for (int i = 0; i < d.num_players(); ++i) {
    const std::string& lane = scenario.players[i].lane;
    ASSERT_FALSE(lane.empty());
    const auto& vertices = scenario.polylines.at(lane)->vertices();
    ASSERT_EQ(vertices.front().x(), vertices.back().x());
    const double expected =
        (outcome.nonlinear.states.row(d.state_offset(i)).array() - vertices.front().x())
            .abs()
            .maxCoeff();
    const nlohmann::json& player = json.at("players")[i];
    EXPECT_EQ(player.at("lane"), lane);
    EXPECT_NEAR(player.at("max_lane_deviation").get<double>(), expected, 1e-12);
    largest = std::max(largest, expected);
  }
  EXPECT_GT(largest, 0.1);  // the overtaking car leaves its lane
  EXPECT_NEAR(json.at("max_lane_deviation").get<double>(), largest, 1e-12);
}

// Two point masses whose states are (v_x, v_y, p_x, p_y): distances and lane deviations read
// the positions the model declares, not the first two states.
TEST(ResultJson, DistancesReadThePositionsEachModelDeclares) {
  const Matrix A = Matrix::Zero(4, 4), B = Matrix::Identity(4, 2);
  const auto model = std::make_shared<LinearDynamics>(
      LinearDynamics::Continuous(A, B).WithPosition(PositionDims{2, 3}));
  Scenario scenario;
  auto game = std::make_shared<GameProblem>();
  game->dynamics = std::make_shared<JointDynamics>(
      std::vector<std::shared_ptr<const ControlAffineDynamics>>{model, model},
      Discretization{0.1, Integrator::kEuler, 1});
  scenario.baseline = game;
  scenario.players.resize(2);
  scenario.players[1].lane = "x axis";
  scenario.polylines["x axis"] =
      std::make_shared<Polyline2>(std::vector<Point2>{Point2(-10, 0), Point2(10, 0)});
  Matrix states(8, 2);
  // player 0: v, then p           player 1: v, then p
  states.col(0) << 9, 9, 0.0, 0.0, 9, -9, 3.0, 4.0;
  states.col(1) << 7, 1, 1.0, 0.0, 5, -5, 2.0, 0.5;
  EXPECT_DOUBLE_EQ(MinimumDistance(scenario, states), std::hypot(1.0, 0.5));
  EXPECT_DOUBLE_EQ(MaxLaneDeviation(scenario, 1, states), 4.0);
}

TEST(SolveScenario, OverridesReachTheSolverAndAreValidated) {
  const Scenario scenario = LoadScenario("two_unicycles");
  OptionOverrides overrides;
  overrides.eta0 = 0.3;
  overrides.max_iterations = 7;
  const IlqOptions options = ResolveOptions(scenario, SolverKind::kFlat, overrides);
  EXPECT_DOUBLE_EQ(options.initial_step, 0.3);
  EXPECT_EQ(options.max_iterations, 7);
  overrides.eta0 = 2.0;
  EXPECT_THROW(ResolveOptions(scenario, SolverKind::kFlat, overrides), InvalidArgument);
  EXPECT_THROW(ParseSolverKind("fast"), InvalidArgument);
}

}  // namespace
}  // namespace flinq
