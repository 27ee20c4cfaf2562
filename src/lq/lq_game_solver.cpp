// SPDX-License-Identifier: BSD-3-Clause
#include "flinq/lq/lq_game_solver.hpp"

#include <algorithm>
#include <cmath>

#include "fixed_size_lq_solve.hpp"
#include "flinq/core/check.hpp"
#include "flinq/core/nomalloc.hpp"
#include "small_matrix_kernels.hpp"
#include "sparse_kernels.hpp"

namespace flinq {

using detail::MutableView;
using detail::View;

namespace {

/// The compile-time-sized solve for dims, or nullptr. The list is short on purpose: each
/// size is one instantiation of detail::FixedSizeLq, paid in every build (docs/PERFORMANCE.md).
detail::FixedSizeLqRun FindFixedSizeRun(const GameDims& dims) {
  if (detail::FixedSizeLq<2, 1, 1>::Fits(dims)) return &detail::FixedSizeLq<2, 1, 1>::Run;
  if (detail::FixedSizeLq<2, 1, 2>::Fits(dims)) return &detail::FixedSizeLq<2, 1, 2>::Run;
  return nullptr;
}

/// The LU factorization and solve of the coupled system, S's size fixed at compile time for
/// the paper's games' input sizes (4, 6, 8: 2, 3, 4 players × 2 inputs) so that the loops
/// over its columns unroll; the same operations in the same order, hence the same results.
template <int NU>
double FactorizeFixed(Matrix& lu, Eigen::VectorXi& pivots) {
  Eigen::Map<Eigen::Matrix<double, NU, NU>> fixed_lu(lu.data());
  Eigen::Map<Eigen::Matrix<int, NU, 1>> fixed_pivots(pivots.data());
  return detail::FactorizeLu(fixed_lu, fixed_pivots);
}
double Factorize(Matrix& lu, Eigen::VectorXi& pivots) {
  switch (lu.rows()) {
    case 4: return FactorizeFixed<4>(lu, pivots);
    case 6: return FactorizeFixed<6>(lu, pivots);
    case 8: return FactorizeFixed<8>(lu, pivots);
    default: return detail::FactorizeLu(lu, pivots);
  }
}
void SolveLu(const Matrix& lu, const Eigen::VectorXi& pivots, Matrix& xt) {
  switch (lu.rows()) {
    case 4:
      return detail::SolveLuTransposedFixed<4>(lu.data(), pivots.data(), xt);
    case 6:
      return detail::SolveLuTransposedFixed<6>(lu.data(), pivots.data(), xt);
    case 8:
      return detail::SolveLuTransposedFixed<8>(lu.data(), pivots.data(), xt);
    default: return detail::SolveLuTransposed(lu, pivots, xt);
  }
}

}  // namespace

LqGameSolver::LqGameSolver(const GameDims& dims, int horizon)
    : dims_(dims), horizon_(horizon), fixed_size_run_(FindFixedSizeRun(dims)) {
  FLINQ_THROW_UNLESS(horizon >= 1, "horizon must be at least 1 step, got " << horizon);
  const int nx = dims.nx(), nu = dims.nu(), n = dims.num_players();
  Z_.assign(n, Matrix::Zero(nx, nx));
  Z_next_ = Z_;
  zeta_.assign(n, Vector::Zero(nx));
  zeta_next_ = zeta_;
  ZB_.assign(n, Matrix::Zero(nx, nu));
  Nt_.assign(n, Matrix::Zero(nx, nx));
  W_.assign(n, Matrix::Zero(nu, nu));
  Gt_.assign(n, Matrix::Zero(nx, nu));
  a_pattern_ = ColumnPattern(nx, nx);
  b_pattern_ = ColumnPattern(nx, nu);
  a_values_ = Vector::Zero(nx * nx);
  b_values_ = Vector::Zero(nx * nu);
  cross_terms_.assign(n * n, 0);
  S_ = Matrix::Zero(nu, nu);
  lu_ = Matrix::Zero(nu, nu);
  Xt_ = Matrix::Zero(nx + 1, nu);
  Dt_ = Matrix::Zero(nx, nu);
  ZA_ = Matrix::Zero(nx, nx);
  half_update_ = Matrix::Zero(nx, nx);
  v_ = Vector::Zero(nx);
  input_tmp_ = Vector::Zero(nu);
  pivots_ = Eigen::VectorXi::Zero(nu);
  for (int i = 0; i < n; ++i) {
    own_hessian_.push_back(Matrix::Zero(dims.input_dim(i), dims.input_dim(i)));
    own_hessian_llt_.emplace_back(dims.input_dim(i));
  }
}

LqValues::LqValues(const GameDims& dims, int horizon)
    : Z(horizon + 1, std::vector<Matrix>(dims.num_players(), Matrix::Zero(dims.nx(), dims.nx()))),
      zeta(horizon + 1, std::vector<Vector>(dims.num_players(), Vector::Zero(dims.nx()))) {}

LqValues LqGameSolver::MakeValues() const { return LqValues(dims_, horizon_); }

LqSolveStatus LqGameSolver::Solve(const LqGame& game, FeedbackStrategy& strategy) {
  return Run(game, strategy, nullptr);
}

LqSolveStatus LqGameSolver::Solve(const LqGame& game, FeedbackStrategy& strategy,
                                  LqValues& values) {
  FLINQ_THROW_UNLESS(static_cast<int>(values.Z.size()) == horizon_ + 1,
                     "values must be sized by MakeValues()");
  return Run(game, strategy, &values);
}

void LqGameSolver::FindPatterns(const LqGame& game) {
  const JacobianSparsity& sparsity = game.sparsity;
  a_pattern_.Clear();
  b_pattern_.Clear();
  int offset = 0;
  for (int size : sparsity.a_blocks) {
    a_pattern_.Allow(offset, offset, size, size);
    offset += size;
  }
  for (int j = 0; j < dims_.num_players(); ++j) {
    b_pattern_.Allow(sparsity.b_row_offset[j], dims_.input_offset(j), sparsity.b_row_count[j],
                     dims_.input_dim(j));
  }
  for (const LqStage& stage : game.stages) {
    a_pattern_.AddNonzeros(stage.A);
    b_pattern_.AddNonzeros(stage.B);
  }
  a_pattern_.Compress();
  b_pattern_.Compress();
  const int n = dims_.num_players();
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      bool nonzero = false;
      for (std::size_t k = 0; game.reads_input[i][j] && !nonzero && k < game.stages.size(); ++k) {
        const Matrix& H = game.stages[k].costs[i].H[j];
        nonzero = !detail::AllZero(H.data(), H.size());
      }
      cross_terms_[i * n + j] = nonzero;
    }
  }
}

void LqGameSolver::BuildStageSystem(const LqGame& game, int k) {
  const LqStage& stage = game.stages[k];
  const int n = dims_.num_players(), nx = dims_.nx();
  a_pattern_.Gather(stage.A, a_values_.data());
  b_pattern_.Gather(stage.B, b_values_.data());
  const double *a = a_values_.data(), *b = b_values_.data();
  for (int i = 0; i < n; ++i) {
    const StageQuadratic& cost = stage.costs[i];
    Matrix& ZB = ZB_[i];
    Matrix& W = W_[i];
    Matrix& Gt = Gt_[i];
    detail::MultiplyBySparse(MutableView(ZB), View(Z_[i]), b_pattern_, b, 1.0, false);
    detail::MultiplyBySparse(MutableView(ZA_), View(Z_[i]), a_pattern_, a, 1.0, false);
    detail::Transpose(MutableView(Nt_[i]), View(ZA_));
    // W_i = Bᵀ(Z_iB) + diag_j R_ij and G_iᵀ = (AᵀZ_i)B + H_iᵀ.
    detail::MultiplyTransposedSparse(MutableView(W), b_pattern_, b, 0, View(ZB));
    detail::MultiplyBySparse(MutableView(Gt), View(Nt_[i]), b_pattern_, b, 1.0, false);
    for (int j = 0; j < n; ++j) {
      if (!game.reads_input[i][j]) continue;
      const int oj = dims_.input_offset(j), mj = dims_.input_dim(j);
      detail::CopyBlock(MutableView(W.block(oj, oj, mj, mj)), View(cost.R[j]), true);
      if (cross_terms_[i * n + j]) Gt.middleCols(oj, mj) += cost.H[j].transpose();
    }

    // Player i's first-order condition is block row i of S·[P α] = Y: row i of W_i times P
    // equals row i of G_i, and B_iᵀζ_i + r_ii for α. Xt_ holds Yᵀ.
    const int oi = dims_.input_offset(i), mi = dims_.input_dim(i);
    detail::CopyBlock(MutableView(S_.middleRows(oi, mi)), View(W.middleRows(oi, mi)), false);
    detail::CopyBlock(MutableView(Xt_.block(0, oi, nx, mi)), View(Gt.middleCols(oi, mi)),
                      false);
    auto y_alpha = input_tmp_.segment(oi, mi);
    detail::MultiplyTransposedSparse(MutableView(y_alpha), b_pattern_, b, oi, View(zeta_[i]));
    Xt_.block(nx, oi, 1, mi) = (y_alpha + cost.r[i]).transpose();
  }
}

bool LqGameSolver::UpdateValues(const LqGame& game, int k, const FeedbackStrategy& strategy) {
  const LqStage& stage = game.stages[k];
  const int n = dims_.num_players(), nx = dims_.nx();
  const Matrix& P = strategy.P[k];
  const auto Pt = Xt_.topRows(nx);
  const auto alpha = strategy.alpha.col(k);
  // Stage k's pattern entries, gathered by BuildStageSystem.
  const double *a = a_values_.data(), *b = b_values_.data();
  bool finite = true;
  for (int i = 0; i < n; ++i) {
    const StageQuadratic& cost = stage.costs[i];
    // Z_i ← Q_i + X + Xᵀ (Q_i symmetrized) with Xᵀ = Dt·P + ½(AᵀZ_i)A and Dt = (½W_iP − G_i)ᵀ =
    // ½PᵀW_i − G_iᵀ.
    Dt_ = -Gt_[i];
    detail::Multiply(MutableView(Dt_), View(Pt), View(W_[i]), 0.5, true);
    detail::Multiply(MutableView(half_update_), View(Dt_), View(P), 1.0, false);
    detail::MultiplyBySparse(MutableView(half_update_), View(Nt_[i]), a_pattern_, a, 0.5, true);
    finite &= detail::SymmetricSum(Z_next_[i], cost.Q, half_update_);

    // ζ_i ← Aᵀv + l_i − Pᵀ(Bᵀv − w) − Σ_j H_ijᵀα_j with v = ζ_i − Z_iBα and
    // w_j = R_ij α_j − r_ij: the expansion of Fᵀ(ζ_i + Z_iβ) + l_i + Σ_j[P_jᵀw_j − H_ijᵀα_j].
    v_ = zeta_[i];
    detail::Multiply(MutableView(v_), View(ZB_[i]), View(alpha), -1.0, true);
    Vector& zeta = zeta_next_[i];
    detail::MultiplyTransposedSparse(MutableView(zeta), a_pattern_, a, 0, View(v_));
    zeta += cost.l;
    detail::MultiplyTransposedSparse(MutableView(input_tmp_), b_pattern_, b, 0, View(v_));
    for (int j = 0; j < n; ++j) {
      if (!game.reads_input[i][j]) continue;
      const int oj = dims_.input_offset(j), mj = dims_.input_dim(j);
      const auto alpha_j = alpha.segment(oj, mj);
      auto btv_minus_w = input_tmp_.segment(oj, mj);
      detail::Multiply(MutableView(btv_minus_w), View(cost.R[j]), View(alpha_j), -1.0, true);
      btv_minus_w += cost.r[j];
      if (!cross_terms_[i * n + j]) continue;
      // ζ_i −= H_ijᵀα_j, by columns of H_ij.
      const Matrix& H = cost.H[j];
      for (int r = 0; r < nx; ++r) zeta(r) -= H.col(r).dot(alpha_j);
    }
    detail::Multiply(MutableView(zeta), View(Pt), View(input_tmp_), -1.0, true);
    finite &= detail::AllFinite(zeta.data(), nx);
  }
  return finite;
}

void LqGameSolver::CheckConvexity(int k) {
  for (int i = 0; i < dims_.num_players(); ++i) {
    const int oi = dims_.input_offset(i), mi = dims_.input_dim(i);
    own_hessian_[i] = W_[i].block(oi, oi, mi, mi);
    own_hessian_llt_[i].compute(own_hessian_[i]);
    if (own_hessian_llt_[i].info() != Eigen::Success) {
      nonconvex_player_ = i;
      nonconvex_stage_ = k;
      return;
    }
  }
}

LqSolveStatus LqGameSolver::Run(const LqGame& game, FeedbackStrategy& strategy, LqValues* values) {
  FLINQ_THROW_UNLESS(game.dims == dims_ && game.horizon() == horizon_,
                     "LQ game dimensions differ from the solver's");
  FLINQ_THROW_UNLESS(strategy.horizon() == horizon_, "strategy horizon differs from the solver's");
  game.sparsity.Validate(dims_);
  for (const LqStage& stage : game.stages) {
    FLINQ_THROW_UNLESS(stage.A.rows() == dims_.nx() && stage.A.cols() == dims_.nx() &&
                           stage.B.rows() == dims_.nx() && stage.B.cols() == dims_.nu(),
                       "LQ stage A is " << stage.A.rows() << " x " << stage.A.cols() << " and B "
                                        << stage.B.rows() << " x " << stage.B.cols()
                                        << ", expected nx x nx and nx x nu with nx = " << dims_.nx()
                                        << ", nu = " << dims_.nu());
  }
  NoMallocScope no_malloc;
  if (fixed_size_run_) {
    detail::LqRunReport report;
    const LqSolveStatus status =
        fixed_size_run_(game, strategy, values, {check_convexity, singular_tolerance}, report);
    failed_stage_ = report.failed_stage;
    nonconvex_player_ = report.nonconvex_player;
    nonconvex_stage_ = report.nonconvex_stage;
    return status;
  }
  const int n = dims_.num_players(), nx = dims_.nx();
  failed_stage_ = -1;
  nonconvex_player_ = nonconvex_stage_ = -1;
  FindPatterns(game);

  bool values_finite = true;
  for (int i = 0; i < n; ++i) {
    Z_[i] = 0.5 * (game.terminal[i].Q + game.terminal[i].Q.transpose());
    zeta_[i] = game.terminal[i].l;
    values_finite &= Z_[i].allFinite() && zeta_[i].allFinite();
    if (values) {
      values->Z[horizon_][i] = Z_[i];
      values->zeta[horizon_][i] = zeta_[i];
    }
  }

  for (int k = horizon_ - 1; k >= 0; --k) {
    BuildStageSystem(game, k);
    // Non-finite values of step k + 1 count at stage k, where the textbook solver meets them
    // in S_k: the products here skip the zeros of B that would have carried them there.
    if (!values_finite || !detail::AllFinite(S_.data(), S_.size()) ||
        !detail::AllFinite(Xt_.data(), Xt_.size())) {
      failed_stage_ = k;
      return LqSolveStatus::kNotFinite;
    }
    if (check_convexity && nonconvex_player_ < 0) CheckConvexity(k);
    lu_ = S_;
    const double min_pivot = Factorize(lu_, pivots_);
    const double scale = std::max(S_.cwiseAbs().maxCoeff(), 1e-300);
    if (min_pivot <= singular_tolerance * scale) {
      failed_stage_ = k;
      return LqSolveStatus::kSingular;
    }
    SolveLu(lu_, pivots_, Xt_);
    if (!detail::AllFinite(Xt_.data(), Xt_.size())) {
      failed_stage_ = k;
      return LqSolveStatus::kNotFinite;
    }
    detail::Transpose(MutableView(strategy.P[k]), View(Xt_.topRows(nx)));
    strategy.alpha.col(k) = Xt_.row(nx).transpose();

    values_finite = UpdateValues(game, k, strategy);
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
