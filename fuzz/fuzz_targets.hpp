// SPDX-License-Identifier: BSD-3-Clause
// The properties the fuzzers check, as plain functions: the libFuzzer binaries abort on a
// violation, and tests/fuzz replays every kept input through the same functions.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

namespace flinq::fuzz {

/// Any text must either load as a complete scenario or be rejected with flinq::ScenarioError
/// (no other exception) whose every line is "<source>: <json path>: <reason>", the path
/// leading into the file. Returns "" when it did, otherwise what went wrong.
std::string CheckScenarioLoader(const std::uint8_t* data, std::size_t size);

/// Builds a small game from the bytes (1–3 LinearDynamics or Unicycle4D players, a few cost
/// terms, horizon ≤ 15) and solves it with IlqSolver, and with FlatIlqSolver when every player
/// is a unicycle. A solve must not throw, and a converged one must be finite with the costs of
/// its trajectory. A game of linear players with quadratic terms only must be solved, with full
/// steps, to its exact feedback Nash equilibrium (DenseLqGameSolver). Returns "" when the
/// solves behaved (or the bytes describe no valid game), otherwise what went wrong.
std::string CheckRandomGame(const std::uint8_t* data, std::size_t size);

}  // namespace flinq::fuzz
