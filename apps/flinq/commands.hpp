// SPDX-License-Identifier: BSD-3-Clause
// Subcommands of the flinq tool; each adds itself to the application.
#pragma once

#include <CLI/CLI.hpp>

namespace flinq::cli {

/// Exit codes shared by every command.
enum ExitCode { kExitOk = 0, kExitNotConverged = 1, kExitInvalidInput = 2 };

/// `flinq list`: the bundled games.
void AddListCommand(CLI::App& app);
/// `flinq solve GAME|FILE`: one solve, a summary on stdout, optionally a result JSON.
void AddSolveCommand(CLI::App& app);
/// `flinq sweep GAME` and `flinq merge DIR...`: the (η0, ε) sensitivity study.
void AddSweepCommand(CLI::App& app);
/// `flinq report INPUT... -o FILE`: the HTML report of sweeps and result files.
void AddReportCommand(CLI::App& app);
/// `flinq reproduce`: the paper's games with both solvers, results and RESULTS.md.
void AddReproduceCommand(CLI::App& app);
/// `flinq mpc GAME|FILE`: closed-loop receding-horizon planning (docs/mpc.md).
void AddMpcCommand(CLI::App& app);
/// `flinq simulate RESULT.json`: a solve's saved strategies in closed loop (docs/mpc.md).
void AddSimulateCommand(CLI::App& app);

}  // namespace flinq::cli
