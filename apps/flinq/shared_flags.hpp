// SPDX-License-Identifier: BSD-3-Clause
// The flags every command shares: --solver, and the scenario file's solver and formulation
// options under the file's own names (--tolerance for solver.tolerance, --formulation for
// flat.formulation). A given flag replaces the file's value, for both solvers, and is
// checked by the loader as the file's would be, its problems named by the flag.
#pragma once

#include <CLI/CLI.hpp>
#include <string>
#include <vector>

#include "flinq/experiments/monte_carlo.hpp"
#include "flinq/scenarios/scenario.hpp"

namespace flinq::cli {

/// Adds a flag for every key of the file's `solver` and `flat` sections except `except`
/// (the sweep's --eta0 and --epsilon are ranges of its own); each given flag appends its
/// override to `overrides`, which must outlive the parse.
void AddScenarioFlags(CLI::App& command, ScenarioOverrides& overrides,
                      const std::vector<std::string>& except = {});

/// A check of a flag's value: a positive number (inf allowed), worded as the loader words it.
CLI::Validator PositiveValue();
/// A check of a flag's value: one of `choices`, worded as the loader words it.
CLI::Validator OneOf(const std::vector<std::string>& choices);

/// --solver: "baseline" or "flat", or with `list` a comma-separated list of them.
void AddSolverFlag(CLI::App& command, std::string& solver, bool list);
/// The solver of --solver; throws InvalidArgument naming --solver.
SolverKind ParseSolver(const std::string& text);
/// The solvers of a --solver list, in order; throws InvalidArgument naming --solver.
std::vector<SolverKind> ParseSolverList(const std::string& text);

/// A bundled game or a scenario file with the overrides applied, and its text with them (the
/// Monte Carlo study re-parses it for every initial state).
ScenarioSource LoadGame(const std::string& name_or_path, const ScenarioOverrides& overrides);

}  // namespace flinq::cli
