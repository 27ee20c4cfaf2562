// SPDX-License-Identifier: BSD-3-Clause
// Subcommands of the flinq tool; each adds itself to the application.
#pragma once

#include <CLI/CLI.hpp>

namespace flinq::cli {

/// `flinq demo`: solves the two-unicycle example game and prints a summary.
void AddDemoCommand(CLI::App& app);

}  // namespace flinq::cli
