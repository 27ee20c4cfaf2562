// SPDX-License-Identifier: BSD-3-Clause
#include "flinq/solver/stationarity.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace flinq {

StationarityEvaluator::StationarityEvaluator(const GameDims& dims)
    : dims_(dims),
      adjoint_(Vector::Zero(dims.nx())),
      next_adjoint_(Vector::Zero(dims.nx())),
      input_adjoint_(Vector::Zero(dims.nu())),
      g_(Vector::Zero(dims.nu())),
      solved_(Vector::Zero(dims.nu())) {
  for (int i = 0; i < dims.num_players(); ++i) {
    R_.push_back(Matrix::Zero(dims.input_dim(i), dims.input_dim(i)));
    llt_.emplace_back(dims.input_dim(i));
  }
}

void StationarityEvaluator::Evaluate(const LqGame& game, const std::vector<Matrix>& feedback,
                                     const VectorCRef& costs, VectorRef gradient_norms,
                                     VectorRef measures) {
  const int n = dims_.num_players();
  for (int i = 0; i < n; ++i) {
    const int o = dims_.input_offset(i), m = dims_.input_dim(i);
    double squared_norm = 0.0, newton = 0.0;
    adjoint_ = game.terminal[i].l;
    for (int k = game.horizon() - 1; k >= 0; --k) {
      const LqStage& stage = game.stages[k];
      const StageQuadratic& q = stage.costs[i];
      input_adjoint_.noalias() = stage.B.transpose() * adjoint_;  // B_jᵀ λ_{k+1} for every j
      auto g = g_.head(m);
      g = q.r[i] + input_adjoint_.segment(o, m);
      squared_norm += g.squaredNorm();
      // ½ gᵀ R_ii⁻¹ g; an R_ii that is not positive definite falls back to its |diagonal|.
      R_[i] = q.R[i];
      llt_[i].compute(R_[i]);
      if (llt_[i].info() == Eigen::Success) {
        auto solved = solved_.head(m);
        solved = g;
        llt_[i].solveInPlace(solved);
        newton += 0.5 * g.dot(solved);
      } else {
        const double floor = std::max(R_[i].diagonal().cwiseAbs().maxCoeff(), 1.0) * 1e-12;
        newton += 0.5 * (g.array().square() / R_[i].diagonal().cwiseAbs().array().max(floor)).sum();
      }
      next_adjoint_ = q.l;
      next_adjoint_.noalias() += stage.A.transpose() * adjoint_;
      for (int j = 0; j < n; ++j) {
        if (j == i) continue;
        const int oj = dims_.input_offset(j), mj = dims_.input_dim(j);
        auto w = g_.segment(oj, mj);  // g_i is summed up: g_ is free scratch now
        w = input_adjoint_.segment(oj, mj);
        if (game.reads_input[i][j]) w += q.r[j];
        next_adjoint_.noalias() -= feedback[k].middleRows(oj, mj).transpose() * w;
      }
      std::swap(adjoint_, next_adjoint_);
    }
    gradient_norms(i) = std::sqrt(squared_norm);
    measures(i) = newton / std::max(std::abs(costs(i)), std::numeric_limits<double>::epsilon());
  }
}

}  // namespace flinq
