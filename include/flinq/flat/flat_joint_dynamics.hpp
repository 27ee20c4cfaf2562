// SPDX-License-Identifier: BSD-3-Clause
// The joint feedback-linearized system: per player, integrator chains in ξ driven by z.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "flinq/flat/flat_model.hpp"
#include "flinq/models/control_affine_dynamics.hpp"
#include "flinq/models/discrete_dynamics.hpp"

namespace flinq {

/// ξ = (ξ_1, …, ξ_N), z = (z_1, …, z_N), each player a pair of integrator chains of its
/// relative degree. The step is the exact zero-order-hold discretization
/// ξ_{k+1} = A ξ_k + B z_k (A = e^{A_c dt}, B = ∫ e^{A_c s} ds B_c, finite sums since A_c is
/// nilpotent): constant, so the solver linearizes it once. A state is admissible where no
/// player is singular. Also maps whole joint states and inputs between (ξ, z) and (x, u).
class FlatJointDynamics final : public DiscreteDynamics {
 public:
  /// Throws InvalidArgument on an empty list, a null model, or dt not positive and finite.
  FlatJointDynamics(std::vector<std::shared_ptr<const FlatModel>> players, double dt);

  int num_players() const { return static_cast<int>(players_.size()); }
  const FlatModel& player(int i) const { return *players_[i]; }
  const Matrix& A() const { return A_; }
  const Matrix& B() const { return B_; }
  /// The entries of the joint x (= λ(ξ)) that are headings, in increasing order.
  const std::vector<int>& heading_rows() const { return heading_rows_; }

  std::unique_ptr<DiscreteDynamicsData> CreateData() const override;
  void Step(const VectorCRef& xi, const VectorCRef& z, VectorRef xi_next,
            DiscreteDynamicsData& data) const override;
  void Linearize(const VectorCRef& xi, const VectorCRef& z, MatrixRef A, MatrixRef B,
                 DiscreteDynamicsData& data) const override;
  bool is_linear() const override { return true; }
  JacobianSparsity sparsity() const override { return JacobianSparsity::PerPlayer(dims()); }
  /// False if any player's ξ_i is singular; `reason` names the player.
  bool IsAdmissible(const VectorCRef& xi, std::string* reason = nullptr) const override;
  /// Player i's position in the joint ξ (where x has it too, as λ is the identity on it).
  std::optional<PositionDims> position(int player) const override;

  void ToFlatState(const VectorCRef& x, VectorRef xi) const;
  void FromFlatState(const VectorCRef& xi, VectorRef x) const;
  /// u = u(λ(ξ), z) for every player.
  void LinearizingControls(const VectorCRef& xi, const VectorCRef& z, VectorRef u) const;
  /// z = z(x, u) for every player.
  void FlatInputs(const VectorCRef& x, const VectorCRef& u, VectorRef z) const;

 private:
  std::vector<std::shared_ptr<const FlatModel>> players_;
  Matrix A_, B_;
  std::vector<int> heading_rows_;
};

}  // namespace flinq
