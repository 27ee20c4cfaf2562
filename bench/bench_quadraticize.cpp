// SPDX-License-Identifier: BSD-3-Clause
// Quadraticizing every player's cost over the horizon, as IlqSolver::BuildLqGame does, for a
// bundled game's direct flat costs and for its (x, u) costs wrapped in TransformedCost, both
// along the direct flat solve's trajectory; and the ratio of the two, timed interleaved in one
// run so that the machine's load cancels.
#include <benchmark/benchmark.h>

#include <memory>
#include <utility>
#include <vector>

#include "flinq/core/thread_clock.hpp"
#include "flinq/experiments/solve.hpp"
#include "flinq/flat/transformed_cost.hpp"
#include "flinq/lq/lq_game.hpp"
#include "flinq/scenarios/bundled.hpp"
#include "flinq/solver/game_problem.hpp"

namespace flinq {
namespace {

/// One formulation's costs with their scratch and outputs, along a fixed (ξ, z) trajectory.
/// The scratch comes from GameProblem::CreateData, as in a solve, so that costs that share
/// work across a stage (TransformedCost) do so here too.
class Quadraticization {
 public:
  Quadraticization(const GameProblem& flat,
                   std::vector<std::shared_ptr<const PlayerCostModel>> costs,
                   const Trajectory& trajectory)
      : problem_(flat), trajectory_(trajectory) {
    problem_.costs = std::move(costs);
    data_ = problem_.CreateData();
    const GameDims& d = flat.dims();
    stages_.assign(static_cast<std::size_t>(flat.horizon) * problem_.costs.size(),
                   StageQuadratic(d));
    terminal_Q_ = Matrix::Zero(d.nx(), d.nx());
    terminal_l_ = Vector::Zero(d.nx());
  }

  /// Every player's stage and terminal quadratic along the trajectory. Not inlined: the
  /// callgrind commands of docs/PERFORMANCE.md count the instructions inside it.
  [[gnu::noinline]] void Run() {
    const int K = problem_.horizon, n = static_cast<int>(problem_.costs.size());
    for (int k = 0; k < K; ++k) {
      for (int i = 0; i < n; ++i) {
        problem_.QuadraticizeStage(i, k, trajectory_, stages_[k * n + i], data_);
      }
    }
    for (int i = 0; i < n; ++i) {
      problem_.QuadraticizeTerminal(i, trajectory_, terminal_Q_, terminal_l_, data_);
    }
    benchmark::DoNotOptimize(stages_.back().Q.data());
    benchmark::DoNotOptimize(terminal_Q_.data());
  }

 private:
  GameProblem problem_;
  const Trajectory& trajectory_;
  GameData data_;
  std::vector<StageQuadratic> stages_;
  Matrix terminal_Q_;
  Vector terminal_l_;
};

/// A bundled game (direct flat costs), its transformed costs and the direct flat solution.
struct Game {
  Scenario scenario;
  Trajectory trajectory;
  std::vector<std::shared_ptr<const PlayerCostModel>> transformed;

  explicit Game(const char* name) : scenario(LoadScenario(name)) {
    const IlqOptions options = ResolveOptions(scenario, SolverKind::kFlat, OptionOverrides{});
    trajectory = SolveScenario(scenario, SolverKind::kFlat, options).results.trajectory;
    for (const auto& cost : scenario.baseline->costs) {
      transformed.push_back(std::make_shared<TransformedCost>(cost, scenario.flat.flat, false));
    }
  }
  Quadraticization Direct() const {
    return Quadraticization(*scenario.flat.problem, scenario.flat.problem->costs, trajectory);
  }
  Quadraticization Transformed() const {
    return Quadraticization(*scenario.flat.problem, transformed, trajectory);
  }
};

const Game& Cached(const char* name) {
  // Built once per game and process: the solve is not part of what is timed.
  static std::vector<std::unique_ptr<Game>> games;
  for (const auto& game : games) {
    if (game->scenario.name == name) return *game;
  }
  games.push_back(std::make_unique<Game>(name));
  return *games.back();
}

void Quadraticize(benchmark::State& state, const char* name, bool transformed) {
  const Game& game = Cached(name);
  Quadraticization q = transformed ? game.Transformed() : game.Direct();
  for (auto _ : state) q.Run();
}

// CPU time of the thread, which other processes on the shared machine do not inflate.
double SecondsOf(Quadraticization& q) {
  const double start = ThreadCpuSeconds();
  q.Run();
  return ThreadCpuSeconds() - start;
}

// Counter "ratio": transformed time over direct time, both timed in every iteration.
void Ratio(benchmark::State& state, const char* name) {
  const Game& game = Cached(name);
  Quadraticization direct = game.Direct(), transformed = game.Transformed();
  double direct_s = 0.0, transformed_s = 0.0;
  for (auto _ : state) {
    direct_s += SecondsOf(direct);
    transformed_s += SecondsOf(transformed);
  }
  state.counters["ratio"] = transformed_s / direct_s;
  state.counters["direct_ms"] = 1e3 * direct_s / static_cast<double>(state.iterations());
  state.counters["transform_ms"] = 1e3 * transformed_s / static_cast<double>(state.iterations());
}

BENCHMARK_CAPTURE(Quadraticize, intersection_direct, "intersection", false)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(Quadraticize, intersection_transform, "intersection", true)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(Quadraticize, overtaking_direct, "overtaking", false)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(Quadraticize, overtaking_transform, "overtaking", true)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(Quadraticize, roundabout_direct, "roundabout", false)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(Quadraticize, roundabout_transform, "roundabout", true)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(Ratio, intersection, "intersection")->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(Ratio, overtaking, "overtaking")->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(Ratio, roundabout, "roundabout")->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace flinq
