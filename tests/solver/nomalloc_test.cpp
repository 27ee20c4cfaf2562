// SPDX-License-Identifier: BSD-3-Clause
// After the first iteration, neither a solver iteration (backtracking or keeping a time-limited
// solve's best iterate included) nor an LQ solve touches the heap.
#include <gtest/gtest.h>

#include <vector>

#include "flinq/flat/flat_game.hpp"
#include "flinq/lq/dense_lq_game_solver.hpp"
#include "flinq/solver/ilq_solver.hpp"
#include "support/alloc_counter.hpp"
#include "support/games.hpp"

namespace flinq {
namespace {

using testing::AllocationCount;

TEST(NoAllocation, SolverIterationsAfterTheFirst) {
  if (!testing::AllocationCountingEnabled()) GTEST_SKIP() << "allocation counting unavailable";
  IlqOptions options;
  options.convergence_tolerance = 1e-8;
  options.initial_step = 0.5;
  options.trust_region = 0.5;  // small enough that the line search backtracks
  IlqSolver solver(testing::TwoUnicyclesSwapping(), options);
  std::vector<std::size_t> counts;
  counts.reserve(options.max_iterations + 1);
  int backtracks_after_the_first = 0;  // the iterations whose allocations are checked
  solver.SetIterationCallback([&](const IterationRecord& record, const Trajectory&) {
    counts.push_back(AllocationCount());
    if (record.iteration >= 2) backtracks_after_the_first += record.backtracks;
  });
  const IlqResults& results = solver.Solve();
  ASSERT_EQ(results.status, SolveStatus::kConverged) << results.message;
  ASSERT_GE(counts.size(), 4u);
  EXPECT_GT(backtracks_after_the_first, 0) << "the backtracking path was not exercised";
  for (std::size_t p = 2; p < counts.size(); ++p) {
    EXPECT_EQ(counts[p], counts[1]) << "iteration " << p << " allocated";
  }
}

TEST(NoAllocation, TimeLimitedSolveKeepsItsBestIterateWithoutAllocating) {
  if (!testing::AllocationCountingEnabled()) GTEST_SKIP() << "allocation counting unavailable";
  IlqOptions options;
  options.convergence_tolerance = 1e-8;
  options.max_time_s = 1e6;  // finite: every improving iterate is copied to the best buffers
  IlqSolver solver(testing::TwoUnicyclesSwapping(), options);
  std::vector<std::size_t> counts;
  counts.reserve(options.max_iterations + 1);
  solver.SetIterationCallback(
      [&](const IterationRecord&, const Trajectory&) { counts.push_back(AllocationCount()); });
  const IlqResults& results = solver.Solve();
  ASSERT_EQ(results.status, SolveStatus::kConverged) << results.message;
  ASSERT_GE(counts.size(), 4u);
  // The copy runs at an iteration p ≥ 2 whose change is below every earlier one.
  int copies_after_the_first = 0;
  double best_change = results.log[1].trajectory_change;
  for (std::size_t p = 2; p < results.log.size(); ++p) {
    if (results.log[p].trajectory_change < best_change) {
      best_change = results.log[p].trajectory_change;
      ++copies_after_the_first;
    }
  }
  EXPECT_GT(copies_after_the_first, 0);
  for (std::size_t p = 2; p < counts.size(); ++p) {
    EXPECT_EQ(counts[p], counts[1]) << "iteration " << p << " allocated";
  }
}

TEST(NoAllocation, SecondSolveOfTheSameProblemAllocatesOnlyItsResultCopies) {
  if (!testing::AllocationCountingEnabled()) GTEST_SKIP() << "allocation counting unavailable";
  IlqSolver solver(testing::TwoUnicyclesSwapping(), IlqOptions{});
  solver.Solve();
  std::vector<std::size_t> counts;
  counts.reserve(1000);
  solver.SetIterationCallback(
      [&](const IterationRecord&, const Trajectory&) { counts.push_back(AllocationCount()); });
  solver.Solve();
  ASSERT_GE(counts.size(), 2u);
  // Every iteration of the second solve, the first included, runs in reused storage.
  EXPECT_EQ(counts.back(), counts.front());
}

TEST(NoAllocation, FlatSolverIterationsWithTransformedCosts) {
  if (!testing::AllocationCountingEnabled()) GTEST_SKIP() << "allocation counting unavailable";
  IlqOptions options;
  options.initial_step = 0.5;
  options.convergence_tolerance = 1e-6;
  options.trust_region_in_nonlinear_state = true;  // also exercises the mapped trust region
  FlatIlqSolver solver(MakeTransformedFlatGame(*testing::TwoUnicyclesSwapping(), false), options);
  std::vector<std::size_t> counts;
  counts.reserve(options.max_iterations + 1);
  solver.solver().SetIterationCallback(
      [&](const IterationRecord&, const Trajectory&) { counts.push_back(AllocationCount()); });
  ASSERT_TRUE(solver.Solve().flat.converged());
  ASSERT_GE(counts.size(), 4u);
  for (std::size_t p = 2; p < counts.size(); ++p) {
    EXPECT_EQ(counts[p], counts[1]) << "iteration " << p << " allocated";
  }
}

template <typename Solver>
void ExpectSecondLqSolveAllocatesNothing() {
  const GameDims dims({6, 6, 4}, {2, 2, 2});
  LqGame game(dims, 50);
  for (LqStage& s : game.stages) {
    s.A.setIdentity();
    s.B.setConstant(0.1);
    for (StageQuadratic& c : s.costs) {
      c.Q.setIdentity();
      for (Matrix& R : c.R) R.setIdentity();
    }
  }
  for (auto& row : game.reads_input) row.assign(3, 1);
  Solver solver(dims, 50);
  FeedbackStrategy strategy(dims.nx(), dims.nu(), 50);
  LqValues values = solver.MakeValues();
  ASSERT_EQ(solver.Solve(game, strategy, values), LqSolveStatus::kSuccess);
  const std::size_t before = AllocationCount();
  ASSERT_EQ(solver.Solve(game, strategy), LqSolveStatus::kSuccess);
  ASSERT_EQ(solver.Solve(game, strategy, values), LqSolveStatus::kSuccess);
  EXPECT_EQ(AllocationCount(), before);
}

TEST(NoAllocation, LqSolve) {
  if (!testing::AllocationCountingEnabled()) GTEST_SKIP() << "allocation counting unavailable";
  ExpectSecondLqSolveAllocatesNothing<LqGameSolver>();
}

TEST(NoAllocation, DenseLqSolve) {
  if (!testing::AllocationCountingEnabled()) GTEST_SKIP() << "allocation counting unavailable";
  ExpectSecondLqSolveAllocatesNothing<DenseLqGameSolver>();
}

}  // namespace
}  // namespace flinq
