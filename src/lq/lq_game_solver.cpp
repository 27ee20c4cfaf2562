// SPDX-License-Identifier: BSD-3-Clause
#include "flinq/lq/lq_game_solver.hpp"

#include <algorithm>
#include <cmath>

#include "flinq/core/check.hpp"
#include "flinq/core/nomalloc.hpp"

namespace flinq {

LqGameSolver::LqGameSolver(const GameDims& dims, int horizon)
    : dims_(dims), horizon_(horizon), lu_(dims.nu()) {
  FLINQ_THROW_UNLESS(horizon >= 1, "horizon must be at least 1 step, got " << horizon);
  const int nx = dims.nx(), nu = dims.nu(), n = dims.num_players();
  Z_.assign(n, Matrix::Zero(nx, nx));
  Z_next_ = Z_;
  zeta_.assign(n, Vector::Zero(nx));
  zeta_next_ = zeta_;
  S_ = Matrix::Zero(nu, nu);
  Y_ = Matrix::Zero(nu, nx + 1);
  X_ = Matrix::Zero(nu, nx + 1);
  F_ = Matrix::Zero(nx, nx);
  beta_ = Vector::Zero(nx);
  ZB_ = Matrix::Zero(nx, nu);
  ZF_ = Matrix::Zero(nx, nx);
  tmp_x_ = Vector::Zero(nx);
  int max_input = 0;
  for (int i = 0; i < n; ++i) max_input = std::max(max_input, dims.input_dim(i));
  tmp_ux_ = Matrix::Zero(max_input, nx);
  tmp_u_ = Vector::Zero(max_input);
}

LqValues LqGameSolver::MakeValues() const {
  LqValues values;
  const int n = dims_.num_players(), nx = dims_.nx();
  values.Z.assign(horizon_ + 1, std::vector<Matrix>(n, Matrix::Zero(nx, nx)));
  values.zeta.assign(horizon_ + 1, std::vector<Vector>(n, Vector::Zero(nx)));
  return values;
}

LqSolveStatus LqGameSolver::Solve(const LqGame& game, FeedbackStrategy& strategy) {
  return Run(game, strategy, nullptr);
}

LqSolveStatus LqGameSolver::Solve(const LqGame& game, FeedbackStrategy& strategy,
                                  LqValues& values) {
  FLINQ_THROW_UNLESS(static_cast<int>(values.Z.size()) == horizon_ + 1,
                     "values must be sized by MakeValues()");
  return Run(game, strategy, &values);
}

LqSolveStatus LqGameSolver::Run(const LqGame& game, FeedbackStrategy& strategy, LqValues* values) {
  FLINQ_THROW_UNLESS(game.dims == dims_ && game.horizon() == horizon_,
                     "LQ game dimensions differ from the solver's");
  FLINQ_THROW_UNLESS(strategy.horizon() == horizon_, "strategy horizon differs from the solver's");
  NoMallocScope no_malloc;
  const int n = dims_.num_players(), nx = dims_.nx();
  failed_stage_ = -1;

  for (int i = 0; i < n; ++i) {
    Z_[i] = game.terminal[i].Q;
    zeta_[i] = game.terminal[i].l;
    if (values) {
      values->Z[horizon_][i] = Z_[i];
      values->zeta[horizon_][i] = zeta_[i];
    }
  }

  for (int k = horizon_ - 1; k >= 0; --k) {
    const LqStage& stage = game.stages[k];
    const Matrix& A = stage.A;
    const Matrix& B = stage.B;

    // Player i's first-order condition fills block row i of S·[P α] = Y:
    // (R_ii + B_iᵀZ_iB_i) P_i + Σ_{j≠i} B_iᵀZ_iB_j P_j = B_iᵀZ_iA + H_ii, and likewise for α
    // with right-hand side B_iᵀζ_i + r_ii.
    for (int i = 0; i < n; ++i) {
      const int oi = dims_.input_offset(i), mi = dims_.input_dim(i);
      const StageQuadratic& cost = stage.costs[i];
      ZB_.noalias() = Z_[i] * B;
      S_.middleRows(oi, mi).noalias() = B.middleCols(oi, mi).transpose() * ZB_;
      S_.block(oi, oi, mi, mi) += cost.R[i];
      Y_.block(oi, 0, mi, nx).noalias() = ZB_.middleCols(oi, mi).transpose() * A;
      Y_.block(oi, 0, mi, nx) += cost.H[i];
      Y_.block(oi, nx, mi, 1).noalias() = B.middleCols(oi, mi).transpose() * zeta_[i];
      Y_.block(oi, nx, mi, 1) += cost.r[i];
    }
    if (!S_.allFinite() || !Y_.allFinite()) {
      failed_stage_ = k;
      return LqSolveStatus::kNotFinite;
    }
    lu_.compute(S_);
    const double scale = std::max(S_.cwiseAbs().maxCoeff(), 1e-300);
    if (lu_.matrixLU().diagonal().cwiseAbs().minCoeff() <= singular_tolerance * scale) {
      failed_stage_ = k;
      return LqSolveStatus::kSingular;
    }
    X_.noalias() = lu_.solve(Y_);
    if (!X_.allFinite()) {
      failed_stage_ = k;
      return LqSolveStatus::kNotFinite;
    }
    const auto P = X_.leftCols(nx);
    const auto alpha = X_.col(nx);
    strategy.P[k] = P;
    strategy.alpha.col(k) = alpha;

    // Closed loop δx_{k+1} = F δx_k + β.
    F_ = A;
    F_.noalias() -= B * P;
    beta_.noalias() = -B * alpha;

    for (int i = 0; i < n; ++i) {
      const StageQuadratic& cost = stage.costs[i];
      // ζ_i ← Fᵀ(ζ_i + Z_iβ) + l_i + Σ_j [P_jᵀ(R_ij α_j − r_ij) − H_ijᵀ α_j]
      tmp_x_ = zeta_[i];
      tmp_x_.noalias() += Z_[i] * beta_;
      zeta_next_[i].noalias() = F_.transpose() * tmp_x_;
      zeta_next_[i] += cost.l;
      // Z_i ← FᵀZ_iF + Q_i + Σ_j [P_jᵀR_ijP_j − P_jᵀH_ij − H_ijᵀP_j]
      ZF_.noalias() = Z_[i] * F_;
      Z_next_[i].noalias() = F_.transpose() * ZF_;
      Z_next_[i] += cost.Q;
      for (int j = 0; j < n; ++j) {
        if (!game.reads_input[i][j]) continue;
        const int oj = dims_.input_offset(j), mj = dims_.input_dim(j);
        const auto Pj = P.middleRows(oj, mj);
        const auto alpha_j = alpha.segment(oj, mj);
        auto tmp_u = tmp_u_.head(mj);
        tmp_u.noalias() = cost.R[j] * alpha_j;
        tmp_u -= cost.r[j];
        zeta_next_[i].noalias() += Pj.transpose() * tmp_u;
        zeta_next_[i].noalias() -= cost.H[j].transpose() * alpha_j;
        auto tmp_ux = tmp_ux_.topRows(mj);
        tmp_ux.noalias() = cost.R[j] * Pj;
        tmp_ux -= cost.H[j];
        Z_next_[i].noalias() += Pj.transpose() * tmp_ux;
        Z_next_[i].noalias() -= cost.H[j].transpose() * Pj;
      }
      // The update is symmetric in exact arithmetic; enforce it so rounding cannot drift.
      for (int c = 0; c < nx; ++c) {
        for (int r = c + 1; r < nx; ++r) {
          const double mean = 0.5 * (Z_next_[i](r, c) + Z_next_[i](c, r));
          Z_next_[i](r, c) = mean;
          Z_next_[i](c, r) = mean;
        }
      }
    }
    std::swap(Z_, Z_next_);
    std::swap(zeta_, zeta_next_);
    if (values) {
      for (int i = 0; i < n; ++i) {
        values->Z[k][i] = Z_[i];
        values->zeta[k][i] = zeta_[i];
      }
    }
  }
  return LqSolveStatus::kSuccess;
}

}  // namespace flinq
