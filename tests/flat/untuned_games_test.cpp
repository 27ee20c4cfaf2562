// SPDX-License-Identifier: BSD-3-Clause
// The automatic cost transform on car games nobody tuned for it (and one baseline solve): the games
// in scenarios/untuned/ and the bundled car games with their flat_costs removed and "flat":
// {"formulation": "transform"}, solved by the flat solver from the files' defaults. Each must
// converge to a certified local feedback Nash equilibrium (unilateral deviations by iLQR,
// NashCertifier) that is physically sensible: no two players closer than 1 m, every car within 4 m
// of its lane. A few of them are asserted for the baseline solver too (UntunedBaselineSolve).
#include <gtest/gtest.h>

#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "flinq/flat/flat_game.hpp"
#include "flinq/scenarios/bundled.hpp"
#include "flinq/scenarios/scenario.hpp"
#include "flinq/solver/ilq_solver.hpp"
#include "flinq/solver/nash_certificate.hpp"

namespace flinq {
namespace {

constexpr double kMinSeparation = 1.0;            // m, between two players' positions, one a car
constexpr double kMinPedestrianSeparation = 0.5;  // m, between two pedestrians: shoulders
constexpr double kMaxLaneOffset = 4.0;  // m, from a car's lane_center polyline

/// A bundled game as the identical game for both solvers: every player's x-space costs
/// transformed, the flat_costs gone, the flat solver overrides kept.
Scenario TransformedBundledGame(const std::string& name) {
  for (const BundledScenario& bundled : BundledScenarios()) {
    if (name != bundled.name) continue;
    nlohmann::json game = nlohmann::json::parse(bundled.text);
    for (nlohmann::json& player : game["players"]) player.erase("flat_costs");
    game["flat"]["formulation"] = "transform";
    return ParseScenario(game.dump(), "<bundled>/" + name + " (transform)");
  }
  ADD_FAILURE() << "no bundled game " << name;
  return {};
}

Scenario LoadUntunedGame(const std::string& name) {
  return LoadScenarioFile(std::string(FLINQ_UNTUNED_SCENARIO_DIR) + "/" + name + ".json");
}

void ExpectCertified(const std::shared_ptr<const GameProblem>& problem, const IlqResults& results,
                     const Scenario& scenario) {
  ASSERT_EQ(results.status, SolveStatus::kConverged) << results.message;
  NashCertifier certifier(problem, CertificateOptions{});
  const CertificateResults& certificate = certifier.Certify(results);
  for (std::size_t i = 0; i < certificate.players.size(); ++i) {
    const PlayerCertificate& p = certificate.players[i];
    EXPECT_TRUE(p.certified) << scenario.players[i].name << ": relative gap "
                             << p.relative_nash_gap << ", " << p.message;
  }
  EXPECT_TRUE(certificate.certified);
}

/// No two players closer than kMinSeparation (two pedestrians: kMinPedestrianSeparation), every
/// car within kMaxLaneOffset of its lane.
void ExpectSensible(const Scenario& scenario, const Matrix& x) {
  const GameDims& d = scenario.baseline->dims();
  for (int k = 0; k < x.cols(); ++k) {
    for (int i = 0; i < d.num_players(); ++i) {
      const ScenarioPlayer& player = scenario.players[i];
      const Point2 p_i(x(d.state_offset(i), k), x(d.state_offset(i) + 1, k));
      for (int j = i + 1; j < d.num_players(); ++j) {
        const Point2 p_j(x(d.state_offset(j), k), x(d.state_offset(j) + 1, k));
        const bool pedestrians = player.model != "Car6D" && scenario.players[j].model != "Car6D";
        const double separation = pedestrians ? kMinPedestrianSeparation : kMinSeparation;
        EXPECT_GT((p_i - p_j).norm(), separation)
            << player.name << " and " << scenario.players[j].name << " at step " << k;
        if ((p_i - p_j).norm() <= separation) return;
      }
      if (player.model != "Car6D") continue;
      ASSERT_FALSE(player.lane.empty()) << player.name << " has no lane_center cost";
      const double offset = scenario.polylines.at(player.lane)->Project(p_i).distance;
      EXPECT_LT(offset, kMaxLaneOffset) << player.name << " at step " << k;
      if (offset >= kMaxLaneOffset) return;
    }
  }
}

void ExpectCertifiedAndSensible(const Scenario& scenario) {
  ASSERT_TRUE(scenario.flat.problem != nullptr) << scenario.flat_unavailable;
  ASSERT_EQ(scenario.flat_formulation, "transform");
  FlatIlqSolver solver(scenario.flat, scenario.flat_options);
  const FlatResults& results = solver.Solve();
  ExpectCertified(scenario.flat.problem, results.flat, scenario);
  ExpectSensible(scenario, results.nonlinear.states);
}

class UntunedGame : public ::testing::TestWithParam<std::string> {};
class UntunedBaselineSolve : public ::testing::TestWithParam<std::string> {};
class BundledTransformedGame : public ::testing::TestWithParam<std::string> {};

TEST_P(UntunedGame, ConvergesToACertifiedSensibleEquilibrium) {
  ExpectCertifiedAndSensible(LoadUntunedGame(GetParam()));
}

TEST_P(UntunedBaselineSolve, ConvergesToACertifiedSensibleEquilibrium) {
  const Scenario scenario = LoadUntunedGame(GetParam());
  IlqSolver solver(scenario.baseline, scenario.baseline_options);
  const IlqResults& results = solver.Solve();
  ExpectCertified(scenario.baseline, results, scenario);
  ExpectSensible(scenario, results.trajectory.states);
}

TEST_P(BundledTransformedGame, ConvergesToACertifiedSensibleEquilibrium) {
  ExpectCertifiedAndSensible(TransformedBundledGame(GetParam()));
}

// Both cars start on their lane's centre line, the fast one behind: by symmetry no iterate
// moves either sideways, and the solve stops at the saddle where the fast car drives through
// the truck. The restart from the fast car's swerve (the player the second-order test flags,
// its deviation found by its exact curvature: its inputs, the truck's open-loop ones), with
// convexified steps, leaves the saddle for a sensible passing at a certified equilibrium.
// Before the restarts convexified, its plain steps stopped `stalled` there (gcc) or short of it
// (clang's sanitizer build): the iterations count is round-off's, not asserted.
TEST(UntunedBaselineGame, EscapesTheOvertakingSaddleToASensiblePass) {
  const Scenario scenario = LoadUntunedGame("overtake_truck");
  IlqSolver solver(scenario.baseline, scenario.baseline_options);
  const IlqResults& results = solver.Solve();
  EXPECT_GE(results.saddle_escapes, 1);
  ExpectCertified(scenario.baseline, results, scenario);
  ExpectSensible(scenario, results.trajectory.states);
}

// The flat solve stops at the same saddle. There the fast car's Gauss–Newton model has
// negative curvature (step 22) along which J_i rises: it omits the maps' second derivatives,
// weighted by the proximity term's large gradient. Its exact curvature finds the swerve that
// pays: a best response off the centre line, a real gap (it was `indefinite`, gap 0).
TEST(UntunedFlatGame, TheFastCarsExactCurvatureRefutesTheOvertakingSaddle) {
  const Scenario scenario = LoadUntunedGame("overtake_truck");
  IlqOptions options = scenario.flat_options;
  options.saddle_escapes = 0;
  FlatIlqSolver solver(scenario.flat, options);
  const IlqResults& saddle = solver.Solve().flat;
  ASSERT_EQ(saddle.status, SolveStatus::kSaddlePoint) << saddle.message;
  NashCertifier certifier(scenario.flat.problem, CertificateOptions{});
  const PlayerCertificate& fast = certifier.Certify(saddle).players[0];
  EXPECT_EQ(fast.status, BestResponseStatus::kConverged) << fast.message;
  EXPECT_GT(fast.relative_nash_gap, 2e-3);
  GameData data = scenario.flat.problem->CreateData();
  EXPECT_NEAR(scenario.flat.problem->Cost(0, fast.best_response, data), fast.best_response_cost,
              1e-9 * fast.cost);
  const int py = scenario.flat.problem->dims().state_offset(0) + 1;
  const auto lateral = fast.best_response.states.row(py).array() - saddle.trajectory.states(py, 0);
  EXPECT_GT(lateral.abs().maxCoeff(), 0.1);  // m: the symmetry is broken
}

// A stop at a saddle (or a stall) whose iterate is stationary to the tolerance and certified by
// unilateral deviations is an equilibrium to both tolerances: the solve says `converged`, and
// keeps the stop's reason in its message. narrow_gap_robots from sample 5 of `flinq sweep FILE
// --perturb 1 --samples 60 --solver flat`: the second-order test flags a robot's input Hessian,
// yet no robot's best deviation gains 1e-4 of its cost. Whichever status round-off leads to,
// it must agree with the certificate.
TEST(UntunedFlatGame, AStopThatTheCertificateCertifiesIsConverged) {
  const Scenario scenario = LoadUntunedGame("narrow_gap_robots");
  Vector x0 = scenario.baseline->initial_state;
  x0 << x0(0) + 0.30876584435955223, x0(1) - 0.46045353536066536, x0(2) - 0.018845507917538695,
      x0(3) - 0.23470746476802407, x0(4) + 0.40173793015120651, x0(5) - 1.2765794463683688,
      x0(6) + 0.12244708539516935, x0(7) + 0.89698159443320913;
  IlqOptions plain = scenario.flat_options;
  plain.saddle_escapes = 0;
  FlatIlqSolver stop_solver(scenario.flat, plain);
  const IlqResults stop = stop_solver.Solve(x0).flat;
  FlatIlqSolver solver(scenario.flat, scenario.flat_options);
  const IlqResults& results = solver.Solve(x0).flat;
  NashCertifier certifier(scenario.flat.problem, CertificateOptions{});
  const bool certified = certifier.Certify(results).certified;
  if (results.status == SolveStatus::kConverged) {
    EXPECT_TRUE(certified) << results.message;
  } else {
    EXPECT_FALSE(certified &&
                 results.stationarity.maxCoeff() <= scenario.flat_options.stationarity_tolerance)
        << results.message;
  }
  if (stop.status == SolveStatus::kSaddlePoint &&
      NashCertifier(scenario.flat.problem, CertificateOptions{}).Certify(stop).certified) {
    EXPECT_EQ(results.status, SolveStatus::kConverged) << results.message;
    EXPECT_NE(results.message.find("though the solve had stopped"), std::string::npos);
    EXPECT_EQ(results.saddle_escapes, 0);
  }
}

INSTANTIATE_TEST_SUITE_P(Flat, UntunedGame,
                         ::testing::Values("intersection_2car", "highway_merge_3car",
                                           "crossing_4car", "crosswalk_pedestrian", "left_turn",
                                           "corridor_pedestrians", "overtake_truck",
                                           "overtake_oncoming", "left_turn_two_oncoming",
                                           "narrow_gap_robots"));
// Not right_hook_cyclist: its flat solve converges certified at the file's start, but a start
// moved by 1e-9 m reaches another certified equilibrium (the cyclist brakes, the car cuts in
// front): round-off picks the equilibrium (docs/transform.md).
// lane_swap_2car: tests/solver/lane_swap_test.cpp (with its steering limits).
// Session 12's games whose baseline solve reaches a certified equilibrium from every setting
// tried (`flinq solve FILE --solver baseline --certify` with η0 0.5 or 1, ε 5 or 20, positions,
// convexified steps: one equilibrium each, up to the stationarity tolerance; narrow_gap_robots'
// flat solves find its mirror image too). Not right_hook_cyclist: its baseline solve is chaotic
// (several equilibria over those settings, its default one a cyclist's U-turn in the bike lane).
INSTANTIATE_TEST_SUITE_P(Baseline, UntunedBaselineSolve,
                         ::testing::Values("left_turn_two_oncoming", "narrow_gap_robots"));
INSTANTIATE_TEST_SUITE_P(Flat, BundledTransformedGame,
                         ::testing::Values("intersection", "overtaking", "roundabout"));

}  // namespace
}  // namespace flinq
