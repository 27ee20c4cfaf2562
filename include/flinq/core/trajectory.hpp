// SPDX-License-Identifier: BSD-3-Clause
// A discrete-time trajectory and a time-varying affine feedback policy about it.
#pragma once

#include <vector>

#include "flinq/core/types.hpp"

namespace flinq {

/// States x_0..x_K (columns of `states`, nx × (K+1)) and joint inputs u_0..u_{K-1}
/// (columns of `controls`, nu × K) on the grid t_k = t0 + k·dt.
struct Trajectory {
  Matrix states;
  Matrix controls;

  Trajectory() = default;
  Trajectory(int nx, int nu, int horizon)
      : states(Matrix::Zero(nx, horizon + 1)), controls(Matrix::Zero(nu, horizon)) {}
  int horizon() const { return static_cast<int>(controls.cols()); }
};

/// Feedback strategies of all players about a nominal trajectory:
/// u_k = û_k − P_k (x_k − x̂_k) − α_k, with P_k (nu × nx) stacking every player's P_i in its
/// input rows, and α_k the k-th column of `alpha` (nu × K).
struct FeedbackStrategy {
  std::vector<Matrix> P;
  Matrix alpha;

  FeedbackStrategy() = default;
  FeedbackStrategy(int nx, int nu, int horizon)
      : P(horizon, Matrix::Zero(nu, nx)), alpha(Matrix::Zero(nu, horizon)) {}
  int horizon() const { return static_cast<int>(P.size()); }
};

}  // namespace flinq
