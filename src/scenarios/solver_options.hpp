// SPDX-License-Identifier: BSD-3-Clause
// Reading a scenario file's solver options (docs/scenarios.md, "Solver options").
#pragma once

#include <string>
#include <vector>

#include "flinq/solver/ilq_options.hpp"
#include "registry.hpp"

namespace flinq::scenario_detail {

/// The keys of a `solver` section.
extern const Names kSolverKeys;

/// `options` with the section's keys applied (each validated on its own); `players` give the
/// dims of "trust_region_dims": "positions". `flat` allows the flat solver's own keys.
IlqOptions ReadSolverOptions(Reader& r, const Json* section, const std::string& path,
                             IlqOptions options, bool flat, const std::vector<PlayerSpec>& players);

/// IlqOptions::Validate for a game with `nx` states, its message recorded at `path`.
bool ValidateSolverOptions(Reader& r, const IlqOptions& options, const std::string& path, int nx);

}  // namespace flinq::scenario_detail
