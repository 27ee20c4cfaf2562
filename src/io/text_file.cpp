// SPDX-License-Identifier: BSD-3-Clause
#include "flinq/io/text_file.hpp"

#include <filesystem>
#include <fstream>
#include <sstream>

#include "flinq/core/check.hpp"

namespace flinq::io {

std::string ReadTextFile(const std::string& path) {
  std::error_code error;
  FLINQ_THROW_UNLESS(std::filesystem::is_regular_file(path, error),
                     path << ": no such file (expected in a sweep directory written by "
                             "`flinq sweep`, see docs/sweep_format.md)");
  std::ifstream file(path, std::ios::binary);
  FLINQ_THROW_UNLESS(file.good(), path << ": cannot read");
  std::ostringstream text;
  text << file.rdbuf();
  return text.str();
}

}  // namespace flinq::io
