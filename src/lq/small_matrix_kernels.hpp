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

/// Rows [i, i + kCount·size of Packet) of one column c of C, with b that column of B: kCount
/// registers accumulate the sum over k, sharing each broadcast b[k].
template <class Packet, int kCount>
void MultiplyRows(int i, double* c, const ConstBlock& A, const double* b, double alpha,
                  bool accumulate) {
  constexpr int kWidth = sizeof(Packet) / sizeof(double);
  Packet sum[kCount] = {};
  const double* a = A.data + i;
  for (int k = 0; k < A.cols; ++k, a += A.stride) {
    const double scale = b[k];
    for (int p = 0; p < kCount; ++p) sum[p] += LoadPacket<Packet>(a + p * kWidth) * scale;
  }
  for (int p = 0; p < kCount; ++p) {
    double* out = c + i + p * kWidth;
    StorePacket(out, accumulate ? LoadPacket<Packet>(out) + alpha * sum[p] : alpha * sum[p]);
  }
}

/// C = alpha·A·B, or C += alpha·A·B when `accumulate`. C must not overlap A or B.
inline void Multiply(MutableBlock C, ConstBlock A, ConstBlock B, double alpha, bool accumulate) {
  for (int j = 0; j < C.cols; ++j) {
    double* c = C.data + static_cast<std::ptrdiff_t>(j) * C.stride;
    const double* b = B.data + static_cast<std::ptrdiff_t>(j) * B.stride;
    int i = 0;
    for (; i + 16 <= C.rows; i += 16) MultiplyRows<Double4, 4>(i, c, A, b, alpha, accumulate);
    if (i + 8 <= C.rows) {
      MultiplyRows<Double4, 2>(i, c, A, b, alpha, accumulate);
      i += 8;
    }
    if (i + 4 <= C.rows) {
      MultiplyRows<Double4, 1>(i, c, A, b, alpha, accumulate);
      i += 4;
    }
    if (i + 2 <= C.rows) {
      MultiplyRows<Double2, 1>(i, c, A, b, alpha, accumulate);
      i += 2;
    }
    if (i < C.rows) {
      double sum = 0.0;
      const double* a = A.data + i;
      for (int k = 0; k < A.cols; ++k, a += A.stride) sum += *a * b[k];
      c[i] = accumulate ? c[i] + alpha * sum : alpha * sum;
    }
  }
}

/// C = Aᵀ (C must not overlap A).
inline void Transpose(MutableBlock C, ConstBlock A) {
  for (int j = 0; j < C.cols; ++j) {
    for (int i = 0; i < C.rows; ++i) {
      C.data[i + static_cast<std::ptrdiff_t>(j) * C.stride] =
          A.data[j + static_cast<std::ptrdiff_t>(i) * A.stride];
    }
  }
}

/// Z = ½(Q + Qᵀ) + Y + Yᵀ for square Q, Y: exactly symmetric whatever the rounding in Q, Y.
inline void SymmetricSum(Matrix& Z, const Matrix& Q, const Matrix& Y) {
  const int n = static_cast<int>(Z.rows());
  for (int c = 0; c < n; ++c) {
    for (int r = c; r < n; ++r) {
      const double value = 0.5 * (Q(r, c) + Q(c, r)) + Y(r, c) + Y(c, r);
      Z(r, c) = value;
      Z(c, r) = value;
    }
  }
}

/// In-place LU factorization with partial pivoting of the square `lu` (Doolittle, row
/// exchanges in `pivots`). Returns min |U_kk| (0 for a zero-size matrix: nothing to solve).
inline double FactorizeLu(Eigen::Ref<Matrix> lu, Eigen::Ref<Eigen::VectorXi> pivots) {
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
inline void SolveLuTransposed(const Matrix& lu, const Eigen::VectorXi& pivots,
                              Eigen::Ref<Matrix> xt) {
  const int n = static_cast<int>(lu.rows());
  for (int k = 0; k < n; ++k) {
    if (pivots(k) != k) xt.col(k).swap(xt.col(pivots(k)));
  }
  for (int k = 0; k < n; ++k) {
    for (int j = 0; j < k; ++j) xt.col(k) -= lu(k, j) * xt.col(j);
  }
  for (int k = n - 1; k >= 0; --k) {
    for (int j = k + 1; j < n; ++j) xt.col(k) -= lu(k, j) * xt.col(j);
    xt.col(k) /= lu(k, k);
  }
}

}  // namespace flinq::detail
