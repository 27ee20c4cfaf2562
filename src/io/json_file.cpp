// SPDX-License-Identifier: BSD-3-Clause
#include "flinq/io/json_file.hpp"

#include "flinq/core/check.hpp"
#include "flinq/io/text_file.hpp"

namespace flinq::io {

nlohmann::json ReadJsonFile(const std::string& path) {
  const std::string text = ReadTextFile(path);
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    FLINQ_THROW_UNLESS(false, path << ": not valid JSON: " << e.what());
  }
  return {};
}

}  // namespace flinq::io
