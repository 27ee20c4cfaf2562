// SPDX-License-Identifier: BSD-3-Clause
// Which entries of a matrix can be nonzero, as compressed column lists.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

#include "flinq/core/types.hpp"

namespace flinq {

/// The nonzero rows of each column of a rows × cols matrix (compressed columns). Storage is
/// sized at construction so that finding a pattern allocates nothing.
class ColumnPattern {
 public:
  ColumnPattern() = default;
  ColumnPattern(int rows, int cols)
      : rows_(rows),
        cols_(cols),
        mask_(static_cast<std::size_t>(rows) * cols, 0.0),
        allowed_(static_cast<std::size_t>(rows) * cols, 0),
        start_(cols + 1, 0),
        row_index_(static_cast<std::size_t>(rows) * cols, 0),
        flat_index_(static_cast<std::size_t>(rows) * cols, 0) {}

  /// Forgets every entry and every allowed block.
  void Clear() {
    std::fill(mask_.begin(), mask_.end(), 0.0);
    std::fill(allowed_.begin(), allowed_.end(), 0);
  }
  /// Lets the block (r0, c0, rows, cols) hold entries; entries outside the allowed blocks
  /// never enter the pattern.
  void Allow(int r0, int c0, int rows, int cols) {
    for (int c = c0; c < c0 + cols; ++c) {
      std::fill_n(allowed_.begin() + static_cast<std::ptrdiff_t>(c) * rows_ + r0, rows, 1);
    }
  }
  /// Adds the nonzero entries of m (rows_ × cols_). The whole matrix at once, which
  /// vectorizes; Compress drops what lies outside the allowed blocks.
  void AddNonzeros(const Matrix& m) {
    const double* entry = m.data();
    double* mask = mask_.data();
    for (std::size_t t = 0; t < mask_.size(); ++t) mask[t] += std::abs(entry[t]);
  }
  /// Compresses the allowed entries added since Clear into the column lists.
  void Compress() {
    int count = 0;
    for (int c = 0; c < cols_; ++c) {
      start_[c] = count;
      const std::ptrdiff_t column = static_cast<std::ptrdiff_t>(c) * rows_;
      for (int r = 0; r < rows_; ++r) {
        if (allowed_[column + r] && mask_[column + r] != 0.0) {
          flat_index_[count] = static_cast<int>(column) + r;
          row_index_[count++] = r;
        }
      }
    }
    start_[cols_] = count;
  }

  int cols() const { return cols_; }
  int nonzeros() const { return start_[cols_]; }
  /// Column c's nonzero rows are rows()[begin(c)] … rows()[end(c) − 1], in increasing order.
  int begin(int c) const { return start_[c]; }
  int end(int c) const { return start_[c + 1]; }
  const int* rows() const { return row_index_.data(); }
  /// m's (rows_ × cols_) entries in the pattern's order (column by column), for the kernels.
  /// One loop over their column-major indices: a loop per column cost a quarter more at the
  /// baseline intersection's 1–5 entries per column.
  void Gather(const Matrix& m, double* values) const {
    const double* entry = m.data();
    const int count = start_[cols_];
    for (int t = 0; t < count; ++t) values[t] = entry[flat_index_[t]];
  }

 private:
  int rows_{0}, cols_{0};
  // Column-major Σ over the stages of |entry|: nonzero (or NaN) where some entry is.
  std::vector<double> mask_;
  std::vector<char> allowed_;  // column-major: inside an allowed block
  std::vector<int> start_, row_index_;
  std::vector<int> flat_index_;  // row + rows_ · column of each entry, in the pattern's order
};

}  // namespace flinq
