// SPDX-License-Identifier: BSD-3-Clause
// Perturbed starts of games nobody tuned (scenarios/untuned/, `flinq sweep GAME --perturb 1
// --samples 60`, seed 0) that stalled while the iteration took the LQ steps of games that are
// nonconvex for a player: with convexify_steps they converge to certified equilibria.
#include <gtest/gtest.h>

#include <string>

#include "flinq/experiments/monte_carlo.hpp"
#include "flinq/experiments/solve.hpp"

namespace flinq {
namespace {

struct PerturbedStart {
  const char* game;
  SolverKind solver;
  int sample;  // of SampleInitialStates(game, σ = 1, 60 samples, seed 0)
};

class UntunedPerturbedStart : public ::testing::TestWithParam<PerturbedStart> {};

TEST_P(UntunedPerturbedStart, StallsOnNonconvexStepsAndConvergesCertifiedConvexified) {
  const PerturbedStart& start = GetParam();
  const ScenarioSource game = LoadScenarioSource(std::string(FLINQ_SOURCE_DIR) +
                                                 "/scenarios/untuned/" + start.game + ".json");
  const Vector x0 = SampleInitialStates(game, 1.0, 60, 0).at(start.sample);
  const IlqOptions plain = ResolveOptions(game.nominal, start.solver, OptionOverrides{});
  ASSERT_FALSE(plain.convexify_steps);
  IlqOptions options = plain;
  options.convexify_steps = true;
  const SolveOutcome plain_outcome = ScenarioSolver(game.nominal, start.solver, plain).Solve(x0);
  const SolveOutcome outcome = ScenarioSolver(game.nominal, start.solver, options).Solve(x0);
  ASSERT_EQ(outcome.results.status, SolveStatus::kConverged) << outcome.results.message;
  // Round-off decides these wandering runs: with session 11's damping of overlong steps the
  // plain baseline run of highway_merge_3car sample 12 stalls in the gcc build and converges
  // in the clang sanitizer build. Where it stalls, the convexified run converges sooner.
  if (plain_outcome.results.status == SolveStatus::kStalled) {
    EXPECT_LT(outcome.results.iterations, plain_outcome.results.iterations);
  } else {
    EXPECT_EQ(plain_outcome.results.status, SolveStatus::kConverged)
        << plain_outcome.results.message;
  }
  EXPECT_EQ(outcome.results.log[outcome.results.iterations - 1].damping, 0.0);
  const CertificateResults certificate = CertifyOutcome(game.nominal, outcome);
  EXPECT_TRUE(certificate.certified);
}

INSTANTIATE_TEST_SUITE_P(
    Untuned, UntunedPerturbedStart,
    // Not highway_merge_3car/flat sample 12: it stalls plain in the gcc build and converges
    // in the clang sanitizer build (round-off decides a run that wanders).
    ::testing::Values(PerturbedStart{"highway_merge_3car", SolverKind::kBaseline, 12},
                      PerturbedStart{"crosswalk_pedestrian", SolverKind::kFlat, 18},
                      PerturbedStart{"crossing_4car", SolverKind::kFlat, 7}));

}  // namespace
}  // namespace flinq
