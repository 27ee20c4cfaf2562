// SPDX-License-Identifier: BSD-3-Clause
#include "flinq/io/csv.hpp"

#include <cmath>
#include <cstdlib>
#include <limits>
#include <optional>
#include <sstream>
#include <utility>

#include "flinq/core/check.hpp"
#include "flinq/io/text_file.hpp"

namespace flinq::csv {
namespace {

std::optional<double> ParseDouble(const std::string& text) {
  if (text.empty()) return std::nullopt;
  char* end = nullptr;
  const double value = std::strtod(text.c_str(), &end);
  if (end != text.c_str() + text.size()) return std::nullopt;
  return value;
}

std::optional<int> ParseInt(const std::string& text) {
  if (text.empty()) return std::nullopt;
  char* end = nullptr;
  const long value = std::strtol(text.c_str(), &end, 10);
  if (end != text.c_str() + text.size() || value < std::numeric_limits<int>::min() ||
      value > std::numeric_limits<int>::max()) {
    return std::nullopt;
  }
  return static_cast<int>(value);
}

}  // namespace

const std::vector<std::string>& SweepColumns() {
  static const std::vector<std::string> columns = {
      "game",   "solver",     "index",        "eta0", "epsilon",
      "status", "iterations", "solve_time_s", "q",    "success"};
  return columns;
}

std::vector<std::string> MonteCarloColumns(int players) {
  std::vector<std::string> columns = {"game", "solver", "index"};
  for (int i = 0; i < players; ++i) {
    for (const char* state : kPerturbedStates) {
      columns.push_back("d" + std::string(state) + "_" + std::to_string(i));
    }
  }
  for (const char* column : {"status", "iterations", "solve_time_s"}) columns.emplace_back(column);
  for (int i = 0; i < players; ++i) columns.push_back("cost_" + std::to_string(i));
  columns.emplace_back("min_distance_m");
  columns.emplace_back("success");
  return columns;
}

std::string HeaderLine(const std::vector<std::string>& columns) {
  std::string line;
  for (std::size_t c = 0; c < columns.size(); ++c) line += (c ? "," : "") + columns[c];
  return line;
}

std::vector<std::string> SplitFields(const std::string& line) {
  std::vector<std::string> fields(1);
  for (char c : line) {
    if (c == ',') {
      fields.emplace_back();
    } else {
      fields.back() += c;
    }
  }
  return fields;
}

Row::Row(std::string where, std::vector<std::string> fields,
         const std::map<std::string, std::size_t>& column)
    : where_(std::move(where)), fields_(std::move(fields)), column_(column) {}

const std::string& Row::Field(const std::string& column) const {
  const auto it = column_.find(column);
  FLINQ_THROW_UNLESS(it != column_.end(), where_ << ": no column \"" << column << "\"");
  return fields_[it->second];
}

double Row::Number(const std::string& column) const {
  const std::optional<double> value = ParseDouble(Field(column));
  FLINQ_THROW_UNLESS(value && std::isfinite(*value), where_ << ": " << column
                                                            << ": expected a number, got \""
                                                            << Field(column) << "\"");
  return *value;
}

double Row::NumberOrNan(const std::string& column) const {
  if (Field(column).empty()) return std::numeric_limits<double>::quiet_NaN();
  const std::optional<double> value = ParseDouble(Field(column));
  FLINQ_THROW_UNLESS(value, where_ << ": " << column << ": expected a number or nothing, got \""
                                   << Field(column) << "\"");
  return *value;
}

int Row::Int(const std::string& column) const {
  const std::optional<int> value = ParseInt(Field(column));
  FLINQ_THROW_UNLESS(
      value, where_ << ": " << column << ": expected an integer, got \"" << Field(column) << "\"");
  return *value;
}

bool Row::Flag(const std::string& column) const {
  const std::string& value = Field(column);
  FLINQ_THROW_UNLESS(value == "0" || value == "1",
                     where_ << ": " << column << ": expected 0 or 1, got \"" << value << "\"");
  return value == "1";
}

const std::string& Row::NonEmpty(const std::string& column) const {
  FLINQ_THROW_UNLESS(!Field(column).empty(), where_ << ": " << column << ": empty");
  return Field(column);
}

Table ReadTable(const std::string& path) {
  std::istringstream file(io::ReadTextFile(path));
  Table table;
  table.path = path;
  std::string line;
  FLINQ_THROW_UNLESS(std::getline(file, line), path << ": empty file (expected a header line)");
  if (!line.empty() && line.back() == '\r') line.pop_back();
  table.header = SplitFields(line);
  for (int number = 2; std::getline(file, line); ++number) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    table.lines.push_back(line);
    table.line_numbers.push_back(number);
  }
  return table;
}

void ForEachRow(const Table& table, const std::vector<std::string>& required,
                const std::function<void(const Row&)>& each) {
  std::map<std::string, std::size_t> column;
  for (std::size_t c = 0; c < table.header.size(); ++c) column[table.header[c]] = c;
  for (const std::string& key : required) {
    FLINQ_THROW_UNLESS(column.count(key),
                       table.path << ":1: header has no column \"" << key << "\"");
  }
  for (std::size_t n = 0; n < table.lines.size(); ++n) {
    std::vector<std::string> fields = SplitFields(table.lines[n]);
    const std::string where = table.path + ":" + std::to_string(table.line_numbers[n]);
    FLINQ_THROW_UNLESS(
        fields.size() == table.header.size(),
        where << ": expected " << table.header.size() << " fields, got " << fields.size());
    each(Row(where, std::move(fields), column));
  }
}

}  // namespace flinq::csv
