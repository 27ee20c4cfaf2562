// SPDX-License-Identifier: BSD-3-Clause
// Reads a sweep.csv or monte_carlo.csv by column name, apart from the library's reader, so
// that a summary's statistics can be recomputed from the rows it claims to summarize.
#pragma once

#include <algorithm>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace flinq::testing {

/// The successful runs' solve times of one solver, in file order.
inline std::vector<double> CsvSuccessTimes(const std::string& path, const std::string& solver) {
  std::ifstream file(path);
  std::vector<std::string> header;
  std::vector<double> times;
  for (std::string line; std::getline(file, line);) {
    std::vector<std::string> fields;
    std::stringstream stream(line);
    for (std::string f; std::getline(stream, f, ',');) fields.push_back(f);
    if (header.empty()) {
      header = fields;
      continue;
    }
    const auto field = [&](const std::string& column) {
      return fields.at(std::find(header.begin(), header.end(), column) - header.begin());
    };
    if (field("solver") == solver && field("success") == "1") {
      times.push_back(std::stod(field("solve_time_s")));
    }
  }
  return times;
}

}  // namespace flinq::testing
