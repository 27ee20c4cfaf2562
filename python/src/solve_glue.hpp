// SPDX-License-Identifier: BSD-3-Clause
// The Python module's C++ side, free of Python types: a loaded game, one solve of it from any
// x0 with the experiments layer's ScenarioSolver, and its certificate. module.cpp only converts.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "flinq/experiments/monte_carlo.hpp"
#include "flinq/experiments/solve.hpp"

namespace flinq::python {

/// A loaded game: its scenario text and the game as written, solved from any x0 as it is.
/// Immutable, so that threads may solve it at once.
using GameHandle = std::shared_ptr<const ScenarioSource>;

std::vector<std::string> BundledNames();
/// A bundled game; throws ScenarioError naming the bundled games if there is none called so.
GameHandle LoadBundled(const std::string& name);
/// A bundled game by name, or else a scenario file by path (as `flinq solve` resolves it).
GameHandle LoadGame(const std::string& name_or_path);
/// Scenario JSON text; `source` names it in error messages.
GameHandle ParseGame(const std::string& text, const std::string& source);
/// `game` with the file's options replaced ("solver.KEY", "flat.solver.KEY", "flat.KEY", as
/// the flinq flags replace them); throws ScenarioError naming an override the file refuses.
GameHandle WithOptions(const GameHandle& game, const ScenarioOverrides& overrides);

/// One solve: the game solved (the x0 it was solved from is outcome.initial_state) and what the
/// solver returned.
struct Solution {
  std::shared_ptr<const Scenario> scenario;
  SolveOutcome outcome;
};

/// Solves `game` from `x0` (the game's own when absent) with the solver named "flat" or
/// "baseline", from zero inputs or warm-started from an earlier solution by the same solver.
/// Throws InvalidArgument naming what is wrong (CheckInitialState for x0).
std::shared_ptr<const Solution> Solve(const GameHandle& game, const std::string& solver,
                                      const std::optional<Vector>& x0, const Solution* warm_start,
                                      const OptionOverrides& overrides);

/// The feedback-Nash certificate of a solution (docs/certificate.md).
CertificateResults Certify(const Solution& solution, const CertificateOptions& options);

}  // namespace flinq::python
