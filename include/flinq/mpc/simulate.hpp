// SPDX-License-Identifier: BSD-3-Clause
// `flinq simulate`: one solve's saved feedback strategies (a result file of `flinq solve -o`,
// docs/results.md) executed in closed loop on the true nonlinear dynamics from perturbed
// starts, beside its open-loop controls from the same starts (docs/mpc.md).
#pragma once

#include <limits>
#include <string>
#include <vector>

#include "flinq/experiments/monte_carlo.hpp"
#include "flinq/mpc/rollout.hpp"

namespace flinq::mpc {

/// The equilibrium a result file holds, in joint (stacked) form.
struct SavedSolve {
  std::string path, scenario, source;
  SolverKind solver{SolverKind::kBaseline};
  double dt{0.0}, initial_time{0.0};
  int horizon{0};
  std::vector<std::string> players;
  std::vector<std::vector<std::string>> state_names, input_names;  ///< per player
  Matrix states, controls;  ///< the saved (x, u): K + 1 and K columns
  /// The saved trajectory (s, v) and strategy v_k = −P_k s_k − α_k in the solver's
  /// coordinates (x, u for the baseline; ξ, z for the flat solver).
  Matrix solver_states, solver_controls;
  std::vector<Matrix> P;
  Matrix alpha;
};

/// Reads a result file. Throws InvalidArgument naming the file and the JSON path of the
/// first problem (missing, not JSON, not a solve result, inconsistent sizes).
SavedSolve ReadSavedSolve(const std::string& path);

/// Throws InvalidArgument unless `scenario` is the saved solve's game: same name, players,
/// state and input names, dt, initial time, horizon and initial state (and a flat game for a
/// flat solve).
void CheckSameGame(const Scenario& scenario, const SavedSolve& saved);

struct SimulationOptions {
  double perturb_sigma{0.0};      ///< initial-state spread, as `flinq mpc --perturb`
  double disturbance_sigma{0.0};  ///< process noise per step, as `flinq mpc --disturbance`
  unsigned seed{0};
  int runs{1};

  /// Throws InvalidArgument naming the option.
  void Validate() const;
};

/// One policy executed from one start.
struct ExecutedPolicy {
  Trajectory realized;        ///< on the true dynamics; a prefix when aborted
  Vector costs;               ///< J_i of the (x, u) game along `realized`
  double max_deviation{0.0};  ///< from the saved trajectory: max_k,i ‖p_i,k − p̂_i,k‖, m
  double minimum_distance{std::numeric_limits<double>::infinity()};
  bool aborted{false};
  std::string abort_reason;
};

struct SimulationRun {
  int index{0};
  Vector initial_state;
  ExecutedPolicy feedback;   ///< the saved strategies, fed the measured state every step
  ExecutedPolicy open_loop;  ///< the saved inputs u_k, whatever the state
};

struct Simulation {
  /// The re-execution check: the saved strategies rolled out through the solver's own
  /// dynamics from the saved first state, max_k ‖s_k − ŝ_k‖∞ against the saved trajectory.
  double reexecution_error{0.0};
  std::vector<SimulationRun> runs;
};

/// `options.runs` runs from the starts SampleInitialStates draws (σ = 0: the saved start);
/// run r's process noise is seeded from (seed, r), the same for both policies.
Simulation Simulate(const ScenarioSource& game, const SavedSolve& saved,
                    const SimulationOptions& options);

/// Means over the runs that did not abort, and the extremes, of one policy.
struct PolicySummary {
  int aborted_runs{0};
  Vector mean_costs;
  double mean_max_deviation{0.0}, max_deviation{0.0};
  double mean_minimum_distance{0.0};
  double minimum_distance{std::numeric_limits<double>::infinity()};
};
PolicySummary Summarize(const Simulation& simulation, bool feedback);

/// The file of `flinq simulate -o` (docs/mpc.md, schemas/simulation.schema.json).
std::string SimulationJson(const Scenario& scenario, const SavedSolve& saved,
                           const SimulationOptions& options, const Simulation& simulation);

}  // namespace flinq::mpc
