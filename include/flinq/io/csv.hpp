// SPDX-License-Identifier: BSD-3-Clause
// The columns of the sweep directories' CSV files (docs/sweep_format.md) and the one CSV reader,
// shared by their writers (flinq::experiments) and the report (flinq::report), which must not
// depend on each other.
#pragma once

#include <cstddef>
#include <functional>
#include <map>
#include <string>
#include <vector>

namespace flinq::csv {

/// The columns of sweep.csv, in order.
const std::vector<std::string>& SweepColumns();

/// The states whose initial offsets monte_carlo.csv records, per player, in order.
inline constexpr const char* kPerturbedStates[] = {"px", "py", "theta", "v"};

/// The columns of monte_carlo.csv for a game of `players` players, in order.
std::vector<std::string> MonteCarloColumns(int players);

/// The columns joined by commas: the header line (without the newline).
std::string HeaderLine(const std::vector<std::string>& columns);

/// The fields between the commas of a line: "a,,b," has four fields, the last one empty.
std::vector<std::string> SplitFields(const std::string& line);

/// A data line of a CSV file; messages name its "file:line" and the column.
class Row {
 public:
  Row(std::string where, std::vector<std::string> fields,
      const std::map<std::string, std::size_t>& column);

  const std::string& where() const { return where_; }
  const std::vector<std::string>& fields() const { return fields_; }
  /// The field of a column the header has (InvalidArgument otherwise).
  const std::string& Field(const std::string& column) const;
  /// A finite number.
  double Number(const std::string& column) const;
  /// A finite number, or nothing (empty field: not finite).
  double NumberOrNan(const std::string& column) const;
  int Int(const std::string& column) const;
  /// "0" or "1".
  bool Flag(const std::string& column) const;
  const std::string& NonEmpty(const std::string& column) const;

 private:
  std::string where_;
  std::vector<std::string> fields_;
  const std::map<std::string, std::size_t>& column_;
};

/// A CSV file read whole: its header and its non-blank lines (a '\r' before the newline is
/// dropped).
struct Table {
  std::string path;
  std::vector<std::string> header;
  std::vector<std::string> lines;
  std::vector<int> line_numbers;  ///< of `lines`, 1-based, in the file
};

/// Throws InvalidArgument naming the file when it cannot be read or has no header line.
Table ReadTable(const std::string& path);

/// Calls `each` on every data line, once the header is found to name every `required` column
/// and the line to have as many fields as the header (InvalidArgument "file:line: ..." if not).
void ForEachRow(const Table& table, const std::vector<std::string>& required,
                const std::function<void(const Row&)>& each);

}  // namespace flinq::csv
