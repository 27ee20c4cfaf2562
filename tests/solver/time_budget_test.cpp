// SPDX-License-Identifier: BSD-3-Clause
// The time budget max_time_s, on a test's clock so that every solve is deterministic: the
// solver starts no piece of work (an iterate's evaluation, an LQ solve, a line-search trial)
// that would end past the budget, so it overruns by at most one piece; and wherever it stops,
// it returns the iterate closest to stationarity, never one half computed.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "flinq/core/check.hpp"
#include "flinq/solver/ilq_solver.hpp"
#include "support/games.hpp"

namespace flinq {
namespace {

/// Every read of this clock advances it by a tick, so that each piece of work the solver times
/// lasts as many ticks as it reads the clock: an LQ solve 1, a line-search trial inside the
/// trust region 8 (its stationarity reads the costs' and the LQ game's phase times), the record
/// of an accepted iterate 4.
struct TickingClock {
  static constexpr double kTick = 1e-3;
  double now{0.0};
  double operator()() { return now += kTick; }
};

/// The longest piece in ticks: a trial inside the trust region with the record of its iterate.
constexpr int kLongestPieceTicks = 8 + 4;

bool Contains(const std::string& text, const char* part) {
  return text.find(part) != std::string::npos;
}

/// The ticks of the same solve without a budget.
int UnbudgetedTicks(const std::shared_ptr<GameProblem>& problem, const IlqOptions& options) {
  IlqSolver solver(problem, options);
  TickingClock clock;
  solver.SetClock([&clock] { return clock(); });
  return static_cast<int>(std::lround(solver.Solve().solve_time_s / TickingClock::kTick));
}

// Every budget shorter than the whole solve, tick by tick: the solve ends time_limit at most one
// piece past it and returns the evaluated iterate with the smallest max_i σ_i. Before the checks
// inside an iteration, a budget that ran out early in an iteration overran it by the rest of it.
TEST(TimeBudget, ASolveOverrunsItsBudgetByAtMostOnePieceOfWork) {
  const auto problem = testing::TwoUnicyclesSwapping();
  IlqOptions options;
  options.trust_region = 0.5;  // small enough that the line search backtracks
  const int ticks = UnbudgetedTicks(problem, options);
  int stops_in_an_lq_solve = 0, stops_in_a_line_search = 0;
  for (int budget = 1; budget < ticks; ++budget) {
    options.max_time_s = budget * TickingClock::kTick;
    IlqSolver solver(problem, options);
    TickingClock clock;
    solver.SetClock([&clock] { return clock(); });
    std::vector<Trajectory> iterates;
    solver.SetIterationCallback([&](const IterationRecord&, const Trajectory& trajectory) {
      iterates.push_back(trajectory);
    });
    const IlqResults& results = solver.Solve();
    ASSERT_EQ(results.status, SolveStatus::kTimeLimit) << budget << ": " << results.message;
    EXPECT_LE(results.solve_time_s - options.max_time_s,
              (kLongestPieceTicks + 0.5) * TickingClock::kTick)
        << budget << " ticks: " << results.message;
    stops_in_an_lq_solve += Contains(results.message, "LQ solve");
    stops_in_a_line_search += Contains(results.message, "line search");
    int closest = -1;  // the last iterate is returned only if none was evaluated
    for (int p = 0; p <= results.iterations; ++p) {
      const double sigma = results.log[p].stationarity;
      if (!std::isnan(sigma) && (closest < 0 || sigma < results.log[closest].stationarity)) {
        closest = p;
      }
    }
    ASSERT_EQ(results.returned_iteration, closest < 0 ? results.iterations : closest) << budget;
    EXPECT_EQ(results.trajectory.states, iterates[results.returned_iteration].states) << budget;
    EXPECT_EQ(results.player_costs, results.cost_log.col(results.returned_iteration)) << budget;
  }
  EXPECT_GT(stops_in_an_lq_solve, 0);
  EXPECT_GT(stops_in_a_line_search, 0);
}

// The solve reports the longest piece its checks timed (what a caller keeps free for an
// overrun): a trial inside the trust region with its record; and SetMaxTime budgets the
// following solves as the option does.
TEST(TimeBudget, ASolveReportsItsLongestPieceAndSetMaxTimeBudgetsTheNextSolves) {
  const auto problem = testing::TwoUnicyclesSwapping();
  IlqOptions options;
  options.trust_region = 0.5;
  IlqSolver solver(problem, options);
  TickingClock clock;
  solver.SetClock([&clock] { return clock(); });
  const IlqResults unbudgeted = solver.Solve();
  EXPECT_EQ(std::lround(unbudgeted.longest_piece_s / TickingClock::kTick), kLongestPieceTicks);

  options.max_time_s = 0.5 * unbudgeted.solve_time_s;
  IlqSolver budgeted(problem, options);
  TickingClock budgeted_clock;
  budgeted.SetClock([&budgeted_clock] { return budgeted_clock(); });
  const IlqResults& expected = budgeted.Solve();
  ASSERT_EQ(expected.status, SolveStatus::kTimeLimit);
  solver.SetMaxTime(options.max_time_s);
  clock.now = 0.0;
  const IlqResults& results = solver.Solve();
  EXPECT_EQ(results.message, expected.message);
  EXPECT_EQ(results.trajectory.states, expected.trajectory.states);
  EXPECT_THROW(solver.SetMaxTime(0.0), InvalidArgument);
}

// The LQ game of SingularLqGame's iterate 0 is singular undamped: a budget that runs out after
// that solve ends the solve there, not after another rung of the damping ladder.
TEST(TimeBudget, TheDampingLadderStopsBeforeARungPastTheBudget) {
  const auto problem = testing::SingularLqGame();
  int stops_between_rungs = 0;
  for (int budget = 1; budget < 40; ++budget) {  // iterations 1 and 2
    IlqOptions options;
    options.max_time_s = budget * TickingClock::kTick;
    IlqSolver solver(problem, options);
    TickingClock clock;
    solver.SetClock([&clock] { return clock(); });
    const IlqResults& results = solver.Solve();
    ASSERT_EQ(results.status, SolveStatus::kTimeLimit) << budget << ": " << results.message;
    EXPECT_LE(results.solve_time_s - options.max_time_s,
              (kLongestPieceTicks + 0.5) * TickingClock::kTick)
        << budget << " ticks: " << results.message;
    if (Contains(results.message, "the last, at damping 0, was singular")) {
      ++stops_between_rungs;
      EXPECT_EQ(results.log[0].damping, 0.0);  // no rung was climbed
      EXPECT_EQ(results.failed_iteration, -1);
    }
  }
  EXPECT_GT(stops_between_rungs, 0);
}

// A stop inside iteration 0, after its LQ solve overwrote the strategy, still returns the warm
// start as it came: its rollout and the feedback it was rolled out with.
TEST(TimeBudget, AStopInTheFirstIterationReturnsTheWarmStartAndItsFeedback) {
  const auto problem = testing::TwoUnicyclesSwapping();
  IlqSolver reference(problem, IlqOptions{});
  const IlqResults solved = reference.Solve();
  Trajectory start = solved.trajectory;
  start.controls *= 0.5;  // not stationary: iteration 0 takes a step
  std::vector<Matrix> feedback = solved.feedback;
  for (Matrix& P : feedback) P *= 0.5;
  int stops_after_the_lq_solve = 0;
  for (int budget = 1; budget < 40; ++budget) {
    IlqOptions options;
    options.max_time_s = budget * TickingClock::kTick;
    IlqSolver solver(problem, options);
    TickingClock clock;
    solver.SetClock([&clock] { return clock(); });
    Trajectory rollout;
    solver.SetIterationCallback([&](const IterationRecord& record, const Trajectory& iterate) {
      if (record.iteration == 0) rollout = iterate;
    });
    const IlqResults& results = solver.Solve(start, feedback);
    if (results.iterations > 0) break;  // the budgets from here on let iteration 0 finish
    ASSERT_EQ(results.status, SolveStatus::kTimeLimit) << budget << ": " << results.message;
    stops_after_the_lq_solve += Contains(results.message, "line search");
    EXPECT_EQ(results.returned_iteration, 0);
    EXPECT_EQ(results.trajectory.states, rollout.states) << budget;
    for (std::size_t k = 0; k < feedback.size(); ++k) {
      EXPECT_EQ(results.feedback[k], feedback[k]) << budget << " ticks, step " << k;
    }
  }
  EXPECT_GT(stops_after_the_lq_solve, 0);
}

// The iteration callback runs inside the solve: its time counts against the budget, and the
// line search keeps room for it. Recording each iterate takes 30 ms here, the rest nothing.
TEST(TimeBudget, TheBudgetKeepsRoomToRecordAnAcceptedIterate) {
  IlqOptions options;
  options.convergence_tolerance = 1e-12;  // never converges: only the budget ends the solve
  options.max_time_s = 0.1;
  IlqSolver solver(testing::TwoUnicyclesSwapping(), options);
  double now = 0.0;
  solver.SetClock([&now] { return now; });
  solver.SetIterationCallback([&now](const IterationRecord&, const Trajectory&) { now += 0.03; });
  const IlqResults& results = solver.Solve();
  ASSERT_EQ(results.status, SolveStatus::kTimeLimit) << results.message;
  EXPECT_EQ(results.iterations, 2);  // a third record would end at 0.12 s
  EXPECT_LE(results.solve_time_s, options.max_time_s);
}

}  // namespace
}  // namespace flinq
