// SPDX-License-Identifier: BSD-3-Clause
// The generated circle-crossing game: where players start and go, its rotational symmetry,
// that both solvers bring every player near its goal without collisions, and the refusal
// of bad parameters by name.
#include "flinq/scenarios/circle_crossing.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <string>

#include "flinq/flat/flat_game.hpp"
#include "flinq/solver/ilq_solver.hpp"
#include "support/expect_invalid.hpp"

namespace flinq {
namespace {

using testing::ExpectInvalid;

CircleCrossingConfig Config(int num_players, int horizon = 50) {
  CircleCrossingConfig config;
  config.num_players = num_players;
  config.horizon = horizon;
  return config;
}

Eigen::Vector2d Rotated(const Eigen::Vector2d& p, double angle) {
  return Eigen::Rotation2Dd(angle) * p;
}

double ClosestApproach(const Matrix& states, int num_players) {
  double closest = std::numeric_limits<double>::infinity();
  for (int i = 0; i < num_players; ++i) {
    for (int j = i + 1; j < num_players; ++j) {
      for (int k = 0; k < states.cols(); ++k) {
        closest =
            std::min(closest, (states.block<2, 1>(4 * i, k) - states.block<2, 1>(4 * j, k)).norm());
      }
    }
  }
  return closest;
}

TEST(CircleCrossingTest, PlayersStartEvenlyOnTheCircleFacingNearlyTheCentre) {
  for (int n : {2, 3, 5}) {
    CircleCrossingConfig config = Config(n);
    config.radius = 7.0;
    config.speed = 1.5;
    config.heading_offset = 0.2;
    const Scenario scenario = MakeCircleCrossing(config);
    ASSERT_EQ(scenario.baseline->dims().num_players(), n);
    ASSERT_EQ(scenario.baseline->dims().nx(), 4 * n);
    ASSERT_EQ(scenario.baseline->dims().nu(), 2 * n);
    const Vector& x0 = scenario.baseline->initial_state;
    for (int i = 0; i < n; ++i) {
      const Eigen::Vector2d start = CircleCrossingStart(config, i);
      const Eigen::Vector2d goal = CircleCrossingGoal(config, i);
      EXPECT_NEAR(start.norm(), 7.0, 1e-12);
      EXPECT_NEAR(std::atan2(start.y(), start.x()), std::remainder(2.0 * kPi * i / n, 2.0 * kPi),
                  1e-12);
      EXPECT_NEAR((goal + start).norm(), 0.0, 1e-12) << "the goal is the antipode";
      EXPECT_NEAR((x0.segment<2>(4 * i) - start).norm(), 0.0, 1e-12);
      const Eigen::Vector2d to_centre = -start.normalized();
      const double heading_error =
          std::remainder(x0(4 * i + 2) - std::atan2(to_centre.y(), to_centre.x()), 2.0 * kPi);
      EXPECT_NEAR(heading_error, 0.2, 1e-12);
      EXPECT_DOUBLE_EQ(x0(4 * i + 3), 1.5);
    }
  }
}

TEST(CircleCrossingTest, NeighboursAreAtLeastTheSafetyDistanceApartAtTheStart) {
  for (int n : {2, 3, 4, 6, 8}) {
    const Scenario scenario = MakeCircleCrossing(Config(n));
    const Matrix x0 = scenario.baseline->initial_state;
    EXPECT_GT(ClosestApproach(x0, n), Config(n).safety_distance) << "N = " << n;
  }
}

TEST(CircleCrossingTest, FlatGameStartsAtTheFlatImageOfTheSameState) {
  const Scenario scenario = MakeCircleCrossing(Config(3));
  ASSERT_NE(scenario.flat.problem, nullptr);
  EXPECT_EQ(scenario.flat_formulation, "direct");
  EXPECT_EQ(scenario.flat.problem->horizon, scenario.baseline->horizon);
  EXPECT_EQ(scenario.flat.problem->dims(), scenario.baseline->dims());
  const Vector& x0 = scenario.baseline->initial_state;
  const Vector& xi0 = scenario.flat.problem->initial_state;
  for (int i = 0; i < 3; ++i) {
    const double theta = x0(4 * i + 2), v = x0(4 * i + 3);
    EXPECT_NEAR(xi0(4 * i), x0(4 * i), 1e-12);
    EXPECT_NEAR(xi0(4 * i + 1), x0(4 * i + 1), 1e-12);
    EXPECT_NEAR(xi0(4 * i + 2), v * std::cos(theta), 1e-12);
    EXPECT_NEAR(xi0(4 * i + 3), v * std::sin(theta), 1e-12);
  }
}

// The game is invariant under rotation by 2π/N with the players relabelled i → i + 1, so
// the solution must be too: each player's path is its predecessor's, rotated.
TEST(CircleCrossingTest, SolutionIsRotationallySymmetric) {
  const int n = 3;
  const Scenario scenario = MakeCircleCrossing(Config(n));
  IlqSolver solver(scenario.baseline, scenario.baseline_options);
  const IlqResults& results = solver.Solve();
  ASSERT_TRUE(results.converged()) << results.message;
  const Matrix& x = results.trajectory.states;
  const double step = 2.0 * kPi / n;
  for (int i = 0; i < n; ++i) {
    const int next = (i + 1) % n;
    for (int k = 0; k < x.cols(); ++k) {
      const Eigen::Vector2d expected = Rotated(x.block<2, 1>(4 * i, k), step);
      EXPECT_NEAR((x.block<2, 1>(4 * next, k) - expected).norm(), 0.0, 1e-6)
          << "players " << i << " and " << next << " at step " << k;
      EXPECT_NEAR(x(4 * next + 3, k), x(4 * i + 3, k), 1e-6);
    }
  }
  for (int i = 1; i < n; ++i) EXPECT_NEAR(results.player_costs(i), results.player_costs(0), 1e-6);
}

struct SolveCase {
  int num_players;
  bool flat;
};

class CircleCrossingSolveTest : public ::testing::TestWithParam<SolveCase> {};

// Both solvers from zero inputs: converged, no pair closer than 0.9 m (the safety distance is
// 2 m, a soft penalty: the certified equilibrium of N = 4 with the flat solver passes at
// 0.92 m; the paper's stopping test had stopped earlier, at a point 0.9 % from Nash), and
// every player within 1 m of its goal at the end.
TEST_P(CircleCrossingSolveTest, ConvergesAndEveryPlayerReachesItsGoalWithoutCollision) {
  const SolveCase c = GetParam();
  const CircleCrossingConfig config = Config(c.num_players);
  const Scenario scenario = MakeCircleCrossing(config);
  Matrix states;
  if (c.flat) {
    FlatIlqSolver solver(scenario.flat, scenario.flat_options);
    const FlatResults& results = solver.Solve();
    ASSERT_TRUE(results.flat.converged()) << results.flat.message;
    states = results.nonlinear.states;
  } else {
    IlqSolver solver(scenario.baseline, scenario.baseline_options);
    const IlqResults& results = solver.Solve();
    ASSERT_TRUE(results.converged()) << results.message;
    states = results.trajectory.states;
  }
  ASSERT_TRUE(states.allFinite());
  EXPECT_GT(ClosestApproach(states, c.num_players), 0.9);
  for (int i = 0; i < c.num_players; ++i) {
    const Eigen::Vector2d final_position = states.block<2, 1>(4 * i, states.cols() - 1);
    EXPECT_LT((final_position - CircleCrossingGoal(config, i)).norm(), 1.0) << "player " << i;
    // It went through the middle rather than staying put: halfway, it is inside the circle.
    const Eigen::Vector2d halfway = states.block<2, 1>(4 * i, states.cols() / 2);
    EXPECT_LT(halfway.norm(), 0.5 * config.radius) << "player " << i;
  }
}

INSTANTIATE_TEST_SUITE_P(BothSolvers, CircleCrossingSolveTest,
                         ::testing::Values(SolveCase{2, false}, SolveCase{3, false},
                                           SolveCase{4, false}, SolveCase{2, true},
                                           SolveCase{3, true}, SolveCase{4, true}),
                         [](const ::testing::TestParamInfo<SolveCase>& param_info) {
                           const SolveCase& c = param_info.param;
                           return std::string(c.flat ? "flat" : "baseline") + "_N" +
                                  std::to_string(c.num_players);
                         });

TEST(CircleCrossingTest, BadParametersAreRefusedByName) {
  const auto refuse = [](const std::function<void(CircleCrossingConfig&)>& spoil,
                         const std::string& field) {
    CircleCrossingConfig config;
    spoil(config);
    ExpectInvalid([&] { MakeCircleCrossing(config); }, field);
  };
  refuse([](CircleCrossingConfig& c) { c.num_players = 1; }, "num_players");
  refuse([](CircleCrossingConfig& c) { c.horizon = 0; }, "horizon");
  refuse([](CircleCrossingConfig& c) { c.dt = 0.0; }, "dt");
  refuse([](CircleCrossingConfig& c) { c.radius = -1.0; }, "radius");
  refuse([](CircleCrossingConfig& c) { c.radius = std::nan(""); }, "radius");
  refuse([](CircleCrossingConfig& c) { c.speed = 0.0; }, "speed");
  refuse(
      [](CircleCrossingConfig& c) { c.heading_offset = std::numeric_limits<double>::infinity(); },
      "heading_offset");
  refuse([](CircleCrossingConfig& c) { c.safety_distance = 0.0; }, "safety_distance");
  refuse([](CircleCrossingConfig& c) { c.goal_time = 0.0; }, "goal_time");
  refuse([](CircleCrossingConfig& c) { c.goal_time = 6.0; }, "goal_time");
  refuse([](CircleCrossingConfig& c) { c.goal_weight = -1.0; }, "goal_weight");
  refuse([](CircleCrossingConfig& c) { c.speed_weight = -1.0; }, "speed_weight");
  refuse(
      [](CircleCrossingConfig& c) { c.proximity_weight = std::numeric_limits<double>::infinity(); },
      "proximity_weight");
  refuse([](CircleCrossingConfig& c) { c.turn_rate_weight = -1.0; }, "turn_rate_weight");
  refuse([](CircleCrossingConfig& c) { c.acceleration_weight = -1.0; }, "acceleration_weight");
  refuse([](CircleCrossingConfig& c) { c.flat_input_weight = -1.0; }, "flat_input_weight");
  ExpectInvalid([] { CircleCrossingStart(CircleCrossingConfig{}, 4); }, "player 4");
}

}  // namespace
}  // namespace flinq
