// SPDX-License-Identifier: BSD-3-Clause
#include "result_output.hpp"

#include <cerrno>
#include <cstring>
#include <iostream>

namespace flinq::cli {

bool ResultOutput::Open(const std::string& path) {
  path_ = path;
  if (path_.empty() || path_ == "-") return true;
  file_.open(path_);
  if (file_) return true;
  std::cerr << "error: cannot write the result file " << path_ << ": " << std::strerror(errno)
            << "\n";
  return false;
}

bool ResultOutput::Write(const std::string& json) {
  if (path_ == "-") {
    std::cout << json << std::flush;
    return true;
  }
  if (!file_.is_open()) return true;
  file_ << json;
  file_.close();
  if (!file_) {
    std::cerr << "error: writing the result file " << path_ << " failed\n";
    return false;
  }
  std::fprintf(summary(), "  wrote %s\n", path_.c_str());
  return true;
}

}  // namespace flinq::cli
