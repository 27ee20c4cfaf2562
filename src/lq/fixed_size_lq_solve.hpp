// SPDX-License-Identifier: BSD-3-Clause
// LqGameSolver's recursion at compile-time sizes, for the small games of a short list.
//
// At a point mass's sizes (2 states, 1 + 1 inputs) the runtime-sized solve spent ≈ 6 700
// instructions per stage on loop set-up and calls over 1–2-entry blocks for ≈ 40 flops
// (docs/PERFORMANCE.md). The same recursion on fixed-size Eigen matrices, players included,
// is unrolled by the compiler. Each listed size is one instantiation of this template in
// lq_game_solver.cpp (compile time: docs/PERFORMANCE.md, session 9); other sizes take the
// runtime-sized path. Same status, failed stage and convexity report as that path; the
// products are dense over the declared blocks, so results agree with it to rounding.
#pragma once

#include <Eigen/Cholesky>
#include <algorithm>
#include <array>

#include "flinq/lq/lq_game_solver.hpp"
#include "small_matrix_kernels.hpp"

namespace flinq::detail {

/// NX states, N players with M inputs each.
template <int NX, int M, int N>
struct FixedSizeLq {
  static constexpr int NU = M * N;
  using StateMatrix = Eigen::Matrix<double, NX, NX>;
  using StateVector = Eigen::Matrix<double, NX, 1>;
  using InputMatrix = Eigen::Matrix<double, NX, NU>;  // B, Z_iB, G_iᵀ, Pᵀ
  using InputVector = Eigen::Matrix<double, NU, 1>;
  using SystemMatrix = Eigen::Matrix<double, NU, NU>;

  static bool Fits(const GameDims& dims) {
    if (dims.nx() != NX || dims.num_players() != N) return false;
    for (int j = 0; j < N; ++j) {
      if (dims.input_dim(j) != M) return false;
    }
    return true;
  }

  /// A dynamic-size matrix or vector of the game, read at fixed size: an expression mixing
  /// the two sizes would evaluate into a heap temporary.
  template <int R, int C, class Dense>
  static Eigen::Map<const Eigen::Matrix<double, R, C>> Fixed(const Dense& m) {
    return Eigen::Map<const Eigen::Matrix<double, R, C>>(m.data());
  }

  /// Writes into the dynamic-size storage through fixed-size maps: assigning a fixed-size
  /// vector to a dynamic one makes GCC 12 warn (-Warray-bounds) about the dynamic loop's
  /// never-taken 4-wide packets.
  static void Store(LqValues& values, int k, int i, const StateMatrix& Z, const StateVector& zeta) {
    Eigen::Map<StateMatrix>(values.Z[k][i].data()) = Z;
    Eigen::Map<StateVector>(values.zeta[k][i].data()) = zeta;
  }

  /// LqGameSolver::Run for a game of these sizes whose stage matrices are sized (checked by
  /// the caller) and sparsity valid.
  static LqSolveStatus Run(const LqGame& game, FeedbackStrategy& strategy, LqValues* values,
                           const LqRunOptions& options, LqRunReport& report) {
    const int horizon = game.horizon();
    // Entries outside the declared blocks are not read, as on the runtime-sized path.
    Eigen::Matrix<bool, NX, NX> a_declared = Eigen::Matrix<bool, NX, NX>::Constant(false);
    Eigen::Matrix<bool, NX, NU> b_declared = Eigen::Matrix<bool, NX, NU>::Constant(false);
    int offset = 0;
    for (int size : game.sparsity.a_blocks) {
      a_declared.block(offset, offset, size, size).setConstant(true);
      offset += size;
    }
    for (int j = 0; j < N; ++j) {
      b_declared.block(game.sparsity.b_row_offset[j], j * M, game.sparsity.b_row_count[j], M)
          .setConstant(true);
    }
    const bool a_dense = a_declared.all(), b_dense = b_declared.all();

    std::array<StateMatrix, N> Z, Z_next, Nt;  // Nt: (Z_iA)ᵀ
    std::array<StateVector, N> zeta, zeta_next;
    std::array<InputMatrix, N> ZB, Gt;
    std::array<SystemMatrix, N> W;
    bool values_finite = true;
    for (int i = 0; i < N; ++i) {
      const LqTerminal& terminal = game.terminal[i];
      const auto Q = Fixed<NX, NX>(terminal.Q);
      Z[i] = 0.5 * (Q + Q.transpose());
      zeta[i] = Fixed<NX, 1>(terminal.l);
      values_finite &= Z[i].allFinite() && zeta[i].allFinite();
      if (values) Store(*values, horizon, i, Z[i], zeta[i]);
    }

    for (int k = horizon - 1; k >= 0; --k) {
      const LqStage& stage = game.stages[k];
      StateMatrix A = Fixed<NX, NX>(stage.A);
      InputMatrix B = Fixed<NX, NU>(stage.B);
      if (!a_dense) A = a_declared.select(A, 0.0);
      if (!b_dense) B = b_declared.select(B, 0.0);

      // The stage system S·[P α] = Y, as LqGameSolver::BuildStageSystem; Xt holds Yᵀ.
      SystemMatrix S;
      Eigen::Matrix<double, NX + 1, NU> Xt;
      for (int i = 0; i < N; ++i) {
        const StageQuadratic& cost = stage.costs[i];
        ZB[i].noalias() = Z[i] * B;
        Nt[i].noalias() = A.transpose() * Z[i];
        W[i].noalias() = B.transpose() * ZB[i];
        Gt[i].noalias() = Nt[i] * B;
        for (int j = 0; j < N; ++j) {
          if (!game.reads_input[i][j]) continue;
          W[i].template block<M, M>(j * M, j * M) += Fixed<M, M>(cost.R[j]);
          Gt[i].template middleCols<M>(j * M) += Fixed<M, NX>(cost.H[j]).transpose();
        }
        S.template middleRows<M>(i * M) = W[i].template middleRows<M>(i * M);
        Xt.template block<NX, M>(0, i * M) = Gt[i].template middleCols<M>(i * M);
        Xt.template block<1, M>(NX, i * M) =
            (B.template middleCols<M>(i * M).transpose() * zeta[i] + Fixed<M, 1>(cost.r[i]))
                .transpose();
      }
      if (!values_finite || !S.allFinite() || !Xt.allFinite()) {
        report.failed_stage = k;
        return LqSolveStatus::kNotFinite;
      }
      if (options.check_convexity && report.nonconvex_player < 0) {
        for (int i = 0; i < N; ++i) {
          const Eigen::LLT<Eigen::Matrix<double, M, M>> own(
              W[i].template block<M, M>(i * M, i * M));
          if (own.info() != Eigen::Success) {
            report.nonconvex_player = i;
            report.nonconvex_stage = k;
            break;
          }
        }
      }
      SystemMatrix lu = S;
      Eigen::Matrix<int, NU, 1> pivots;
      const double min_pivot = FactorizeLu(lu, pivots);
      if (min_pivot <= options.singular_tolerance * std::max(S.cwiseAbs().maxCoeff(), 1e-300)) {
        report.failed_stage = k;
        return LqSolveStatus::kSingular;
      }
      SolveLuTransposed(lu, pivots, Xt);
      if (!Xt.allFinite()) {
        report.failed_stage = k;
        return LqSolveStatus::kNotFinite;
      }
      const InputMatrix Pt = Xt.template topRows<NX>();
      const InputVector alpha = Xt.row(NX).transpose();
      Eigen::Map<Eigen::Matrix<double, NU, NX>>(strategy.P[k].data()) = Pt.transpose();
      Eigen::Map<InputVector>(strategy.alpha.col(k).data()) = alpha;

      // The value update of LqGameSolver::UpdateValues.
      values_finite = true;
      for (int i = 0; i < N; ++i) {
        const StageQuadratic& cost = stage.costs[i];
        const InputMatrix Dt = 0.5 * (Pt * W[i]) - Gt[i];
        StateMatrix half_update;
        half_update.noalias() = Dt * Pt.transpose();
        half_update.noalias() += 0.5 * (Nt[i] * A);
        const auto Q = Fixed<NX, NX>(cost.Q);
        Z_next[i] = 0.5 * (Q + Q.transpose()) + (half_update + half_update.transpose());
        const StateVector v = zeta[i] - ZB[i] * alpha;
        StateVector z = A.transpose() * v + Fixed<NX, 1>(cost.l);
        InputVector btv_minus_w = B.transpose() * v;
        for (int j = 0; j < N; ++j) {
          if (!game.reads_input[i][j]) continue;
          const auto alpha_j = alpha.template segment<M>(j * M);
          btv_minus_w.template segment<M>(j * M) -= Fixed<M, M>(cost.R[j]) * alpha_j;
          btv_minus_w.template segment<M>(j * M) += Fixed<M, 1>(cost.r[j]);
          z -= Fixed<M, NX>(cost.H[j]).transpose() * alpha_j;
        }
        zeta_next[i] = z - Pt * btv_minus_w;
        values_finite &= Z_next[i].allFinite() && zeta_next[i].allFinite();
      }
      std::swap(Z, Z_next);
      std::swap(zeta, zeta_next);
      if (values) {
        for (int i = 0; i < N; ++i) Store(*values, k, i, Z[i], zeta[i]);
      }
    }
    return LqSolveStatus::kSuccess;
  }
};

}  // namespace flinq::detail
