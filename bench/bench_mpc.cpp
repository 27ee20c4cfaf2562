// SPDX-License-Identifier: BSD-3-Clause
// A warm-started receding-horizon replan of each bundled game by each solver, beside a cold
// solve of the same receding game in the same reused workspace (docs/mpc.md).
#include <benchmark/benchmark.h>

#include <memory>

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

}  // namespace
}  // namespace flinq::mpc
