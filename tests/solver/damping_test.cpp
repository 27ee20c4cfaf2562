// SPDX-License-Identifier: BSD-3-Clause
// Damping of the LQ step: a singular LQ game is retried with damping instead of ending the
// solve, neither the fixed nor the adaptive damping reaches the stationarity measure, and a
// damped convergence is finished with undamped steps (a damped step's fixed point is not the
// game's equilibrium).
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "flinq/solver/ilq_solver.hpp"
#include "support/games.hpp"

namespace flinq {
namespace {

TEST(Damping, ASingularLqStepIsRetriedDampedInsteadOfEndingTheSolve) {
  IlqOptions undamped;
  undamped.adaptive_damping = false;
  undamped.max_iterations = 5;
  IlqSolver plain(testing::SingularLqGame(), undamped);
  const IlqResults& failed = plain.Solve();
  EXPECT_EQ(failed.status, SolveStatus::kNumericalFailure);
  EXPECT_EQ(failed.failed_iteration, 1);
  EXPECT_NE(failed.message.find("singular"), std::string::npos) << failed.message;

  IlqOptions damped = undamped;
  damped.adaptive_damping = true;
  IlqSolver solver(testing::SingularLqGame(), damped);
  const IlqResults& results = solver.Solve();
  EXPECT_NE(results.status, SolveStatus::kNumericalFailure) << results.message;
  EXPECT_GE(results.iterations, 1);
  EXPECT_GT(results.log[0].damping, 0.0);
  EXPECT_GT(results.log[1].trajectory_change, 0.0);  // the damped step was taken
}

TEST(Damping, RegularizationDoesNotWeakenTheStationarityMeasure) {
  IlqOptions options;
  options.max_iterations = 1;
  IlqSolver plain(testing::TwoUnicyclesSwapping(), options);
  const double measure = plain.Solve().log[0].stationarity;
  options.control_regularization = 1e3;  // a large R_ii would shrink σ_i = ½gᵀR_ii⁻¹g/|J_i|
  IlqSolver regularized(testing::TwoUnicyclesSwapping(), options);
  const IlqResults& results = regularized.Solve();
  EXPECT_EQ(results.log[0].stationarity, measure);
  EXPECT_GT(measure, 0.0);
}

// Damping R_ii changes the LQ step's feedback gains, so the damped iteration's fixed point is
// stationary against gains that are not the players' responses. On an LQ game one undamped
// step reaches the exact equilibrium: the regularized solve must end there.
TEST(Damping, ADampedConvergenceEndsAtTheUndampedEquilibrium) {
  IlqSolver exact(testing::LinearQuadraticGame(), IlqOptions{});
  const IlqResults& reference = exact.Solve();
  ASSERT_EQ(reference.status, SolveStatus::kConverged) << reference.message;
  IlqOptions options;
  options.control_regularization = 10.0;
  IlqSolver regularized(testing::LinearQuadraticGame(), options);
  const IlqResults& results = regularized.Solve();
  ASSERT_EQ(results.status, SolveStatus::kConverged) << results.message;
  EXPECT_GT(results.iterations, reference.iterations);  // the damped steps were taken
  EXPECT_LT((results.trajectory.states - reference.trajectory.states).cwiseAbs().maxCoeff(), 1e-8);
  for (size_t k = 0; k < results.feedback.size(); ++k) {
    EXPECT_LT((results.feedback[k] - reference.feedback[k]).cwiseAbs().maxCoeff(), 1e-8) << k;
  }
}

// A stall test that no iteration can pass (σ must fall by 1e9 in two iterations) raises the
// stall damping at every window: 0.1, then 1, then 10 until the solve ends. Whatever its end,
// it never reports converged after a damped step.
TEST(Damping, ForcedStallsRaiseTheDampingAndConvergedMeansAnUndampedLastStep) {
  IlqOptions options;
  options.stall_window = 2;
  options.stall_decrease = 1e-9;
  IlqSolver solver(testing::TwoUnicyclesSwapping(), options);
  const IlqResults& results = solver.Solve();
  std::vector<double> raised;
  for (const IterationRecord& record : results.log) {
    if (record.damping > 0.0 && (raised.empty() || record.damping > raised.back())) {
      raised.push_back(record.damping);
    }
  }
  ASSERT_FALSE(raised.empty()) << results.message;
  for (size_t j = 0; j < raised.size(); ++j) EXPECT_DOUBLE_EQ(raised[j], 0.1 * std::pow(10.0, j));
  if (results.status == SolveStatus::kConverged) {
    EXPECT_EQ(results.log[results.iterations - 1].damping, 0.0);
  } else {
    EXPECT_EQ(results.status, SolveStatus::kStalled) << results.message;
  }
}

}  // namespace
}  // namespace flinq
