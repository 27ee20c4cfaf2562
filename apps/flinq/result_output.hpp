// SPDX-License-Identifier: BSD-3-Clause
// Where a command's result JSON goes (`-o FILE`, `-o -` for stdout, or nowhere), opened before
// the work so that a path that cannot be written fails at once, not after a long solve.
#pragma once

#include <cstdio>
#include <fstream>
#include <string>

namespace flinq::cli {

class ResultOutput {
 public:
  /// Opens `path` ("" for none, "-" for stdout); false, with the reason on stderr, if it
  /// cannot be written.
  bool Open(const std::string& path);
  /// The summary's stream: stderr when the result goes to stdout.
  std::FILE* summary() const { return path_ == "-" ? stderr : stdout; }
  /// Writes the result and says where on the summary; false, with the reason, on failure.
  bool Write(const std::string& json);

 private:
  std::string path_;
  std::ofstream file_;
};

}  // namespace flinq::cli
