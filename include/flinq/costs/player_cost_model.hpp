// SPDX-License-Identifier: BSD-3-Clause
// What a solver needs of one player's cost: values and quadratic approximations per stage.
#pragma once

#include <memory>
#include <vector>

#include "flinq/core/game_dims.hpp"
#include "flinq/core/types.hpp"

namespace flinq {

/// Quadratic approximation of player i's stage cost about (x̂, û), in the form
/// ½δxᵀQδx + lᵀδx + Σ_j (½δu_jᵀR_jδu_j + r_jᵀδu_j + δu_jᵀH_jδx); R_j, r_j, H_j are the paper's
/// R_ij, r_ij and the x–u cross term. Entries for players the cost does not read stay zero.
struct StageQuadratic {
  Matrix Q;               ///< nx × nx
  Vector l;               ///< nx
  std::vector<Matrix> R;  ///< R[j]: k_j × k_j
  std::vector<Vector> r;  ///< r[j]: k_j
  std::vector<Matrix> H;  ///< H[j]: k_j × nx

  StageQuadratic() = default;
  explicit StageQuadratic(const GameDims& dims);
  void SetZero();
};

/// Scratch storage of a PlayerCostModel, made once by CreateData() and reused; one per
/// thread that evaluates the model.
struct CostData {
  virtual ~CostData() = default;
};

/// Player i's cost J_i = Σ_{k<K} ℓ_i(t_k, x_k, u_k) + ℓ_i^K(t_K, x_K). Immutable; must not
/// allocate in its evaluation methods, which keep their scratch in `data`.
class PlayerCostModel {
 public:
  virtual ~PlayerCostModel() = default;

  virtual const GameDims& dims() const = 0;
  /// True when the cost may depend on player j's input (R_ij, r_ij, H_ij nonzero).
  virtual bool ReadsInput(int j) const = 0;
  /// False when the cost does not depend on x(index): its Q, l and H are zero there at every
  /// point. The default: it may depend on every entry.
  virtual bool ReadsState(int /*index*/) const { return true; }
  /// Scratch for the evaluation methods; the default holds nothing.
  virtual std::unique_ptr<CostData> CreateData() const { return std::make_unique<CostData>(); }
  /// Lets `data` (made by this cost's CreateData) reuse the work of `other`, another cost's
  /// data for the same thread, when both are evaluated at the same point (TransformedCost:
  /// the flat maps of a stage, once for all players' costs). GameProblem::CreateData offers
  /// each cost's data every earlier one; the default shares nothing.
  virtual void ShareScratch(CostData& /*data*/, CostData& /*other*/) const {}
  /// Fixes in `data` what the cost reads of the game's start x0 (route progress's initial arc
  /// length when the term leaves it to the start); every evaluation on `data` then measures
  /// from that start. GameProblem::Start calls it; the default reads nothing. No allocation.
  virtual void Start(const VectorCRef& /*x0*/, CostData& /*data*/) const {}

  virtual double StageCost(double t, const VectorCRef& x, const VectorCRef& u,
                           CostData& data) const = 0;
  virtual double TerminalCost(double t, const VectorCRef& x, CostData& data) const = 0;
  /// Overwrites `out` with the quadratic approximation at (x, u).
  virtual void QuadraticizeStage(double t, const VectorCRef& x, const VectorCRef& u,
                                 StageQuadratic& out, CostData& data) const = 0;
  /// Overwrites Q and l with the terminal cost's Hessian and gradient at x.
  virtual void QuadraticizeTerminal(double t, const VectorCRef& x, MatrixRef Q, VectorRef l,
                                    CostData& data) const = 0;
  /// The first-order part of QuadraticizeStage, bit for bit: l, the r[j] of every input the
  /// cost reads, and the Hessian R[own] of player `own`'s input (what the stationarity measure
  /// reads at a line search's trial); the rest of `out` is left as it is. The default
  /// quadraticizes everything.
  virtual void QuadraticizeStageGradient(double t, const VectorCRef& x, const VectorCRef& u,
                                         int own, StageQuadratic& out, CostData& data) const {
    (void)own;
    QuadraticizeStage(t, x, u, out, data);
  }
};

}  // namespace flinq
