// SPDX-License-Identifier: BSD-3-Clause
#include "flinq/solver/stationarity.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace flinq {
namespace {

// ½ gᵀ R⁻¹ g as ½ ‖L⁻¹g‖² with R = LLᵀ (R's lower triangle read); an R that is not positive
// definite falls back to its |diagonal|. `factor` holds m × m doubles, g is overwritten.
double HalfNewtonDecrement(const Matrix& R, double* g, int m, double* factor) {
  for (int j = 0; j < m; ++j) {
    double d = R(j, j);
    for (int p = 0; p < j; ++p) d -= factor[j + p * m] * factor[j + p * m];
    if (!(d > 0.0)) {
      const double floor = std::max(R.diagonal().cwiseAbs().maxCoeff(), 1.0) * 1e-12;
      double sum = 0.0;
      for (int q = 0; q < m; ++q) sum += g[q] * g[q] / std::max(std::abs(R(q, q)), floor);
      return 0.5 * sum;
    }
    const double pivot = std::sqrt(d);
    factor[j + j * m] = pivot;
    for (int i = j + 1; i < m; ++i) {
      double e = R(i, j);
      for (int p = 0; p < j; ++p) e -= factor[i + p * m] * factor[j + p * m];
      factor[i + j * m] = e / pivot;
    }
  }
  double sum = 0.0;
  for (int j = 0; j < m; ++j) {
    double y = g[j];
    for (int p = 0; p < j; ++p) y -= factor[j + p * m] * g[p];
    g[j] = y / factor[j + j * m];
    sum += g[j] * g[j];
  }
  return 0.5 * sum;
}

}  // namespace

StationarityEvaluator::StationarityEvaluator(const GameDims& dims)
    : dims_(dims),
      adjoint_(Lanes::Zero(kLanes, dims.nx())),
      next_adjoint_(Lanes::Zero(kLanes, dims.nx())),
      input_adjoint_(Lanes::Zero(kLanes, dims.nu())),
      weights_(Lanes::Zero(kLanes, dims.nu())) {
  int max_input = 0;
  for (int i = 0; i < dims.num_players(); ++i) max_input = std::max(max_input, dims.input_dim(i));
  g_ = Vector::Zero(max_input);
  factor_ = Vector::Zero(max_input * max_input);
}

void StationarityEvaluator::Evaluate(const LqGame& game, const std::vector<Matrix>& feedback,
                                     const VectorCRef& costs, VectorRef gradient_norms,
                                     VectorRef measures) {
  const int n = dims_.num_players();
  for (int first = 0; first < n; first += kLanes) {
    const int count = std::min(kLanes, n - first);
    double squared_norms[kLanes], newton[kLanes];
    EvaluateLanes(game, feedback, first, count, squared_norms, newton);
    for (int lane = 0; lane < count; ++lane) {
      const int i = first + lane;
      gradient_norms(i) = std::sqrt(squared_norms[lane]);
      measures(i) =
          newton[lane] / std::max(std::abs(costs(i)), std::numeric_limits<double>::epsilon());
    }
  }
}

void StationarityEvaluator::EvaluateLanes(const LqGame& game, const std::vector<Matrix>& feedback,
                                          int first, int count, double* squared_norms,
                                          double* newton) {
  using Lane = Eigen::Matrix<double, kLanes, 1>;
  const int n = dims_.num_players(), nu = dims_.nu();
  const JacobianSparsity& sparsity = game.sparsity;
  // Lanes beyond `count` carry zeros through the recursion and are never read.
  adjoint_.setZero();
  weights_.setZero();
  for (int lane = 0; lane < count; ++lane) {
    adjoint_.row(lane) = game.terminal[first + lane].l.transpose();
    squared_norms[lane] = newton[lane] = 0.0;
  }
  for (int k = game.horizon() - 1; k >= 0; --k) {
    const LqStage& stage = game.stages[k];
    const Matrix &A = stage.A, &B = stage.B, &P = feedback[k];
    // B_jᵀ λ_{k+1} for every j, over the rows B_j may be nonzero in.
    for (int j = 0; j < n; ++j) {
      const int r0 = sparsity.b_row_offset[j], r1 = r0 + sparsity.b_row_count[j];
      for (int c = dims_.input_offset(j); c < dims_.input_offset(j) + dims_.input_dim(j); ++c) {
        Lane sum = Lane::Zero();
        for (int r = r0; r < r1; ++r) sum += B(r, c) * adjoint_.col(r);
        input_adjoint_.col(c) = sum;
      }
    }
    // Per lane through raw column-major indices (lane + kLanes · column): Eigen's runtime-sized
    // 1-row blocks cost more than these few entries.
    const double* input_adjoint = input_adjoint_.data();
    double* weights = weights_.data();
    double* next = next_adjoint_.data();
    for (int lane = 0; lane < count; ++lane) {
      const int i = first + lane;
      const StageQuadratic& q = stage.costs[i];
      const int o = dims_.input_offset(i), m = dims_.input_dim(i);
      double squared = 0.0;
      for (int c = 0; c < m; ++c) {
        g_(c) = q.r[i](c) + input_adjoint[lane + kLanes * (o + c)];
        squared += g_(c) * g_(c);
      }
      squared_norms[lane] += squared;
      newton[lane] += HalfNewtonDecrement(q.R[i], g_.data(), m, factor_.data());
      // What multiplies P_jᵀ in λ_k: r_ij + B_jᵀλ_{k+1} for j ≠ i, and 0 for player i.
      for (int j = 0; j < n; ++j) {
        const int oj = dims_.input_offset(j), mj = dims_.input_dim(j);
        double* w = weights + lane + kLanes * oj;
        const double* b = input_adjoint + lane + kLanes * oj;
        if (j == i) {
          for (int c = 0; c < mj; ++c) w[kLanes * c] = 0.0;
        } else if (game.reads_input[i][j]) {
          for (int c = 0; c < mj; ++c) w[kLanes * c] = b[kLanes * c] + q.r[j](c);
        } else {
          for (int c = 0; c < mj; ++c) w[kLanes * c] = b[kLanes * c];
        }
      }
      for (int c = 0; c < q.l.size(); ++c) next[lane + kLanes * c] = q.l(c);
    }
    // λ_k = l_i + Aᵀλ_{k+1} − Σ_j P_jᵀ w_j, over A's diagonal blocks.
    int b0 = 0;
    for (const int size : sparsity.a_blocks) {
      for (int c = b0; c < b0 + size; ++c) {
        Lane sum = next_adjoint_.col(c);
        for (int r = b0; r < b0 + size; ++r) sum += A(r, c) * adjoint_.col(r);
        for (int j = 0; j < nu; ++j) sum -= P(j, c) * weights_.col(j);
        next_adjoint_.col(c) = sum;
      }
      b0 += size;
    }
    std::swap(adjoint_, next_adjoint_);
  }
}

}  // namespace flinq
