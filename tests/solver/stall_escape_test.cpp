// SPDX-License-Identifier: BSD-3-Clause
// Escaping a stall (IlqOptions::saddle_escapes): a first run that ends `stalled` is certified at
// its best iterate and restarted from the deviations that gain, as at a saddle; if no restart
// converges, the stall is returned as it was (docs/algorithm.md, "Escaping a saddle or a stall").
#include <gtest/gtest.h>

#include <string>

#include "flinq/flat/flat_game.hpp"
#include "flinq/scenarios/scenario.hpp"
#include "flinq/solver/ilq_solver.hpp"
#include "flinq/solver/nash_certificate.hpp"

namespace flinq {
namespace {

Scenario Load(const std::string& relative) {
  return LoadScenarioFile(std::string(FLINQ_SOURCE_DIR) + "/scenarios/" + relative);
}

// A stall window of two iterations that no run can pass: the first run stalls far from the
// equilibrium, where the certificate finds deviations that gain, and every restart stalls too.
TEST(StallEscape, AStallNoRestartResolvesIsReturnedAsItWas) {
  const Scenario scenario = Load("intersection.json");
  IlqOptions options = scenario.baseline_options;
  options.stall_window = 2;
  options.stall_decrease = 1e-12;
  options.stall_damping = 0;
  IlqOptions without = options;
  without.saddle_escapes = 0;
  IlqSolver plain(scenario.baseline, without);
  const IlqResults stall = plain.Solve();
  ASSERT_EQ(stall.status, SolveStatus::kStalled) << stall.message;

  IlqSolver escaping(scenario.baseline, options);
  const IlqResults& results = escaping.Solve();
  EXPECT_EQ(results.saddle_escapes, options.saddle_escapes);  // every restart was tried
  EXPECT_EQ(results.status, SolveStatus::kStalled);
  EXPECT_NE(results.message.find("from a stall"), std::string::npos) << results.message;
  EXPECT_EQ(results.iterations, stall.iterations);
  EXPECT_EQ(results.returned_iteration, stall.returned_iteration);
  EXPECT_EQ(results.log.size(), stall.log.size());
  EXPECT_EQ(results.trajectory.states, stall.trajectory.states);
  EXPECT_EQ(results.trajectory.controls, stall.trajectory.controls);
  EXPECT_EQ(results.player_costs, stall.player_costs);
}

// scenarios/untuned/t_junction.json stalled with both solvers at its defaults (gaps 24 % and
// 48 % at the best iterate); with gcc one restart from the stall converges, certified. Where a
// wandering run ends is round-off's, so the property is asserted, not the status: a solve that
// restarted from a stall either converged to a certified equilibrium or returns its stall.
void ExpectEscapedOrStalled(const std::shared_ptr<const GameProblem>& problem,
                            const IlqResults& results, const IlqResults& without) {
  if (without.status != SolveStatus::kStalled) {
    EXPECT_EQ(results.saddle_escapes, 0) << "no stall, no restart from one";
    return;
  }
  if (results.status != SolveStatus::kConverged) {
    EXPECT_EQ(results.status, SolveStatus::kStalled) << results.message;
    EXPECT_EQ(results.trajectory.states, without.trajectory.states);
    return;
  }
  EXPECT_GE(results.saddle_escapes, 1);
  NashCertifier certifier(problem, CertificateOptions{});
  for (const PlayerCertificate& p : certifier.Certify(results).players) {
    EXPECT_TRUE(p.certified) << "relative gap " << p.relative_nash_gap << ", " << p.message;
  }
}

TEST(StallEscape, TheTJunctionsBaselineStallEndsCertifiedOrAsItWas) {
  const Scenario scenario = Load("untuned/t_junction.json");
  IlqOptions without = scenario.baseline_options;
  without.saddle_escapes = 0;
  IlqSolver plain(scenario.baseline, without);
  const IlqResults stall = plain.Solve();
  IlqSolver solver(scenario.baseline, scenario.baseline_options);
  ExpectEscapedOrStalled(scenario.baseline, solver.Solve(), stall);
}

TEST(StallEscape, TheTJunctionsFlatStallEndsCertifiedOrAsItWas) {
  const Scenario scenario = Load("untuned/t_junction.json");
  ASSERT_TRUE(scenario.flat.problem != nullptr) << scenario.flat_unavailable;
  IlqOptions without = scenario.flat_options;
  without.saddle_escapes = 0;
  FlatIlqSolver plain(scenario.flat, without);
  const IlqResults stall = plain.Solve().flat;
  FlatIlqSolver solver(scenario.flat, scenario.flat_options);
  ExpectEscapedOrStalled(scenario.flat.problem, solver.Solve().flat, stall);
}

}  // namespace
}  // namespace flinq
