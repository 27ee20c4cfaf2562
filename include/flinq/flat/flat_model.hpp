// SPDX-License-Identifier: BSD-3-Clause
// Interface of a single player's feedback-linearizable (differentially flat) model.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "flinq/core/types.hpp"
#include "flinq/models/control_affine_dynamics.hpp"

namespace flinq {

/// First and second derivatives of the maps x = λ(ξ) and u = u(λ(ξ), z) of one player,
/// evaluated at (ξ, z). Sized once by FlatModel::CreateMapDerivatives(). λ is the identity on
/// the positions (x and ξ both start with p_x, p_y) and neither λ's other entries nor u depend
/// on them, so dx_dxi = diag(I₂, T) and du_dxi's first two columns are 0 (TransformedCost
/// relies on it).
struct FlatMapDerivatives {
  Vector x;                       ///< λ(ξ), n
  Vector u;                       ///< u(λ(ξ), z), k
  Matrix dx_dxi;                  ///< ∂λ/∂ξ, n × n
  std::vector<Matrix> d2x_dxi2;   ///< d2x_dxi2[p] = ∇²_ξξ λ_p, n × n
  Matrix du_dxi;                  ///< ∂u/∂ξ at fixed z (through x = λ(ξ)), k × n
  Matrix du_dz;                   ///< ∂u/∂z = M⁻¹(x), k × k
  std::vector<Matrix> d2u_dxi2;   ///< d2u_dxi2[q] = ∇²_ξξ u_q, n × n
  std::vector<Matrix> d2u_dzdxi;  ///< d2u_dzdxi[q] = ∂²u_q/∂z∂ξ, k × n (u is affine in z)

  /// True when every member is sized as CreateMapDerivatives() sizes it for n states and k
  /// inputs, which MapDerivatives() requires because it allocates nothing.
  bool HasShape(int n, int k) const;
};

/// A player whose outputs y = (p_x, p_y) have relative degree r each, so that
/// y^(r) = M(x)u + m(x) with M invertible away from singular states. The flat state
/// ξ = (p_x, p_y, ṗ_x, ṗ_y, …, p_x^(r−1), p_y^(r−1)) (positions first, then each
/// derivative order for both axes) has as many entries as x, and the auxiliary input
/// z = y^(r) has as many entries as u. Immutable; methods allocate nothing.
class FlatModel {
 public:
  virtual ~FlatModel() = default;

  /// The nonlinear model that this flat model linearizes.
  virtual const ControlAffineDynamics& dynamics() const = 0;
  /// Model name used in scenario files, e.g. "FlatCar6D".
  virtual std::string name() const = 0;
  int state_dim() const { return dynamics().state_dim(); }
  int input_dim() const { return dynamics().input_dim(); }
  /// Indices of (p_x, p_y) in ξ, which starts with them by definition.
  PositionDims flat_position() const { return PositionDims{0, 1}; }
  /// r, the length of each output's integrator chain (ξ has 2r entries).
  virtual int relative_degree() const = 0;

  /// ξ(x).
  virtual void ToFlatState(const VectorCRef& x, VectorRef xi) const = 0;
  /// x = λ(ξ); defined where IsSingular(ξ) is false.
  virtual void FromFlatState(const VectorCRef& xi, VectorRef x) const = 0;
  /// Decoupling matrix M(x) (k × k) and drift m(x) (k).
  virtual void Decoupling(const VectorCRef& x, MatrixRef M, VectorRef m) const = 0;
  /// u(x, z) = M⁻¹(x)(z − m(x)).
  virtual void LinearizingControl(const VectorCRef& x, const VectorCRef& z, VectorRef u) const = 0;
  /// z(x, u) = M(x)u + m(x), the inverse of LinearizingControl.
  void FlatInput(const VectorCRef& x, const VectorCRef& u, VectorRef z) const;
  /// True where λ or M⁻¹ is undefined or numerically unsafe (e.g. speed near zero);
  /// `reason` (if given) says why in words.
  virtual bool IsSingular(const VectorCRef& xi, std::string* reason = nullptr) const = 0;

  /// Buffers sized for this model.
  FlatMapDerivatives CreateMapDerivatives() const;
  /// Values and derivatives of λ and u(λ(ξ), z) at a nonsingular ξ.
  virtual void MapDerivatives(const VectorCRef& xi, const VectorCRef& z,
                              FlatMapDerivatives& out) const = 0;
  /// The first-order part of MapDerivatives (x, u, dx_dxi, du_dxi, du_dz), several times
  /// cheaper; the second-order members of `out` are left as they were.
  virtual void MapJacobians(const VectorCRef& xi, const VectorCRef& z,
                            FlatMapDerivatives& out) const = 0;
};

}  // namespace flinq
