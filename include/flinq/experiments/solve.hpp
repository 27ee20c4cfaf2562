// SPDX-License-Identifier: BSD-3-Clause
// One solve of a scenario by either algorithm, and its result as JSON.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "flinq/flat/flat_game.hpp"
#include "flinq/scenarios/scenario.hpp"
#include "flinq/solver/ilq_results.hpp"
#include "flinq/solver/ilq_solver.hpp"
#include "flinq/solver/nash_certificate.hpp"

namespace flinq {

enum class SolverKind { kBaseline, kFlat };

const char* ToString(SolverKind kind);
/// "baseline" or "flat"; throws InvalidArgument otherwise.
SolverKind ParseSolverKind(const std::string& name);

/// Overrides of a scenario's resolved solver options, set by code: a sweep's (η0, ε) pair,
/// the references' settings, the Python module's keywords and `flinq solve --paper-protocol`.
/// The CLI's flags of the file's options are ScenarioOverrides instead (applied to the file's
/// JSON, so that the loader checks them).
struct OptionOverrides {
  std::optional<double> eta0, epsilon, tolerance, stationarity_tolerance, max_time_s;
  std::optional<int> max_iterations;
  bool paper_protocol{false};  ///< IlqOptions::UsePaperProtocol
};

struct SolveOutcome {
  SolverKind solver{SolverKind::kBaseline};
  IlqOptions options;    ///< what the solve used
  Vector initial_state;  ///< the x0 (in x) the game was solved from
  IlqResults results;    ///< in the solver's coordinates: (x, u) or (ξ, z)
  Trajectory nonlinear;  ///< (x, u) for both solvers
  /// J_i of the original (x, u) game at `nonlinear`, for both solvers. For the flat solver
  /// `results.player_costs` is the flat game's own J_i, which differs unless its costs are
  /// the exact transformation of these.
  Vector game_costs;
  double minimum_distance;  ///< closest approach of any two players, m
  /// Per player, the largest distance from its lane's centre line, m (NaN without a lane).
  Vector max_lane_deviation;
  /// The feedback-Nash certificate, when one was requested (CertifyOutcome).
  std::optional<CertificateResults> certificate;
};

/// The scenario's options for `kind` with the overrides applied (validated).
IlqOptions ResolveOptions(const Scenario& scenario, SolverKind kind,
                          const OptionOverrides& overrides);
/// Throws InvalidArgument unless x0 is a finite state of the scenario's game, naming the
/// entry at fault as the file would (players[i].initial_state.NAME).
void CheckInitialState(const Scenario& scenario, const VectorCRef& x0);
/// One algorithm on a scenario's game, solved from any number of starts: the game and the
/// solver with its workspace are built once (the Monte Carlo study keeps one per worker).
/// The scenario must outlive it.
class ScenarioSolver {
 public:
  /// Throws InvalidArgument if the flat game is unavailable (Scenario::flat_unavailable says
  /// why) or the options are invalid.
  ScenarioSolver(const Scenario& scenario, SolverKind kind, const IlqOptions& options);
  ~ScenarioSolver();

  /// Solves the game from x0 (a state of the (x, u) game; the costs that depend on the start
  /// measure from it), from zero inputs or warm-started from an earlier outcome of the same
  /// solver. Throws InvalidArgument on a bad x0 (CheckInitialState; one singular for the flat
  /// game, naming the player).
  SolveOutcome Solve(const VectorCRef& x0, const SolveOutcome* warm_start = nullptr);

 private:
  const Scenario& scenario_;
  SolverKind kind_;
  IlqOptions options_;
  std::unique_ptr<IlqSolver> baseline_;
  std::unique_ptr<FlatIlqSolver> flat_;
  GameData game_data_;  // the (x, u) game's, for its costs at the solution
};

/// Solves the scenario's game for `kind` from its own initial state (ScenarioSolver).
SolveOutcome SolveScenario(const Scenario& scenario, SolverKind kind, const IlqOptions& options,
                           const SolveOutcome* warm_start = nullptr);

/// Certifies an outcome for the game its solver solved: the (x, u) game for the baseline,
/// the (ξ, z) game of `scenario.flat` for the flat solver. Throws InvalidArgument if the
/// outcome's trajectory is not finite (a failed solve has nothing to certify).
/// `progress`, if set, is called as NashCertifier::SetProgressCallback describes.
CertificateResults CertifyOutcome(const Scenario& scenario, const SolveOutcome& outcome,
                                  const CertificateOptions& options = CertificateOptions{},
                                  NashCertifier::ProgressCallback progress = {});

/// Smallest distance between two players' positions over all steps (∞ for fewer than two
/// players whose models declare a position).
double MinimumDistance(const Scenario& scenario, const Matrix& states);
/// Largest distance of player i's position from the centre line of its lane (the polyline
/// of its first lane_center term) over all steps; NaN if it has no lane.
double MaxLaneDeviation(const Scenario& scenario, int player, const Matrix& states);
/// Every J_i of `problem` along a trajectory (stage costs plus the terminal cost), its costs
/// started at x0 (GameProblem::Start).
Vector TrajectoryCosts(const GameProblem& problem, const Trajectory& trajectory,
                       const VectorCRef& x0);

/// One named term's share of J_i along a trajectory.
struct TermCost {
  std::string name;
  int input_of{-1};  ///< the player whose input a control term reads; −1 for a state term
  double value{0.0};
};
/// J_i of the original (x, u) game started at x0 split by cost term (they sum to
/// game_costs(i)); empty when player i's cost is not a PlayerCost of named terms.
std::vector<TermCost> CostByTerm(const Scenario& scenario, int player, const Trajectory& nonlinear,
                                 const VectorCRef& x0);

/// The result file of `flinq solve -o`, documented in docs/results.md and
/// schemas/result.schema.json: scenario, solver, status, timing, per-iteration log, every
/// player's trajectory, costs (original game, per term, the flat game's own), lane
/// deviation and feedback strategy; and the certificate when the outcome has one.
std::string ResultJson(const Scenario& scenario, const SolveOutcome& outcome);

}  // namespace flinq
