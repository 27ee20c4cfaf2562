// SPDX-License-Identifier: BSD-3-Clause
// A player's cost as a sum of named terms on the joint state and on players' inputs.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "flinq/costs/cost_term.hpp"
#include "flinq/costs/player_cost_model.hpp"

namespace flinq {

/// Sum of state terms ℓ(t, x) and control terms ℓ(t, u_j). State terms are charged at every
/// stage k = 0 … K−1 and at the terminal time t_K; control terms at the stages only. The
/// start parameters of the state terms that depend on the start live in the data (Start).
class PlayerCost final : public PlayerCostModel {
 public:
  explicit PlayerCost(GameDims dims);

  /// Throws InvalidArgument on a null term or one that reads beyond nx.
  PlayerCost& AddStateTerm(std::shared_ptr<const CostTerm> term);
  /// Throws InvalidArgument on a null term, an unknown player or one that reads beyond k_j.
  PlayerCost& AddControlTerm(int player, std::shared_ptr<const CostTerm> term);

  struct StateEntry {
    std::shared_ptr<const CostTerm> term;
  };
  struct ControlEntry {
    int player;
    std::shared_ptr<const CostTerm> term;
  };
  const std::vector<StateEntry>& state_terms() const { return state_terms_; }
  const std::vector<ControlEntry>& control_terms() const { return control_terms_; }

  const GameDims& dims() const override { return dims_; }
  bool ReadsInput(int j) const override;
  /// Whether a state term reads x(index) (CostTerm::Reads).
  bool ReadsState(int index) const override;
  std::unique_ptr<CostData> CreateData() const override;
  void Start(const VectorCRef& x0, CostData& data) const override;

  // `data` holds the start parameters only; the overloads without it serve direct use and
  // give the terms that depend on the start none (CostTerm::depends_on_start).
  double StageCost(double t, const VectorCRef& x, const VectorCRef& u,
                   CostData& data) const override;
  double TerminalCost(double t, const VectorCRef& x, CostData& data) const override;
  void QuadraticizeStage(double t, const VectorCRef& x, const VectorCRef& u, StageQuadratic& out,
                         CostData& data) const override;
  void QuadraticizeTerminal(double t, const VectorCRef& x, MatrixRef Q, VectorRef l,
                            CostData& data) const override;
  /// The state terms' gradients only (CostTerm::AddGradient); the control terms in full for
  /// `own`, gradients only for the others.
  void QuadraticizeStageGradient(double t, const VectorCRef& x, const VectorCRef& u, int own,
                                 StageQuadratic& out, CostData& data) const override;
  double StageCost(double t, const VectorCRef& x, const VectorCRef& u) const;
  double TerminalCost(double t, const VectorCRef& x) const;
  void QuadraticizeStage(double t, const VectorCRef& x, const VectorCRef& u,
                         StageQuadratic& out) const;
  void QuadraticizeTerminal(double t, const VectorCRef& x, MatrixRef Q, VectorRef l) const;

 private:
  /// The sums, with starts[e] the start parameter of state term e (null: none).
  double StateSum(double t, const VectorCRef& x, const double* starts) const;
  void AddStateDerivatives(double t, const VectorCRef& x, const double* starts, VectorRef l,
                           MatrixRef Q) const;
  double Stage(double t, const VectorCRef& x, const VectorCRef& u, const double* starts) const;
  void Quadratic(double t, const VectorCRef& x, const VectorCRef& u, const double* starts,
                 StageQuadratic& out) const;
  /// Quadratic without the Hessians but for R[own].
  void Gradient(double t, const VectorCRef& x, const VectorCRef& u, int own, const double* starts,
                StageQuadratic& out) const;
  void Terminal(double t, const VectorCRef& x, const double* starts, MatrixRef Q,
                VectorRef l) const;

  GameDims dims_;
  std::vector<StateEntry> state_terms_;
  std::vector<char> depends_on_start_;  // per state term, asked once
  std::vector<ControlEntry> control_terms_;
  std::vector<char> reads_input_;
  std::vector<char> reads_state_;  // per entry of x: some state term reads it
};

}  // namespace flinq
