// SPDX-License-Identifier: BSD-3-Clause
#include "flinq/lq/dense_lq_game_solver.hpp"

#include <algorithm>
#include <utility>

#include "flinq/core/check.hpp"

namespace flinq {

DenseLqGameSolver::DenseLqGameSolver(const GameDims& dims, int horizon)
    : dims_(dims), horizon_(horizon), lu_(dims.nu()) {
  FLINQ_THROW_UNLESS(horizon >= 1, "horizon must be at least 1 step, got " << horizon);
  const int nx = dims.nx(), nu = dims.nu(), n = dims.num_players();
  Z_.assign(n, Matrix::Zero(nx, nx));
  Z_next_ = Z_;
  zeta_.assign(n, Vector::Zero(nx));
  zeta_next_ = zeta_;
  S_ = Matrix::Zero(nu, nu);
  Y_ = Matrix::Zero(nu, nx + 1);
  X_ = Y_;
  F_ = Matrix::Zero(nx, nx);
  beta_ = Vector::Zero(nx);
  ZA_ = F_;
  ZB_ = Matrix::Zero(nx, nu);
  ZF_ = F_;
  RP_ = Matrix::Zero(nu, nx);
  v_ = beta_;
  w_ = Vector::Zero(nu);
}

LqValues DenseLqGameSolver::MakeValues() const { return LqValues(dims_, horizon_); }

LqSolveStatus DenseLqGameSolver::Solve(const LqGame& game, FeedbackStrategy& strategy) {
  return Run(game, strategy, nullptr);
}

LqSolveStatus DenseLqGameSolver::Solve(const LqGame& game, FeedbackStrategy& strategy,
                                       LqValues& values) {
  FLINQ_THROW_UNLESS(static_cast<int>(values.Z.size()) == horizon_ + 1,
                     "values must be sized by MakeValues()");
  return Run(game, strategy, &values);
}

LqSolveStatus DenseLqGameSolver::Run(const LqGame& game, FeedbackStrategy& strategy,
                                     LqValues* values) {
  FLINQ_THROW_UNLESS(game.dims == dims_ && game.horizon() == horizon_,
                     "LQ game dimensions differ from the solver's");
  FLINQ_THROW_UNLESS(strategy.horizon() == horizon_, "strategy horizon differs from the solver's");
  game.sparsity.Validate(dims_);
  const int n = dims_.num_players(), nx = dims_.nx();
  const auto rows = [&](int j) {
    return std::make_pair(dims_.input_offset(j), dims_.input_dim(j));
  };
  const auto store = [&](int k) {
    for (int i = 0; values && i < n; ++i) {
      values->Z[k][i] = Z_[i];
      values->zeta[k][i] = zeta_[i];
    }
  };
  failed_stage_ = -1;
  for (int i = 0; i < n; ++i) {
    Z_[i] = 0.5 * (game.terminal[i].Q + game.terminal[i].Q.transpose());
    zeta_[i] = game.terminal[i].l;
  }
  store(horizon_);

  for (int k = horizon_ - 1; k >= 0; --k) {
    const LqStage& stage = game.stages[k];
    const Matrix& A = stage.A;
    const Matrix& B = stage.B;
    // Block row i of S [P α] = Y: player i's first-order condition in δu_i.
    for (int i = 0; i < n; ++i) {
      const auto [oi, mi] = rows(i);
      const auto Bi = B.middleCols(oi, mi);
      const StageQuadratic& c = stage.costs[i];
      ZA_.noalias() = Z_[i] * A;
      ZB_.noalias() = Z_[i] * B;
      S_.middleRows(oi, mi).noalias() = Bi.transpose() * ZB_;
      Y_.block(oi, 0, mi, nx).noalias() = Bi.transpose() * ZA_;
      Y_.block(oi, nx, mi, 1).noalias() = Bi.transpose() * zeta_[i];
      if (game.reads_input[i][i]) {
        S_.block(oi, oi, mi, mi) += c.R[i];
        Y_.block(oi, 0, mi, nx) += c.H[i];
        Y_.block(oi, nx, mi, 1) += c.r[i];
      }
    }
    if (!S_.allFinite() || !Y_.allFinite()) {
      failed_stage_ = k;
      return LqSolveStatus::kNotFinite;
    }
    lu_.compute(S_);
    const double min_pivot = lu_.matrixLU().diagonal().cwiseAbs().minCoeff();
    if (min_pivot <= singular_tolerance * std::max(S_.cwiseAbs().maxCoeff(), 1e-300)) {
      failed_stage_ = k;
      return LqSolveStatus::kSingular;
    }
    X_ = lu_.solve(Y_);
    if (!X_.allFinite()) {
      failed_stage_ = k;
      return LqSolveStatus::kNotFinite;
    }
    Matrix& P = strategy.P[k];
    P = X_.leftCols(nx);
    strategy.alpha.col(k) = X_.col(nx);
    const auto alpha = strategy.alpha.col(k);

    // The closed loop δx_{k+1} = F δx_k + β, and each player's value one step back.
    F_ = A;
    F_.noalias() -= B * P;
    beta_.noalias() = -B * alpha;
    for (int i = 0; i < n; ++i) {
      const StageQuadratic& c = stage.costs[i];
      Matrix& Z = Z_next_[i];
      Vector& zeta = zeta_next_[i];
      Z = 0.5 * (c.Q + c.Q.transpose());
      zeta = c.l;
      for (int j = 0; j < n; ++j) {
        if (!game.reads_input[i][j]) continue;
        const auto [oj, mj] = rows(j);
        const auto Pj = P.middleRows(oj, mj);
        const auto alpha_j = alpha.segment(oj, mj);
        auto RPj = RP_.middleRows(oj, mj);
        auto w = w_.segment(oj, mj);
        RPj.noalias() = c.R[j] * Pj;
        Z.noalias() += Pj.transpose() * RPj;
        Z.noalias() -= Pj.transpose() * c.H[j];
        Z.noalias() -= c.H[j].transpose() * Pj;
        w.noalias() = c.R[j] * alpha_j;
        w -= c.r[j];
        zeta.noalias() += Pj.transpose() * w;
        zeta.noalias() -= c.H[j].transpose() * alpha_j;
      }
      ZF_.noalias() = Z_[i] * F_;
      Z.noalias() += F_.transpose() * ZF_;
      ZF_ = Z.transpose();  // Z is symmetric but for rounding: keep it exactly so
      Z = 0.5 * (Z + ZF_);
      v_ = zeta_[i];
      v_.noalias() += Z_[i] * beta_;
      zeta.noalias() += F_.transpose() * v_;
    }
    std::swap(Z_, Z_next_);
    std::swap(zeta_, zeta_next_);
    store(k);
  }
  return LqSolveStatus::kSuccess;
}

}  // namespace flinq
