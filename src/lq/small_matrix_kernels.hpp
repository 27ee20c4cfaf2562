// SPDX-License-Identifier: BSD-3-Clause
// Products and an LU solve for the small column-major blocks of one Riccati stage.
//
// Eigen's general product packs its operands for cache blocking, which costs more than the
// arithmetic at these sizes (a few to a few dozen rows), and its transposed-operand products
// do not vectorize. Every product the solver needs is therefore written as C ±= A·B of plain
// column-major blocks, whose innermost loop runs down a column and vectorizes.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <type_traits>

#include "flinq/core/types.hpp"

namespace flinq::detail {

/// A column-major block's storage: its first entry and the distance between its columns.
struct ConstBlock {
  const double* data;
  int rows, cols, stride;
};
struct MutableBlock {
  double* data;
  int rows, cols, stride;
};

template <class Expr>
ConstBlock View(const Expr& e) {
  static_assert(!Expr::IsRowMajor, "kernels take column-major blocks");
  return {e.data(), static_cast<int>(e.rows()), static_cast<int>(e.cols()),
          static_cast<int>(e.outerStride())};
}
template <class Expr>
MutableBlock MutableView(Expr&& e) {
  static_assert(!std::decay_t<Expr>::IsRowMajor, "kernels take column-major blocks");
  return {e.data(), static_cast<int>(e.rows()), static_cast<int>(e.cols()),
          static_cast<int>(e.outerStride())};
}

/// Four and two doubles in one vector register (GCC/Clang vector extension).
typedef double Double4 __attribute__((vector_size(32)));
typedef double Double2 __attribute__((vector_size(16)));

template <class Packet>
Packet LoadPacket(const double* p) {
  Packet v;
  __builtin_memcpy(&v, p, sizeof v);
  return v;
}
template <class Packet>
void StorePacket(double* p, Packet v) {
  __builtin_memcpy(p, &v, sizeof v);
}

/// Rows [i, i + kCount·size of Packet) of kCols adjacent columns of C (c, with C's column
/// stride), b the first of those columns of B: kCount·kCols registers accumulate the sum over
/// k, each load of A shared by the kCols columns and each broadcast b[k] by the kCount packets.
/// Inlined into its caller's column loop so that the accumulators stay in registers (a call
/// per column pair cost as much as its arithmetic, docs/PERFORMANCE.md).
template <class Packet, int kCount, int kCols>
__attribute__((always_inline)) inline void MultiplyRows(int i, double* c, int c_stride,
                                                        const ConstBlock& A, const double* b,
                                                        int b_stride, double alpha,
                                                        bool accumulate) {
  constexpr int kWidth = sizeof(Packet) / sizeof(double);
  Packet sum[kCols][kCount];
  for (int q = 0; q < kCols; ++q) {
    for (int p = 0; p < kCount; ++p) sum[q][p] = Packet{};
  }
  const double* a = A.data + i;
  for (int k = 0; k < A.cols; ++k, a += A.stride) {
    Packet column[kCount];
    for (int p = 0; p < kCount; ++p) column[p] = LoadPacket<Packet>(a + p * kWidth);
    for (int q = 0; q < kCols; ++q) {
      const double scale = b[k + q * b_stride];
      for (int p = 0; p < kCount; ++p) sum[q][p] += column[p] * scale;
    }
  }
  for (int q = 0; q < kCols; ++q) {
    for (int p = 0; p < kCount; ++p) {
      double* out = c + i + p * kWidth + static_cast<std::ptrdiff_t>(q) * c_stride;
      StorePacket(out,
                  accumulate ? LoadPacket<Packet>(out) + alpha * sum[q][p] : alpha * sum[q][p]);
    }
  }
}

/// Rows [i, i + kCount·size of Packet) of every column of C = alpha·A·B (or +=), two columns
/// per pass. Forced inline for the wide blocks (nx's 16 and 24 rows), as Multiply is, so that
/// each call site's alpha and accumulate are constants; NarrowMultiplyRowBlock for the edges.
template <class Packet, int kCount>
__attribute__((always_inline)) inline void MultiplyRowBlock(int i, const MutableBlock& C,
                                                            const ConstBlock& A,
                                                            const ConstBlock& B, double alpha,
                                                            bool accumulate) {
  int j = 0;
  for (; j + 2 <= C.cols; j += 2) {
    MultiplyRows<Packet, kCount, 2>(i, C.data + static_cast<std::ptrdiff_t>(j) * C.stride,
                                    C.stride, A, B.data + static_cast<std::ptrdiff_t>(j) * B.stride,
                                    B.stride, alpha, accumulate);
  }
  if (j < C.cols) {
    MultiplyRows<Packet, kCount, 1>(i, C.data + static_cast<std::ptrdiff_t>(j) * C.stride,
                                    C.stride, A, B.data + static_cast<std::ptrdiff_t>(j) * B.stride,
                                    B.stride, alpha, accumulate);
  }
}

template <class Packet, int kCount>
void NarrowMultiplyRowBlock(int i, const MutableBlock& C, const ConstBlock& A, const ConstBlock& B,
                            double alpha, bool accumulate) {
  MultiplyRowBlock<Packet, kCount>(i, C, A, B, alpha, accumulate);
}

/// C = A, or C += A when `accumulate`, column by column in packets: Eigen's assignment of
/// dynamic-size blocks costs more in set-up than copying these 2-row to 16-row blocks, and a
/// scalar loop per column cost ≈ 4 instructions per entry. C must not overlap A.
inline void CopyBlock(MutableBlock C, ConstBlock A, bool accumulate) {
  for (int j = 0; j < C.cols; ++j) {
    double* c = C.data + static_cast<std::ptrdiff_t>(j) * C.stride;
    const double* a = A.data + static_cast<std::ptrdiff_t>(j) * A.stride;
    int i = 0;
    for (; i + 4 <= C.rows; i += 4) {
      const Double4 v = LoadPacket<Double4>(a + i);
      StorePacket(c + i, accumulate ? LoadPacket<Double4>(c + i) + v : v);
    }
    if (i + 2 <= C.rows) {
      const Double2 v = LoadPacket<Double2>(a + i);
      StorePacket(c + i, accumulate ? LoadPacket<Double2>(c + i) + v : v);
      i += 2;
    }
    if (i < C.rows) c[i] = accumulate ? c[i] + a[i] : a[i];
  }
}

/// C = alpha·A·B, or C += alpha·A·B when `accumulate`. C must not overlap A or B. Row blocks
/// of 24, 16, 8, 4, 2 outside, columns inside: the dispatch is paid once per row block.
__attribute__((always_inline)) inline void Multiply(MutableBlock C, ConstBlock A, ConstBlock B,
                                                    double alpha, bool accumulate) {
  // 24 rows (the roundabout's nx) in one pass: each broadcast of B serves six packets
  // instead of a 16-row and an 8-row pass.
  int i = 0;
  for (; i + 24 <= C.rows; i += 24) MultiplyRowBlock<Double4, 6>(i, C, A, B, alpha, accumulate);
  if (i + 16 <= C.rows) {
    MultiplyRowBlock<Double4, 4>(i, C, A, B, alpha, accumulate);
    i += 16;
  }
  if (i + 8 <= C.rows) {
    NarrowMultiplyRowBlock<Double4, 2>(i, C, A, B, alpha, accumulate);
    i += 8;
  }
  if (i + 4 <= C.rows) {
    NarrowMultiplyRowBlock<Double4, 1>(i, C, A, B, alpha, accumulate);
    i += 4;
  }
  if (i + 2 <= C.rows) {
    NarrowMultiplyRowBlock<Double2, 1>(i, C, A, B, alpha, accumulate);
    i += 2;
  }
  for (; i < C.rows; ++i) {
    for (int j = 0; j < C.cols; ++j) {
      double sum = 0.0;
      const double* a = A.data + i;
      const double* b = B.data + static_cast<std::ptrdiff_t>(j) * B.stride;
      for (int k = 0; k < A.cols; ++k, a += A.stride) sum += *a * b[k];
      double& out = C.data[i + static_cast<std::ptrdiff_t>(j) * C.stride];
      out = accumulate ? out + alpha * sum : alpha * sum;
    }
  }
}

/// Whether all n entries from p are finite (x·0 is NaN exactly when x is not), and whether
/// all are zero (Σ|x| is 0 exactly then, NaN counting as nonzero). Four packets accumulate
/// independently: a single running sum is a serial chain the compiler may not reorder.
inline bool AllFinite(const double* p, std::ptrdiff_t n) {
  Double4 nan_if_not_finite[4] = {};
  std::ptrdiff_t t = 0;
  for (; t + 16 <= n; t += 16) {
    for (int q = 0; q < 4; ++q) nan_if_not_finite[q] += LoadPacket<Double4>(p + t + 4 * q) * 0.0;
  }
  double rest = 0.0;
  for (; t < n; ++t) rest += p[t] * 0.0;
  const Double4 all = (nan_if_not_finite[0] + nan_if_not_finite[1]) +
                      (nan_if_not_finite[2] + nan_if_not_finite[3]);
  return rest == 0.0 && all[0] == 0.0 && all[1] == 0.0 && all[2] == 0.0 && all[3] == 0.0;
}
inline bool AllZero(const double* p, std::ptrdiff_t n) {
  double sum = 0.0;
  for (std::ptrdiff_t t = 0; t < n; ++t) sum += std::abs(p[t]);
  return sum == 0.0;
}

/// Transposes the 4 × 4 tile held as its four columns a, b, c, d in place.
inline void TransposeTile(Double4& a, Double4& b, Double4& c, Double4& d) {
#ifdef __clang__
#define FLINQ_SHUFFLE(x, y, i0, i1, i2, i3) __builtin_shufflevector(x, y, i0, i1, i2, i3)
#else
  typedef long long Index4 __attribute__((vector_size(32)));
#define FLINQ_SHUFFLE(x, y, i0, i1, i2, i3) __builtin_shuffle(x, y, Index4{i0, i1, i2, i3})
#endif
  const Double4 t0 = FLINQ_SHUFFLE(a, b, 0, 4, 2, 6), t1 = FLINQ_SHUFFLE(a, b, 1, 5, 3, 7);
  const Double4 t2 = FLINQ_SHUFFLE(c, d, 0, 4, 2, 6), t3 = FLINQ_SHUFFLE(c, d, 1, 5, 3, 7);
  a = FLINQ_SHUFFLE(t0, t2, 0, 1, 4, 5);
  b = FLINQ_SHUFFLE(t1, t3, 0, 1, 4, 5);
  c = FLINQ_SHUFFLE(t0, t2, 2, 3, 6, 7);
  d = FLINQ_SHUFFLE(t1, t3, 2, 3, 6, 7);
#undef FLINQ_SHUFFLE
}

/// The 4 × 4 tile at p (column stride `stride`) as four column registers, and back.
struct Tile {
  Double4 col[4];
  static Tile Load(const double* p, int stride) {
    Tile t;
    for (int c = 0; c < 4; ++c)
      t.col[c] = LoadPacket<Double4>(p + static_cast<std::ptrdiff_t>(c) * stride);
    return t;
  }
  static Tile LoadTransposed(const double* p, int stride) {
    Tile t = Load(p, stride);
    TransposeTile(t.col[0], t.col[1], t.col[2], t.col[3]);
    return t;
  }
  void Store(double* p, int stride) const {
    for (int c = 0; c < 4; ++c) StorePacket(p + static_cast<std::ptrdiff_t>(c) * stride, col[c]);
  }
  void StoreTransposed(double* p, int stride) const {
    Tile t = *this;
    TransposeTile(t.col[0], t.col[1], t.col[2], t.col[3]);
    t.Store(p, stride);
  }
};

/// C = Aᵀ (C must not overlap A): 4 × 4 tiles in registers, the ragged edges entry by entry.
inline void Transpose(MutableBlock C, ConstBlock A) {
  const auto at = [](const auto& m, int r, int c) -> auto& {
    return m.data[r + static_cast<std::ptrdiff_t>(c) * m.stride];
  };
  const int rows4 = C.rows / 4 * 4, cols4 = C.cols / 4 * 4;
  for (int j = 0; j < cols4; j += 4) {
    for (int i = 0; i < rows4; i += 4)
      Tile::Load(&at(A, j, i), A.stride).StoreTransposed(&at(C, i, j), C.stride);
  }
  for (int j = 0; rows4 < C.rows && j < cols4; ++j) {
    for (int i = rows4; i < C.rows; ++i) at(C, i, j) = at(A, j, i);
  }
  for (int j = cols4; j < C.cols; ++j) {
    for (int i = 0; i < C.rows; ++i) at(C, i, j) = at(A, j, i);
  }
}

/// Z = ½(Q + Qᵀ) + (Y + Yᵀ) for square Q, Y: exactly symmetric whatever the rounding in Q, Y
/// (each entry and its mirror are the same sums in swapped order, and + commutes exactly).
/// Returns whether every entry of Z is finite.
inline bool SymmetricSum(Matrix& Z, const Matrix& Q, const Matrix& Y) {
  const int n = static_cast<int>(Z.rows()), n4 = n / 4 * 4;
  const auto entry = [&](int r, int c) { return 0.5 * (Q(r, c) + Q(c, r)) + (Y(r, c) + Y(c, r)); };
  Double4 nan_if_not_finite = {};  // x·0 is NaN exactly when x is infinite or NaN
  for (int J = 0; J < n4; J += 4) {
    for (int I = J; I < n4; I += 4) {
      const Tile q = Tile::Load(&Q(I, J), n), qt = Tile::LoadTransposed(&Q(J, I), n);
      const Tile y = Tile::Load(&Y(I, J), n), yt = Tile::LoadTransposed(&Y(J, I), n);
      Tile z;
      for (int c = 0; c < 4; ++c) {
        z.col[c] = 0.5 * (q.col[c] + qt.col[c]) + (y.col[c] + yt.col[c]);
        nan_if_not_finite += z.col[c] * 0.0;
      }
      z.Store(&Z(I, J), n);
      z.StoreTransposed(&Z(J, I), n);
    }
  }
  double rest = 0.0;
  for (int r = n4; r < n; ++r) {
    for (int c = 0; c <= r; ++c) {
      const double value = entry(r, c);
      Z(r, c) = value;
      Z(c, r) = value;
      rest += value * 0.0;
    }
  }
  return rest == 0.0 && nan_if_not_finite[0] == 0.0 && nan_if_not_finite[1] == 0.0 &&
         nan_if_not_finite[2] == 0.0 && nan_if_not_finite[3] == 0.0;
}

/// In-place LU factorization with partial pivoting of the square `lu` (Doolittle, row
/// exchanges in `pivots`). Returns min |U_kk| (0 for a zero-size matrix: nothing to solve).
/// A template so that fixed-size matrices (fixed_size_lq_solve.hpp) get unrolled loops.
template <class Mat, class Pivots>
double FactorizeLu(Mat& lu, Pivots& pivots) {
  const int n = static_cast<int>(lu.rows());
  double min_pivot = n > 0 ? std::numeric_limits<double>::infinity() : 0.0;
  for (int k = 0; k < n; ++k) {
    int best = k;
    for (int r = k + 1; r < n; ++r) {
      if (std::abs(lu(r, k)) > std::abs(lu(best, k))) best = r;
    }
    pivots(k) = best;
    if (best != k) lu.row(k).swap(lu.row(best));
    const double pivot = lu(k, k);
    min_pivot = std::min(min_pivot, std::abs(pivot));
    if (pivot == 0.0) continue;
    for (int r = k + 1; r < n; ++r) lu(r, k) /= pivot;
    for (int c = k + 1; c < n; ++c) {
      const double factor = lu(k, c);
      for (int r = k + 1; r < n; ++r) lu(r, c) -= lu(r, k) * factor;
    }
  }
  return min_pivot;
}

/// Overwrites `xt` with Xᵀ where S·X = Xᵀ's initial value transposed, given FactorizeLu's
/// factors of S with nonzero pivots. Working on Xᵀ makes every update a column operation
/// (Vᵀ Lᵀ = (ΠY)ᵀ forward, then Xᵀ Uᵀ = Vᵀ backward).
template <class Mat, class Pivots, class Xt>
void SolveLuTransposed(const Mat& lu, const Pivots& pivots, Xt& xt) {
  const int n = static_cast<int>(lu.rows()), rows = static_cast<int>(xt.rows());
  const auto col = [&](int k) {
    return xt.data() + static_cast<std::ptrdiff_t>(k) * xt.outerStride();
  };
  for (int k = 0; k < n; ++k) {
    if (pivots(k) != k) std::swap_ranges(col(k), col(k) + rows, col(pivots(k)));
  }
  for (int k = 0; k < n; ++k) {
    double* x = col(k);
    for (int j = 0; j < k; ++j) {
      const double factor = lu(k, j), *y = col(j);
      for (int r = 0; r < rows; ++r) x[r] -= factor * y[r];
    }
  }
  for (int k = n - 1; k >= 0; --k) {
    double* x = col(k);
    for (int j = k + 1; j < n; ++j) {
      const double factor = lu(k, j), *y = col(j);
      for (int r = 0; r < rows; ++r) x[r] -= factor * y[r];
    }
    const double pivot = lu(k, k);
    for (int r = 0; r < rows; ++r) x[r] /= pivot;
  }
}

/// SolveLuTransposed for an NU × NU S: four rows of all NU columns of Xᵀ stay in registers
/// through both substitutions (the column-by-column version reloads each column for every
/// factor). Each row gets the same operations in the same order, so the results are the same.
template <int NU>
void SolveLuTransposedFixed(const double* lu_data, const int* pivots, Matrix& xt) {
  double lu[NU * NU];  // a local copy: the compiler then knows that stores to xt leave it alone
  std::copy(lu_data, lu_data + NU * NU, lu);
  const auto factor = [&](int r, int c) { return lu[r + c * NU]; };
  const int rows = static_cast<int>(xt.rows());
  const std::ptrdiff_t stride = xt.outerStride();
  double* data = xt.data();
  for (int k = 0; k < NU; ++k) {
    if (pivots[k] != k)
      std::swap_ranges(data + k * stride, data + (k + 1) * stride, data + pivots[k] * stride);
  }
  const auto solve = [&](auto* x) {  // x[k]: rows of column k, a Double4 or a double
    for (int k = 0; k < NU; ++k) {
      for (int j = 0; j < k; ++j) x[k] -= factor(k, j) * x[j];
    }
    for (int k = NU - 1; k >= 0; --k) {
      for (int j = k + 1; j < NU; ++j) x[k] -= factor(k, j) * x[j];
      x[k] /= factor(k, k);
    }
  };
  int r = 0;
  for (; r + 4 <= rows; r += 4) {
    Double4 x[NU];
    for (int k = 0; k < NU; ++k) x[k] = LoadPacket<Double4>(data + r + k * stride);
    solve(x);
    for (int k = 0; k < NU; ++k) StorePacket(data + r + k * stride, x[k]);
  }
  for (; r < rows; ++r) {
    double x[NU];
    for (int k = 0; k < NU; ++k) x[k] = data[r + k * stride];
    solve(x);
    for (int k = 0; k < NU; ++k) data[r + k * stride] = x[k];
  }
}

}  // namespace flinq::detail
