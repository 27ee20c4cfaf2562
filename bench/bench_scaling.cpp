// SPDX-License-Identifier: BSD-3-Clause
// Scaling in players N and horizon K on the generated circle crossing (LQ solve, one ILQ
// iteration, full solves), and one ILQ iteration of each bundled game.
// bench/scaling_table.py turns the JSON output into the N × K tables of docs/PERFORMANCE.md.
#include <benchmark/benchmark.h>

#include <cstdint>
#include <memory>
#include <utility>
#include <vector>

#include "flinq/experiments/solve.hpp"
#include "flinq/lq/lq_game_solver.hpp"
#include "flinq/scenarios/bundled.hpp"
#include "flinq/scenarios/circle_crossing.hpp"
#include "flinq/solver/ilq_solver.hpp"

namespace flinq {
namespace {

const std::vector<int64_t> kPlayers{2, 3, 4, 6, 8};
const std::vector<int64_t> kHorizons{50, 100, 200, 400};

Scenario CircleCrossing(const benchmark::State& state) {
  CircleCrossingConfig config;
  config.num_players = static_cast<int>(state.range(0));
  config.horizon = static_cast<int>(state.range(1));
  return MakeCircleCrossing(config);
}

const GameProblem& Problem(const Scenario& scenario, SolverKind kind) {
  return kind == SolverKind::kFlat ? *scenario.flat.problem : *scenario.baseline;
}

/// The LQ game the solver builds in its first iteration: dynamics linearized and costs
/// quadraticized about the rollout of zero inputs.
LqGame FirstLqGame(const GameProblem& problem) {
  const GameDims& dims = problem.dims();
  const int K = problem.horizon;
  LqGame game(dims, K);
  game.sparsity = problem.dynamics->sparsity();
  auto dynamics_data = problem.dynamics->CreateData();
  Trajectory rollout(dims.nx(), dims.nu(), K);
  rollout.states.col(0) = problem.initial_state;
  for (int k = 0; k < K; ++k) {
    problem.dynamics->Step(rollout.states.col(k), rollout.controls.col(k),
                           rollout.states.col(k + 1), *dynamics_data);
  }
  for (int i = 0; i < dims.num_players(); ++i) {
    const PlayerCostModel& cost = *problem.costs[i];
    auto cost_data = cost.CreateData();
    for (int j = 0; j < dims.num_players(); ++j) game.reads_input[i][j] = cost.ReadsInput(j);
    for (int k = 0; k < K; ++k) {
      cost.QuadraticizeStage(problem.time(k), rollout.states.col(k), rollout.controls.col(k),
                             game.stages[k].costs[i], *cost_data);
    }
    cost.QuadraticizeTerminal(problem.time(K), rollout.states.col(K), game.terminal[i].Q,
                              game.terminal[i].l, *cost_data);
  }
  for (int k = 0; k < K; ++k) {
    problem.dynamics->Linearize(rollout.states.col(k), rollout.controls.col(k), game.stages[k].A,
                                game.stages[k].B, *dynamics_data);
  }
  return game;
}

void RunLqSolve(benchmark::State& state, const GameProblem& problem) {
  const LqGame game = FirstLqGame(problem);
  LqGameSolver solver(problem.dims(), problem.horizon);
  FeedbackStrategy strategy(problem.dims().nx(), problem.dims().nu(), problem.horizon);
  for (auto _ : state) {
    if (solver.Solve(game, strategy) != LqSolveStatus::kSuccess) {
      state.SkipWithError("the LQ game is singular or not finite");
      break;
    }
    benchmark::ClobberMemory();
  }
}

void ScalingLqSolve(benchmark::State& state, SolverKind kind) {
  const Scenario scenario = CircleCrossing(state);
  RunLqSolve(state, Problem(scenario, kind));
}

/// The LQ game of a paper game's first iteration, with its real dims and sparsity.
void BundledLqSolve(benchmark::State& state, const char* game, SolverKind kind) {
  const Scenario scenario = LoadScenario(game);
  RunLqSolve(state, Problem(scenario, kind));
}

/// Solve() with max_iterations = 1: the rollout of zero inputs and its costs, then one
/// iteration (linearize, quadraticize, LQ solve, line search, costs). The solver is built
/// outside the loop, as a planner reuses its workspace.
void RunOneIteration(benchmark::State& state, std::shared_ptr<const GameProblem> problem,
                     IlqOptions options) {
  options.max_iterations = 1;
  IlqSolver solver(std::move(problem), options);
  int backtracks = 0;
  for (auto _ : state) {
    const IlqResults& results = solver.Solve();
    if (results.iterations != 1) {
      state.SkipWithError(results.message.c_str());
      break;
    }
    backtracks = results.log.back().backtracks;
  }
  state.counters["backtracks"] = backtracks;
}

void ScalingIteration(benchmark::State& state, SolverKind kind) {
  const Scenario scenario = CircleCrossing(state);
  const bool flat = kind == SolverKind::kFlat;
  RunOneIteration(state, flat ? scenario.flat.problem : scenario.baseline,
                  flat ? scenario.flat_options : scenario.baseline_options);
}

void ScalingSolve(benchmark::State& state, SolverKind kind) {
  const Scenario scenario = CircleCrossing(state);
  int iterations = 0;
  bool converged = false;
  if (kind == SolverKind::kFlat) {
    FlatIlqSolver solver(scenario.flat, scenario.flat_options);
    for (auto _ : state) {
      const FlatResults& results = solver.Solve();
      iterations = results.flat.iterations;
      converged = results.flat.converged();
    }
  } else {
    IlqSolver solver(scenario.baseline, scenario.baseline_options);
    for (auto _ : state) {
      const IlqResults& results = solver.Solve();
      iterations = results.iterations;
      converged = results.converged();
    }
  }
  if (!converged) state.SkipWithError("the solve did not converge");
  state.counters["iterations"] = iterations;
}

void BundledIteration(benchmark::State& state, const char* game, SolverKind kind) {
  const Scenario scenario = LoadScenario(game);
  const IlqOptions options = ResolveOptions(scenario, kind, OptionOverrides{});
  RunOneIteration(state, kind == SolverKind::kFlat ? scenario.flat.problem : scenario.baseline,
                  options);
}

void ScalingGrid(benchmark::internal::Benchmark* b) {
  b->ArgNames({"N", "K"})->ArgsProduct({kPlayers, kHorizons});
}

BENCHMARK_CAPTURE(ScalingLqSolve, baseline, SolverKind::kBaseline)
    ->Apply(ScalingGrid)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(ScalingLqSolve, flat, SolverKind::kFlat)
    ->Apply(ScalingGrid)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(ScalingIteration, baseline, SolverKind::kBaseline)
    ->Apply(ScalingGrid)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(ScalingIteration, flat, SolverKind::kFlat)
    ->Apply(ScalingGrid)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(ScalingSolve, baseline, SolverKind::kBaseline)
    ->ArgNames({"N", "K"})
    ->ArgsProduct({{2, 3, 4}, {100}})
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(ScalingSolve, flat, SolverKind::kFlat)
    ->ArgNames({"N", "K"})
    ->ArgsProduct({{2, 3, 4}, {100}})
    ->Unit(benchmark::kMillisecond);

BENCHMARK_CAPTURE(BundledLqSolve, intersection_baseline, "intersection", SolverKind::kBaseline)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BundledLqSolve, intersection_flat, "intersection", SolverKind::kFlat)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BundledLqSolve, overtaking_baseline, "overtaking", SolverKind::kBaseline)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BundledLqSolve, overtaking_flat, "overtaking", SolverKind::kFlat)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BundledLqSolve, roundabout_baseline, "roundabout", SolverKind::kBaseline)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BundledLqSolve, roundabout_flat, "roundabout", SolverKind::kFlat)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BundledIteration, intersection_baseline, "intersection", SolverKind::kBaseline)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BundledIteration, intersection_flat, "intersection", SolverKind::kFlat)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BundledIteration, overtaking_baseline, "overtaking", SolverKind::kBaseline)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BundledIteration, overtaking_flat, "overtaking", SolverKind::kFlat)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BundledIteration, roundabout_baseline, "roundabout", SolverKind::kBaseline)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BundledIteration, roundabout_flat, "roundabout", SolverKind::kFlat)
    ->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace flinq
