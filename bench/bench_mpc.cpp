// SPDX-License-Identifier: BSD-3-Clause
// A warm-started receding-horizon replan of each bundled game by each solver, beside a cold
// solve of the same receding game in the same reused workspace; and how closely replans under a
// budget keep it (docs/mpc.md).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <memory>
#include <vector>

#include "flinq/core/percentile.hpp"
#include "flinq/core/thread_clock.hpp"
#include "flinq/mpc/receding_horizon.hpp"
#include "flinq/scenarios/bundled.hpp"

namespace flinq::mpc {
namespace {

/// Replans after the first before the planner starts over (from a paused clock).
constexpr int kReplansPerStart = 20;

PlannerOptions Planner(SolverKind kind) {
  PlannerOptions planner;
  planner.solver = kind;
  return planner;
}

void ColdSolve(benchmark::State& state, const char* game, SolverKind kind) {
  const Scenario scenario = LoadScenario(game);
  const RecedingHorizonPlanner planner(scenario, Planner(kind),
                                       ResolveOptions(scenario, kind, OptionOverrides{}));
  IlqSolver solver(planner.receding_problem(), planner.warm_options());
  Vector x0(planner.receding_problem()->dims().nx());
  planner.ToSolverState(scenario.baseline->initial_state, x0);
  int iterations = 0;
  for (auto _ : state) {
    const IlqResults& results = solver.Solve(x0);
    iterations = results.iterations;
    if (!results.converged()) state.SkipWithError("the cold solve did not converge");
  }
  state.counters["iterations"] = iterations;
}

/// One step of a noise-free closed loop: replan one step later from the predicted state.
void WarmReplan(benchmark::State& state, const char* game, SolverKind kind) {
  const Scenario scenario = LoadScenario(game);
  const IlqOptions options = ResolveOptions(scenario, kind, OptionOverrides{});
  const GameProblem& problem = *scenario.baseline;
  std::unique_ptr<RecedingHorizonPlanner> planner;
  int step = 0;
  const auto restart = [&] {
    planner = std::make_unique<RecedingHorizonPlanner>(scenario, Planner(kind), options);
    planner->Replan(problem.time(0), problem.initial_state);
    step = 0;
  };
  restart();
  Vector predicted = problem.initial_state;
  double iterations = 0.0;
  int replans = 0, converged = 0;
  for (auto _ : state) {
    if (step == kReplansPerStart) {
      state.PauseTiming();
      restart();
      state.ResumeTiming();
    }
    predicted = planner->plan().states.col(1);
    const Plan& plan = planner->Replan(problem.time(++step), predicted);
    iterations += plan.iterations;
    converged += plan.status == PlanStatus::kConverged;
    ++replans;
  }
  state.counters["iterations"] = iterations / replans;
  state.counters["converged"] = static_cast<double>(converged) / replans;
}

/// Overruns past a budget (ms, 0 when met) as counters: their max and p99, the fraction missed;
/// and the mean fraction of the budget used, from the sum of the times over the budget.
void ReportOverruns(benchmark::State& state, const std::vector<double>& overruns_ms,
                    double used) {
  state.counters["overrun_max_ms"] = *std::max_element(overruns_ms.begin(), overruns_ms.end());
  state.counters["overrun_p99_ms"] = Percentile(overruns_ms, 0.99);
  state.counters["missed"] =
      std::count_if(overruns_ms.begin(), overruns_ms.end(), [](double o) { return o > 0.0; }) /
      static_cast<double>(overruns_ms.size());
  state.counters["budget_used"] = used / static_cast<double>(overruns_ms.size());
}

/// Warm replans of a noise-free closed loop under a budget of `budget_ms` each, on the wall
/// clock: each replan's latency less the budget, and the mean fraction of the budget used.
void BudgetedReplan(benchmark::State& state, const char* game, SolverKind kind, double budget_ms) {
  const Scenario scenario = LoadScenario(game);
  const IlqOptions options = ResolveOptions(scenario, kind, OptionOverrides{});
  const GameProblem& problem = *scenario.baseline;
  PlannerOptions planner_options = Planner(kind);
  planner_options.budget_s = 1e-3 * budget_ms;
  std::unique_ptr<RecedingHorizonPlanner> planner;
  int step = 0;
  const auto restart = [&] {
    planner = std::make_unique<RecedingHorizonPlanner>(scenario, planner_options, options);
    planner->Replan(problem.time(0), problem.initial_state);
    step = 0;
  };
  restart();
  std::vector<double> overruns_ms;
  double used = 0.0;
  for (auto _ : state) {
    if (step == kReplansPerStart) {
      state.PauseTiming();
      restart();
      state.ResumeTiming();
    }
    const Plan& plan = planner->Replan(problem.time(step + 1), planner->plan().states.col(1));
    ++step;
    state.PauseTiming();
    overruns_ms.push_back(std::max(0.0, 1e3 * plan.latency_s - budget_ms));
    used += 1e3 * plan.latency_s / budget_ms;
    state.ResumeTiming();
  }
  ReportOverruns(state, overruns_ms, used);
}

/// The solves of BudgetedReplan's replans alone, with the solver's clock the thread's CPU time,
/// which another process's load does not stretch: each solve's time less the budget. The warm
/// starts come from an unbudgeted planner's replans (untimed).
void BudgetedWarmSolve(benchmark::State& state, const char* game, SolverKind kind,
                       double budget_ms) {
  const Scenario scenario = LoadScenario(game);
  const IlqOptions options = ResolveOptions(scenario, kind, OptionOverrides{});
  const GameProblem& problem = *scenario.baseline;
  std::unique_ptr<RecedingHorizonPlanner> planner;
  std::unique_ptr<IlqSolver> solver;
  int step = 0;
  const auto restart = [&] {
    planner = std::make_unique<RecedingHorizonPlanner>(scenario, Planner(kind), options);
    planner->Replan(problem.time(0), problem.initial_state);
    IlqOptions budgeted = planner->warm_options();
    budgeted.max_time_s = 1e-3 * budget_ms;
    solver = std::make_unique<IlqSolver>(planner->receding_problem(), budgeted);
    solver->SetClock(ThreadCpuSeconds);
    step = 0;
  };
  restart();
  Vector x0(planner->receding_problem()->dims().nx());
  std::vector<double> overruns_ms;
  double used = 0.0;
  for (auto _ : state) {
    state.PauseTiming();
    if (step == kReplansPerStart) restart();
    const Vector predicted = planner->plan().states.col(1);
    planner->Replan(problem.time(++step), predicted);  // sets the warm start and the window
    planner->ToSolverState(predicted, x0);
    state.ResumeTiming();
    const IlqResults& results = solver->Solve(x0, planner->warm_start(), planner->warm_feedback());
    state.PauseTiming();
    overruns_ms.push_back(std::max(0.0, 1e3 * results.solve_time_s - budget_ms));
    used += 1e3 * results.solve_time_s / budget_ms;
    state.ResumeTiming();
  }
  ReportOverruns(state, overruns_ms, used);
}

#define FLINQ_MPC_BENCHMARKS(game)                                             \
  BENCHMARK_CAPTURE(ColdSolve, game##_baseline, #game, SolverKind::kBaseline)  \
      ->Unit(benchmark::kMillisecond);                                         \
  BENCHMARK_CAPTURE(WarmReplan, game##_baseline, #game, SolverKind::kBaseline) \
      ->Unit(benchmark::kMillisecond);                                         \
  BENCHMARK_CAPTURE(ColdSolve, game##_flat, #game, SolverKind::kFlat)          \
      ->Unit(benchmark::kMillisecond);                                         \
  BENCHMARK_CAPTURE(WarmReplan, game##_flat, #game, SolverKind::kFlat)         \
      ->Unit(benchmark::kMillisecond)

FLINQ_MPC_BENCHMARKS(intersection);
FLINQ_MPC_BENCHMARKS(overtaking);
FLINQ_MPC_BENCHMARKS(roundabout);
FLINQ_MPC_BENCHMARKS(two_unicycles);
// Roundabout's baseline replans take about 16 ms without a budget: 5 ms stops nearly all of them
// on the budget, 20 ms (the closed-loop study's) some.
#define FLINQ_BUDGET_BENCHMARKS(kind, budget_ms)                                            \
  BENCHMARK_CAPTURE(kind, roundabout_baseline_##budget_ms##ms, "roundabout",                \
                    SolverKind::kBaseline, budget_ms)                                       \
      ->Unit(benchmark::kMillisecond)
FLINQ_BUDGET_BENCHMARKS(BudgetedReplan, 5);
FLINQ_BUDGET_BENCHMARKS(BudgetedReplan, 20);
FLINQ_BUDGET_BENCHMARKS(BudgetedWarmSolve, 5);
FLINQ_BUDGET_BENCHMARKS(BudgetedWarmSolve, 20);

}  // namespace
}  // namespace flinq::mpc
