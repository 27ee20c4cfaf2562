// SPDX-License-Identifier: BSD-3-Clause
// The zero pattern inside the blocks of A and B, and the products that skip its zeros.
//
// The flat game's A is a set of integrator chains (12 of a car's 36 entries nonzero) and its
// B has 2–3 nonzeros per column; the baseline's A blocks have structural zeros too (a car's
// position columns are unit vectors). JacobianSparsity declares the blocks; the entries
// inside them are found from the data, as the union over the game's stages of the entries
// that are not exactly zero. That is exact for any game (an entry zero at every stage adds
// nothing to any product), so no model has to declare it and no declaration can be wrong.
#pragma once

#include <cstddef>

#include "flinq/lq/column_pattern.hpp"
#include "small_matrix_kernels.hpp"

namespace flinq::detail {

/// Rows [i, i + kCount·width) of C's column c = Σ_t m_t·D(:, r_t), the sum over column c's
/// pattern entries (r_t, m_t): kCount registers accumulate, each nonzero is one broadcast.
template <class Packet, int kCount>
void SparseColumnRows(int i, double* c, const ConstBlock& D, const int* rows, const double* m,
                      int count, double alpha, bool accumulate) {
  constexpr int kWidth = sizeof(Packet) / sizeof(double);
  Packet sum[kCount] = {};
  for (int t = 0; t < count; ++t) {
    const double* d = D.data + i + static_cast<std::ptrdiff_t>(rows[t]) * D.stride;
    const double scale = m[t];
    for (int p = 0; p < kCount; ++p) sum[p] += LoadPacket<Packet>(d + p * kWidth) * scale;
  }
  for (int p = 0; p < kCount; ++p) {
    double* out = c + i + p * kWidth;
    StorePacket(out, accumulate ? LoadPacket<Packet>(out) + alpha * sum[p] : alpha * sum[p]);
  }
}

/// C = alpha·D·M, or C += alpha·D·M when `accumulate`, for dense D and an M whose nonzeros
/// are `pattern`'s, their values in `values` (ColumnPattern::Gather). C must not overlap D.
inline void MultiplyBySparse(MutableBlock C, ConstBlock D, const flinq::ColumnPattern& pattern,
                             const double* values, double alpha, bool accumulate) {
  for (int j = 0; j < C.cols; ++j) {
    double* c = C.data + static_cast<std::ptrdiff_t>(j) * C.stride;
    const int* rows = pattern.rows() + pattern.begin(j);
    const double* m = values + pattern.begin(j);
    const int count = pattern.end(j) - pattern.begin(j);
    int i = 0;
    for (; i + 16 <= C.rows; i += 16) {
      SparseColumnRows<Double4, 4>(i, c, D, rows, m, count, alpha, accumulate);
    }
    if (i + 8 <= C.rows) {
      SparseColumnRows<Double4, 2>(i, c, D, rows, m, count, alpha, accumulate);
      i += 8;
    }
    if (i + 4 <= C.rows) {
      SparseColumnRows<Double4, 1>(i, c, D, rows, m, count, alpha, accumulate);
      i += 4;
    }
    if (i + 2 <= C.rows) {
      SparseColumnRows<Double2, 1>(i, c, D, rows, m, count, alpha, accumulate);
      i += 2;
    }
    if (i < C.rows) {
      double sum = 0.0;
      for (int t = 0; t < count; ++t)
        sum += D.data[i + static_cast<std::ptrdiff_t>(rows[t]) * D.stride] * m[t];
      c[i] = accumulate ? c[i] + alpha * sum : alpha * sum;
    }
  }
}

/// C = Mᵀ·D for the columns [c0, c0 + C.rows) of an M whose nonzeros are `pattern`'s, their
/// values in `values`: C(q, j) = Σ over column c0 + q's entries (r, m) of m·D(r, j).
inline void MultiplyTransposedSparse(MutableBlock C, const flinq::ColumnPattern& pattern,
                                     const double* values, int c0, ConstBlock D) {
  const int* rows = pattern.rows();
  for (int j = 0; j < C.cols; ++j) {
    const double* d = D.data + static_cast<std::ptrdiff_t>(j) * D.stride;
    double* c = C.data + static_cast<std::ptrdiff_t>(j) * C.stride;
    for (int q = 0; q < C.rows; ++q) {
      double sum = 0.0;
      for (int t = pattern.begin(c0 + q); t < pattern.end(c0 + q); ++t)
        sum += values[t] * d[rows[t]];
      c[q] = sum;
    }
  }
}

}  // namespace flinq::detail
