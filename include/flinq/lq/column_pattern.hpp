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
        start_(cols + 1, 0),
        row_index_(static_cast<std::size_t>(rows) * cols, 0) {}

  /// Forgets every entry.
  void Clear() { std::fill(mask_.begin(), mask_.end(), 0.0); }
  /// Adds the nonzero entries of m's block (r0, c0, rows, cols); m is rows_ × cols_.
  void AddNonzeros(const Matrix& m, int r0, int c0, int rows, int cols) {
    for (int c = c0; c < c0 + cols; ++c) {
      const double* column = m.data() + static_cast<std::ptrdiff_t>(c) * m.rows();
      double* mask = mask_.data() + static_cast<std::ptrdiff_t>(c) * rows_;
      for (int r = r0; r < r0 + rows; ++r) mask[r] += std::abs(column[r]);
    }
  }
  /// Compresses the entries added since Clear into the column lists.
  void Compress() {
    int count = 0;
    for (int c = 0; c < cols_; ++c) {
      start_[c] = count;
      const double* mask = mask_.data() + static_cast<std::ptrdiff_t>(c) * rows_;
      for (int r = 0; r < rows_; ++r) {
        if (mask[r] != 0.0) row_index_[count++] = r;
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
  /// m's entries in the pattern's order (column by column), for the kernels.
  void Gather(const Matrix& m, double* values) const {
    for (int c = 0; c < cols_; ++c) {
      const double* column = m.data() + static_cast<std::ptrdiff_t>(c) * m.rows();
      for (int t = start_[c]; t < start_[c + 1]; ++t) values[t] = column[row_index_[t]];
    }
  }

 private:
  int rows_{0}, cols_{0};
  // Column-major Σ over the stages of |entry|: nonzero (or NaN) where some entry is.
  std::vector<double> mask_;
  std::vector<int> start_, row_index_;
};

}  // namespace flinq
