// SPDX-License-Identifier: BSD-3-Clause
// After the first iteration, neither a solver iteration (backtracking or keeping a time-limited
// solve's best iterate included) nor an LQ solve touches the heap.
#include <gtest/gtest.h>

#include <vector>

#include "flinq/flat/flat_game.hpp"
#include "flinq/lq/dense_lq_game_solver.hpp"
#include "flinq/models/car_6d.hpp"
#include "flinq/scenarios/bundled.hpp"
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

// Starts around the game's own: positions and speeds moved, so that the route progress terms
// (which start at the projection of x0) move too.
std::vector<Vector> Starts(const Scenario& scenario) {
  const GameDims& d = scenario.baseline->dims();
  std::vector<Vector> starts;
  for (int n = 0; n < 4; ++n) {
    Vector x0 = scenario.baseline->initial_state;
    for (int i = 0; i < d.num_players(); ++i) {
      x0(d.state_offset(i)) += 0.7 * n - 0.3 * i;
      x0(d.state_offset(i) + 1) += 0.2 * n;
      x0(d.state_offset(i) + Car6D::kV) += 0.3 * n;
    }
    starts.push_back(x0);
  }
  return starts;
}

const Trajectory& Solution(const IlqResults& results) { return results.trajectory; }
const Trajectory& Solution(const FlatResults& results) { return results.flat.trajectory; }

// One solver serves several starts: from the entry of each solve after the first to its last
// iteration nothing is allocated (only the results' message and copies after it), and each
// result is a fresh solver's.
template <typename Solver, typename Fresh>
void ExpectStartsServedWithoutAllocating(Solver& solver, IlqSolver& inner,
                                         const std::vector<Vector>& starts, Fresh fresh) {
  std::vector<std::size_t> counts;
  counts.reserve(1000);
  inner.SetIterationCallback(
      [&](const IterationRecord&, const Trajectory&) { counts.push_back(AllocationCount()); });
  for (std::size_t n = 0; n < starts.size(); ++n) {
    counts.clear();
    const std::size_t before = AllocationCount();
    const Trajectory solved = Solution(solver.Solve(starts[n]));
    ASSERT_GE(counts.size(), 3u);
    if (n > 0) {
      EXPECT_EQ(counts.front(), before) << "start " << n << ": the setup allocated";
      EXPECT_EQ(counts.back(), before) << "start " << n << ": an iteration allocated";
    }
    EXPECT_EQ(solved.states, fresh(starts[n]).states) << "start " << n;
  }
}

TEST(NoAllocation, OneSolverServesManyStartsWithoutAllocating) {
  if (!testing::AllocationCountingEnabled()) GTEST_SKIP() << "allocation counting unavailable";
  // Three cars whose route progress terms start at their start's projection; the transform
  // starts them through TransformedCost.
  const Scenario scenario = LoadScenario(
      "overtaking", {{"flat.formulation", std::string("transform"), "--formulation"}});
  const std::vector<Vector> starts = Starts(scenario);
  IlqOptions options = scenario.baseline_options;
  options.max_iterations = 6;
  IlqSolver baseline(scenario.baseline, options);
  ExpectStartsServedWithoutAllocating(baseline, baseline, starts, [&](const Vector& x0) {
    return IlqSolver(scenario.baseline, options).Solve(x0).trajectory;
  });
  FlatIlqSolver flat(scenario.flat, options);
  ExpectStartsServedWithoutAllocating(flat, flat.solver(), starts, [&](const Vector& x0) {
    return FlatIlqSolver(scenario.flat, options).Solve(x0).flat.trajectory;
  });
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
