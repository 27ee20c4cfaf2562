// SPDX-License-Identifier: BSD-3-Clause
// Every bundled game converges with its default options under both solvers, and its
// equilibrium is physically sensible: players keep at least 1 m apart (more where the game
// says so), stay within 4 m of their lanes, progress, and no player turns through more than
// its lane does plus 90° (no loops). tests/experiments/certificate_games_test.cpp certifies
// the same solves.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <ostream>
#include <string>

#include "flinq/experiments/solve.hpp"
#include "flinq/scenarios/bundled.hpp"

namespace flinq {
namespace {

/// Total absolute turning of a polyline, rad.
double Turning(const Polyline2& polyline) {
  const std::vector<Point2>& v = polyline.vertices();
  double total = 0.0;
  for (std::size_t k = 2; k < v.size(); ++k) {
    const Point2 a = v[k - 1] - v[k - 2], b = v[k] - v[k - 1];
    total += std::abs(std::atan2(a.x() * b.y() - a.y() * b.x(), a.dot(b)));
  }
  return total;
}

struct GameCase {
  std::string game;
  SolverKind solver;
  double min_distance;  ///< m, closest approach allowed between any two players
};

void PrintTo(const GameCase& c, std::ostream* os) { *os << c.game << " " << ToString(c.solver); }

std::string Name(const ::testing::TestParamInfo<GameCase>& info) {
  return info.param.game + "_" + ToString(info.param.solver);
}

class BundledGame : public ::testing::TestWithParam<GameCase> {};

TEST_P(BundledGame, ConvergesToASensibleEquilibrium) {
  const GameCase& c = GetParam();
  const Scenario scenario = LoadScenario(c.game);
  const SolveOutcome outcome =
      SolveScenario(scenario, c.solver, ResolveOptions(scenario, c.solver, OptionOverrides{}));
  ASSERT_EQ(outcome.results.status, SolveStatus::kConverged) << outcome.results.message;
  const Matrix& x = outcome.nonlinear.states;
  ASSERT_TRUE(x.allFinite());
  EXPECT_GT(outcome.minimum_distance, c.min_distance);

  const GameDims& d = scenario.baseline->dims();
  for (int i = 0; i < d.num_players(); ++i) {
    const int o = d.state_offset(i);
    const std::string& who = scenario.players[i].name;
    // Every player moves forward: at least 1 m/s on average along its path.
    double path = 0.0;
    for (int k = 1; k < x.cols(); ++k) {
      path += std::hypot(x(o, k) - x(o, k - 1), x(o + 1, k) - x(o + 1, k - 1));
    }
    EXPECT_GT(path, 1.0 * scenario.baseline->horizon * scenario.baseline->dt()) << who;
    // Heading is state 2 of both models; the flat solver's map back wraps it to (−π, π], so
    // it is unwrapped step by step before its spread is taken as the turning.
    double heading = x(o + 2, 0), lowest = heading, highest = heading;
    for (int k = 1; k < x.cols(); ++k) {
      heading += std::remainder(x(o + 2, k) - x(o + 2, k - 1), 2 * kPi);
      lowest = std::min(lowest, heading);
      highest = std::max(highest, heading);
    }
    const double turned = highest - lowest;
    // Players with a lane stay near it: its boundaries (2.5 m) are soft (weight 100), so
    // allow 1.5 m beyond them while merging, cornering or making room.
    const std::string& lane = scenario.players[i].lane;
    if (lane.empty()) {
      EXPECT_LT(turned, kPi / 2) << who << " turns through " << turned << " rad";
      continue;
    }
    const Polyline2& polyline = *scenario.polylines.at(lane);
    EXPECT_LT(turned, Turning(polyline) + kPi / 2) << who << " turns through " << turned << " rad";
    double worst = 0.0;
    for (int k = 0; k < x.cols(); ++k) {
      worst = std::max(worst, polyline.Project(Point2(x(o, k), x(o + 1, k))).distance);
    }
    EXPECT_LT(worst, 4.0) << who << " leaves " << lane;
  }
}

INSTANTIATE_TEST_SUITE_P(AllGames, BundledGame,
                         ::testing::Values(GameCase{"two_unicycles", SolverKind::kBaseline, 1.0},
                                           GameCase{"two_unicycles", SolverKind::kFlat, 1.0},
                                           GameCase{"intersection", SolverKind::kBaseline, 3.0},
                                           GameCase{"intersection", SolverKind::kFlat, 3.0},
                                           GameCase{"overtaking", SolverKind::kBaseline, 3.0},
                                           GameCase{"overtaking", SolverKind::kFlat, 3.0},
                                           GameCase{"roundabout", SolverKind::kBaseline, 3.0},
                                           GameCase{"roundabout", SolverKind::kFlat, 3.0}),
                         Name);

}  // namespace
}  // namespace flinq
