// SPDX-License-Identifier: BSD-3-Clause
// Reading a whole JSON input file (sweep summaries, result files), with messages naming it.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

namespace flinq::io {

/// The file as JSON; InvalidArgument naming the file when it is missing, unreadable or not
/// JSON.
nlohmann::json ReadJsonFile(const std::string& path);

}  // namespace flinq::io
