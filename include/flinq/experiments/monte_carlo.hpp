// SPDX-License-Identifier: BSD-3-Clause
// Robustness over initial states: a game solved by both algorithms at their default settings
// from many random initial states around its own (docs/sweep_format.md).
#pragma once

#include <atomic>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "flinq/core/percentile.hpp"
#include "flinq/experiments/sweep.hpp"

namespace flinq {

/// What one unit of the spread σ (`--perturb`) stands for: the standard deviation of each
/// player's p_x and p_y, of its heading θ and of its speed v. Other states (a car's φ and a)
/// keep their nominal values.
struct PerturbationScale {
  static constexpr double kPositionM = 1.0;
  static constexpr double kHeadingRad = 0.05;
  static constexpr double kSpeedMps = 0.5;
  /// Sampled speeds are clamped to at least this multiple of the player's min_speed, so that
  /// no sample starts at (or next to) the flat model's singularity.
  static constexpr double kSpeedFloorFactor = 2.0;
};

struct MonteCarloOptions {
  double sigma{1.0};  ///< spread σ, in units of PerturbationScale
  int samples{100};
  unsigned seed{0};
  std::vector<SolverKind> solvers{SolverKind::kBaseline, SolverKind::kFlat};
  int jobs{0};                         ///< worker threads; 0 means one per core
  int shard_index{0}, shard_count{1};  ///< run the samples with index ≡ shard_index mod count

  /// Throws InvalidArgument naming the option.
  void Validate() const;
};

/// A game's scenario text (read for the players' min_speed) and the nominal game, which every
/// sample is solved on from its own start (ScenarioSolver): the defaults that depend on the
/// start (a route_progress term's initial_arc_length) follow it, as if the file had been
/// written with that start.
struct ScenarioSource {
  std::string text, source;
  Scenario nominal;
};

/// A bundled game by name, or else a scenario file by path, as LoadScenario resolves it.
ScenarioSource LoadScenarioSource(const std::string& name_or_path);

/// The lowest speed a sample may start with, per player: kSpeedFloorFactor × its min_speed.
std::vector<double> SpeedFloors(const ScenarioSource& game);

/// Initial states x0 ~ the nominal one with independent normal offsets on every player's p_x,
/// p_y (sd σ·kPositionM), θ (σ·kHeadingRad) and v (σ·kSpeedMps, then clamped to the speed
/// floor); one per sample, from one generator seeded with `seed` (the same for every solver
/// and shard). σ = 0 gives the nominal state exactly.
std::vector<Vector> SampleInitialStates(const ScenarioSource& game, double sigma, int samples,
                                        unsigned seed);

/// The game with initial state x0 (same size as the nominal one), parsed anew from the text
/// (the Python module's solve from x0). Throws ScenarioError if the state is invalid for the
/// scenario (e.g. singular for the flat model).
Scenario WithInitialState(const ScenarioSource& game, const Vector& x0);

struct MonteCarloRow {
  SolverKind solver{SolverKind::kBaseline};
  int index{0};           ///< sample; -1 for the nominal solve
  Vector initial_offset;  ///< x0 − nominal x0
  SolveStatus status{SolveStatus::kMaxIterations};
  int iterations{0};
  double solve_time_s{0.0};
  /// J_i of the game on (x, u) at the returned (x, u) trajectory, the same measure for both
  /// solvers (the flat solver's own costs are on (ξ, z)); NaN when not finite.
  Vector costs;
  double minimum_distance{0.0};  ///< closest approach of two players, m
  bool success{false};           ///< converged, with a finite trajectory and costs
};

struct MonteCarloResult {
  std::vector<MonteCarloRow> nominal;  ///< one per solver in options.solvers
  std::vector<MonteCarloRow> rows;     ///< completed runs, ordered by index then solver
  bool interrupted{false};
};

/// Success counts, status counts and percentiles of the solve times of successes (NaN
/// without successes).
struct MonteCarloStatistics {
  int completed{0}, successes{0};
  std::map<std::string, int> statuses;
  double time_p50_s{std::numeric_limits<double>::quiet_NaN()};
  double time_p90_s{std::numeric_limits<double>::quiet_NaN()};
  double time_p99_s{std::numeric_limits<double>::quiet_NaN()};
};
MonteCarloStatistics Statistics(const MonteCarloResult& result, SolverKind kind);

/// Solves the nominal game with each solver, then every sample of this shard with every
/// solver on `options.jobs` threads, each reusing its solvers from sample to sample. Setting `*stop` ends the run early, keeping finished runs.
MonteCarloResult RunMonteCarlo(const ScenarioSource& game, const MonteCarloOptions& options,
                               const SweepProgress& progress, const std::atomic<bool>* stop);

/// Writes DIR/monte_carlo.csv, monte_carlo.json and scene.json (docs/sweep_format.md); a
/// directory may hold an (η0, ε) sweep of the same game too.
void WriteMonteCarlo(const std::string& directory, const ScenarioSource& game,
                     const MonteCarloOptions& options, const MonteCarloResult& result);

/// Joins the Monte Carlo files of shard directories into `output` (used by MergeSweeps).
void MergeMonteCarlo(const std::vector<std::string>& directories, const std::string& output);

}  // namespace flinq
