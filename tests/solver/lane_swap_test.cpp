// SPDX-License-Identifier: BSD-3-Clause
// The damping of overlong LQ steps (IlqOptions::damp_overlong_steps, OverlongStepDamping): its
// schedule, and scenarios/untuned/lane_swap_2car.json, the game it was made for. Without it
// the baseline stalled and the flat solver ran to max_iterations: their first iterations took
// LQ steps many times longer than the trust region that raised σ (docs/algorithm.md). These
// solves wander before they settle, so round-off moves their iteration counts: none is asserted.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "flinq/flat/flat_game.hpp"
#include "flinq/scenarios/scenario.hpp"
#include "flinq/solver/ilq_solver.hpp"
#include "flinq/solver/nash_certificate.hpp"

namespace flinq {
namespace {

constexpr double kMinSeparation = 1.0;    // m, between the two cars
constexpr double kMaxLaneOffset = 4.0;    // m, from a car's lane_center polyline
constexpr double kSteeringLimit = 0.5;    // rad, the files' max_steer thresholds
constexpr double kSteeringMargin = 0.05;  // rad: the limits are penalties, not constraints

Scenario LaneSwap() {
  return LoadScenarioFile(std::string(FLINQ_SOURCE_DIR) + "/scenarios/untuned/lane_swap_2car.json");
}

TEST(OverlongStepDamping, RisesAfterOverlongStepsWithoutProgressAndFallsAfterFullSteps) {
  const int overlong = OverlongStepDamping::kOverlongTrials;
  // Overlong and no new best: one rung up, from 0 to the first rung, capped at the last.
  EXPECT_EQ(OverlongStepDamping::Next(0.0, overlong, overlong, false), DampingLadder::kFirst);
  EXPECT_DOUBLE_EQ(OverlongStepDamping::Next(1.0, overlong + 3, overlong + 5, false), 10.0);
  EXPECT_EQ(OverlongStepDamping::Next(DampingLadder::kLast, overlong, overlong, false),
            DampingLadder::kLast);
  // An overlong step that set a new best, or one cut less often, keeps the damping.
  EXPECT_EQ(OverlongStepDamping::Next(1.0, overlong, overlong, true), 1.0);
  EXPECT_EQ(OverlongStepDamping::Next(1.0, overlong - 1, overlong + 3, false), 1.0);
  EXPECT_EQ(OverlongStepDamping::Next(0.0, overlong - 1, overlong + 3, false), 0.0);
  // A step taken in full: one rung down, to 0 below the first rung.
  EXPECT_DOUBLE_EQ(OverlongStepDamping::Next(10.0, 0, 0, false), 1.0);
  EXPECT_EQ(OverlongStepDamping::Next(DampingLadder::kFirst, 0, 0, true), 0.0);
  EXPECT_EQ(OverlongStepDamping::Next(0.0, 0, 0, false), 0.0);
}

TEST(OverlongStepDamping, IsOffInThePapersProtocol) {
  EXPECT_TRUE(IlqOptions{}.damp_overlong_steps);
  EXPECT_FALSE(IlqOptions::Paper().damp_overlong_steps);
}

// On the game itself the schedule fires in the first iterations (the baseline's second step
// was cut four times for leaving the trust region and raised σ), and it decays again.
TEST(OverlongStepDamping, DampsTheLaneSwapsEarlyStepsAndDecays) {
  const Scenario scenario = LaneSwap();
  constexpr int kEarly = 10;
  auto early_damped = [](const IlqResults& results) {
    int damped = 0;
    for (int p = 0; p < kEarly && p < static_cast<int>(results.log.size()); ++p) {
      damped += results.log[p].damping > 0.0;
    }
    return damped;
  };
  IlqOptions plain = scenario.baseline_options;
  plain.damp_overlong_steps = false;
  IlqSolver without(scenario.baseline, plain);
  EXPECT_EQ(early_damped(without.Solve()), 0);  // neither singular steps nor stalls so early
  IlqSolver with(scenario.baseline, scenario.baseline_options);
  const IlqResults& results = with.Solve();
  EXPECT_GT(early_damped(results), 0);
  // ... and decays: a later LQ step is undamped again.
  auto damped = [](const IterationRecord& record) { return record.damping > 0.0; };
  const auto first = std::find_if(results.log.begin(), results.log.end(), damped);
  ASSERT_NE(first, results.log.end());
  EXPECT_NE(std::find_if_not(first, results.log.end(), damped), results.log.end());
}

/// Converged, or (`stall_allowed`) stalled, whose returned iterate is its closest to
/// stationarity; either way the certificate must pass there.
void ExpectCertified(const std::shared_ptr<const GameProblem>& problem, const IlqResults& results,
                     bool stall_allowed = false) {
  if (stall_allowed && results.status == SolveStatus::kStalled) {
    EXPECT_LT(results.stationarity.maxCoeff(), 1e-2) << results.message;
  } else {
    ASSERT_EQ(results.status, SolveStatus::kConverged) << results.message;
  }
  NashCertifier certifier(problem, CertificateOptions{});
  const CertificateResults& certificate = certifier.Certify(results);
  for (const PlayerCertificate& p : certificate.players) {
    EXPECT_TRUE(p.certified) << "relative gap " << p.relative_nash_gap << ", " << p.message;
  }
}

/// The cars never closer than kMinSeparation, each within kMaxLaneOffset of its lane, their
/// steering angles within the limits up to kSteeringMargin: no spinning car, in the road.
void ExpectSensible(const Scenario& scenario, const Matrix& x) {
  const GameDims& d = scenario.baseline->dims();
  ASSERT_EQ(d.num_players(), 2);
  for (int k = 0; k < x.cols(); ++k) {
    const Point2 p0(x(d.state_offset(0), k), x(d.state_offset(0) + 1, k));
    const Point2 p1(x(d.state_offset(1), k), x(d.state_offset(1) + 1, k));
    EXPECT_GT((p0 - p1).norm(), kMinSeparation) << "step " << k;
    for (int i = 0; i < 2; ++i) {
      const ScenarioPlayer& player = scenario.players[i];
      const Point2 p(x(d.state_offset(i), k), x(d.state_offset(i) + 1, k));
      EXPECT_LT(scenario.polylines.at(player.lane)->Project(p).distance, kMaxLaneOffset)
          << player.name << " at step " << k;
      const auto phi = std::find(player.state_names.begin(), player.state_names.end(), "phi");
      ASSERT_NE(phi, player.state_names.end());
      const int row = d.state_offset(i) + static_cast<int>(phi - player.state_names.begin());
      EXPECT_LT(std::abs(x(row, k)), kSteeringLimit + kSteeringMargin)
          << player.name << " at step " << k;
    }
  }
}

TEST(LaneSwap, TheBaselineConvergesToACertifiedSensibleEquilibrium) {
  const Scenario scenario = LaneSwap();
  IlqSolver solver(scenario.baseline, scenario.baseline_options);
  const IlqResults& results = solver.Solve();
  ExpectCertified(scenario.baseline, results);
  ExpectSensible(scenario, results.trajectory.states);
}

TEST(LaneSwap, TheFlatSolverReachesACertifiedSensibleEquilibrium) {
  const Scenario scenario = LaneSwap();
  ASSERT_TRUE(scenario.flat.problem != nullptr) << scenario.flat_unavailable;
  FlatIlqSolver solver(scenario.flat, scenario.flat_options);
  const FlatResults& results = solver.Solve();
  // It converges in 249 iterations with gcc; clang's round-off (the sanitizer build) leaves its
  // last 60 undamped iterations at σ ≈ 4e-4, just above the tolerance, at a certified point.
  ExpectCertified(scenario.flat.problem, results.flat, /*stall_allowed=*/true);
  ExpectSensible(scenario, results.nonlinear.states);
}

}  // namespace
}  // namespace flinq
