// SPDX-License-Identifier: BSD-3-Clause
// Full solves of the bundled games from their default starts, by each solver.
#include <benchmark/benchmark.h>

#include "flinq/experiments/solve.hpp"
#include "flinq/scenarios/bundled.hpp"

namespace flinq {
namespace {

void SolveGame(benchmark::State& state, const char* game, SolverKind kind) {
  const Scenario scenario = LoadScenario(game);
  const IlqOptions options = ResolveOptions(scenario, kind, OptionOverrides{});
  int iterations = 0;
  for (auto _ : state) {
    const SolveOutcome outcome = SolveScenario(scenario, kind, options);
    iterations = outcome.results.iterations;
    if (!outcome.results.converged()) state.SkipWithError("the solve did not converge");
  }
  state.counters["iterations"] = iterations;
}

BENCHMARK_CAPTURE(SolveGame, intersection_baseline, "intersection", SolverKind::kBaseline)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(SolveGame, intersection_flat, "intersection", SolverKind::kFlat)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(SolveGame, overtaking_baseline, "overtaking", SolverKind::kBaseline)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(SolveGame, overtaking_flat, "overtaking", SolverKind::kFlat)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(SolveGame, roundabout_baseline, "roundabout", SolverKind::kBaseline)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(SolveGame, roundabout_flat, "roundabout", SolverKind::kFlat)
    ->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace flinq
