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

/// Rows [i, i + kCount·width) of every column of C = alpha·D·M (or +=): column c's sum over
/// its pattern entries (r_t, m_t) of m_t·D(:, r_t) in kCount registers, each nonzero one
/// broadcast. Columns inside, so the row dispatch is paid once per row block, not per column.
/// Forced inline for the wide blocks (nx's 16 and 24 rows): inlined, alpha and accumulate of
/// each call site are constants (the outlined 16-row block cost the intersection 3 %).
template <class Packet, int kCount>
__attribute__((always_inline)) inline void SparseRowBlock(int i, const MutableBlock& C,
                                                          const ConstBlock& D,
                                                          const flinq::ColumnPattern& pattern,
                                                          const double* values, double alpha,
                                                          bool accumulate) {
  constexpr int kWidth = sizeof(Packet) / sizeof(double);
  // Locals, not members read through the references: the stores to C may alias those for
  // all the compiler knows.
  const int* rows = pattern.rows();
  const std::ptrdiff_t d_stride = D.stride;
  const double* column_base = D.data + i;
  for (int j = 0; j < C.cols; ++j) {
    Packet sum[kCount];
    for (int p = 0; p < kCount; ++p) sum[p] = Packet{};
    const int begin = pattern.begin(j), end = pattern.end(j);
    for (int t = begin; t < end; ++t) {
      const double* d = column_base + static_cast<std::ptrdiff_t>(rows[t]) * d_stride;
      const double scale = values[t];
      for (int p = 0; p < kCount; ++p) sum[p] += LoadPacket<Packet>(d + p * kWidth) * scale;
    }
    double* c = C.data + i + static_cast<std::ptrdiff_t>(j) * C.stride;
    for (int p = 0; p < kCount; ++p) {
      double* out = c + p * kWidth;
      StorePacket(out, accumulate ? LoadPacket<Packet>(out) + alpha * sum[p] : alpha * sum[p]);
    }
  }
}

/// SparseRowBlock left to the inliner: the narrow blocks are edges (a pedestrian's 4 rows).
template <class Packet, int kCount>
void NarrowSparseRowBlock(int i, const MutableBlock& C, const ConstBlock& D,
                          const flinq::ColumnPattern& pattern, const double* values, double alpha,
                          bool accumulate) {
  SparseRowBlock<Packet, kCount>(i, C, D, pattern, values, alpha, accumulate);
}

/// C = alpha·D·M, or C += alpha·D·M when `accumulate`, for dense D and an M whose nonzeros
/// are `pattern`'s, their values in `values` (ColumnPattern::Gather). C must not overlap D.
/// Inlined into each call site (constant alpha and accumulate).
__attribute__((always_inline)) inline void MultiplyBySparse(MutableBlock C, ConstBlock D,
                                                            const flinq::ColumnPattern& pattern,
                                                            const double* values, double alpha,
                                                            bool accumulate) {
  // 24 rows (the roundabout's nx) in one pass: each pattern entry's index, value and
  // broadcast then serve six packets instead of a 16-row and an 8-row pass (four and two).
  int i = 0;
  for (; i + 24 <= C.rows; i += 24) {
    SparseRowBlock<Double4, 6>(i, C, D, pattern, values, alpha, accumulate);
  }
  if (i + 16 <= C.rows) {
    SparseRowBlock<Double4, 4>(i, C, D, pattern, values, alpha, accumulate);
    i += 16;
  }
  if (i + 8 <= C.rows) {
    NarrowSparseRowBlock<Double4, 2>(i, C, D, pattern, values, alpha, accumulate);
    i += 8;
  }
  if (i + 4 <= C.rows) {
    NarrowSparseRowBlock<Double4, 1>(i, C, D, pattern, values, alpha, accumulate);
    i += 4;
  }
  if (i + 2 <= C.rows) {
    NarrowSparseRowBlock<Double2, 1>(i, C, D, pattern, values, alpha, accumulate);
    i += 2;
  }
  if (i < C.rows) {
    const int* rows = pattern.rows();
    for (int j = 0; j < C.cols; ++j) {
      double sum = 0.0;
      for (int t = pattern.begin(j); t < pattern.end(j); ++t)
        sum += D.data[i + static_cast<std::ptrdiff_t>(rows[t]) * D.stride] * values[t];
      double& out = C.data[i + static_cast<std::ptrdiff_t>(j) * C.stride];
      out = accumulate ? out + alpha * sum : alpha * sum;
    }
  }
}

/// C = Mᵀ·D for the columns [c0, c0 + C.rows) of an M whose nonzeros are `pattern`'s, their
/// values in `values`: C(q, j) = Σ over column c0 + q's entries (r, m) of m·D(r, j), summed
/// in the pattern's order. Four (then two) columns of C at a time accumulate in one register
/// from D(r, j …) gathered along row r: a dot product per entry of C paid a loop set-up
/// for its 2–3 terms (10 % of the flat intersection's LQ solve for W_i).
inline void MultiplyTransposedSparse(MutableBlock C, const flinq::ColumnPattern& pattern,
                                     const double* values, int c0, ConstBlock D) {
  const int* rows = pattern.rows();
  const std::ptrdiff_t ds = D.stride, cs = C.stride;
  for (int q = 0; q < C.rows; ++q) {
    const int begin = pattern.begin(c0 + q), end = pattern.end(c0 + q);
    double* c = C.data + q;
    int j = 0;
    for (; j + 4 <= C.cols; j += 4) {
      Double4 sum = {};
      for (int t = begin; t < end; ++t) {
        const double* d = D.data + rows[t] + j * ds;
        sum += Double4{d[0], d[ds], d[2 * ds], d[3 * ds]} * values[t];
      }
      for (int l = 0; l < 4; ++l) c[(j + l) * cs] = sum[l];
    }
    if (j + 2 <= C.cols) {
      Double2 sum = {};
      for (int t = begin; t < end; ++t) {
        const double* d = D.data + rows[t] + j * ds;
        sum += Double2{d[0], d[ds]} * values[t];
      }
      c[j * cs] = sum[0];
      c[(j + 1) * cs] = sum[1];
      j += 2;
    }
    for (; j < C.cols; ++j) {
      const double* d = D.data + j * ds;
      double sum = 0.0;
      for (int t = begin; t < end; ++t) sum += values[t] * d[rows[t]];
      c[j * cs] = sum;
    }
  }
}

}  // namespace flinq::detail
