// SPDX-License-Identifier: BSD-3-Clause
// One solve of a scenario by either algorithm, and its result as JSON.
#pragma once

#include <optional>
#include <string>

#include "flinq/scenarios/scenario.hpp"
#include "flinq/solver/ilq_results.hpp"
#include "flinq/solver/nash_certificate.hpp"

namespace flinq {

enum class SolverKind { kBaseline, kFlat };

const char* ToString(SolverKind kind);
/// "baseline" or "flat"; throws InvalidArgument otherwise.
SolverKind ParseSolverKind(const std::string& name);

/// Overrides of a scenario's solver options, as given on the command line.
struct OptionOverrides {
  std::optional<double> eta0, epsilon, tolerance, max_time_s;
  std::optional<int> max_iterations;
};

struct SolveOutcome {
  SolverKind solver{SolverKind::kBaseline};
  IlqOptions options;       ///< what the solve used
  IlqResults results;       ///< in the solver's coordinates: (x, u) or (ξ, z)
  Trajectory nonlinear;     ///< (x, u) for both solvers
  double minimum_distance;  ///< closest approach of any two players, m
  /// The feedback-Nash certificate, when one was requested (CertifyOutcome).
  std::optional<CertificateResults> certificate;
};

/// The scenario's options for `kind` with the overrides applied (validated).
IlqOptions ResolveOptions(const Scenario& scenario, SolverKind kind,
                          const OptionOverrides& overrides);
/// Solves the scenario's game for `kind`, from zero inputs or warm-started from an earlier
/// outcome of the same solver; throws InvalidArgument if the flat game is unavailable
/// (Scenario::flat_unavailable says why).
SolveOutcome SolveScenario(const Scenario& scenario, SolverKind kind, const IlqOptions& options,
                           const SolveOutcome* warm_start = nullptr);

/// Certifies an outcome for the game its solver solved: the (x, u) game for the baseline,
/// the (ξ, z) game of `scenario.flat` for the flat solver. Throws InvalidArgument if the
/// outcome's trajectory is not finite (a failed solve has nothing to certify).
CertificateResults CertifyOutcome(const Scenario& scenario, const SolveOutcome& outcome,
                                  const CertificateOptions& options = CertificateOptions{});

/// Smallest distance between two players' positions over all steps (∞ for one player).
double MinimumDistance(const Scenario& scenario, const Matrix& states);

/// The result file of `flinq solve` (docs/cli.md): scenario, solver, status, iterations,
/// timing, per-iteration log and every player's states, controls and cost; and the
/// certificate when the outcome has one.
std::string ResultJson(const Scenario& scenario, const SolveOutcome& outcome);

}  // namespace flinq
