// SPDX-License-Identifier: BSD-3-Clause
// The joint discrete-time dynamics x_{k+1} = Φ(x_k, u_k) that the iterative solvers roll out.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "flinq/core/game_dims.hpp"
#include "flinq/core/jacobian_sparsity.hpp"
#include "flinq/core/position_dims.hpp"
#include "flinq/core/types.hpp"

namespace flinq {

/// Scratch state of a DiscreteDynamics, created once by CreateData() and reused.
struct DiscreteDynamicsData {
  virtual ~DiscreteDynamicsData() = default;
};

/// Joint step map of all players with its Jacobians A = ∂Φ/∂x and B = [B_1 … B_N] = ∂Φ/∂u
/// (nx × nu; player j's columns start at dims().input_offset(j)). Immutable; scratch lives
/// in the data object.
class DiscreteDynamics {
 public:
  virtual ~DiscreteDynamics() = default;

  const GameDims& dims() const { return dims_; }
  double dt() const { return dt_; }

  virtual std::unique_ptr<DiscreteDynamicsData> CreateData() const = 0;
  virtual void Step(const VectorCRef& x, const VectorCRef& u, VectorRef x_next,
                    DiscreteDynamicsData& data) const = 0;
  /// Writes A and B at (x, u). A and B must be zero outside the blocks a model writes, so
  /// callers pass matrices that were zeroed once.
  virtual void Linearize(const VectorCRef& x, const VectorCRef& u, MatrixRef A, MatrixRef B,
                         DiscreteDynamicsData& data) const = 0;
  /// True when A and B do not depend on (x, u), so one linearization serves every step.
  virtual bool is_linear() const { return false; }
  /// Blocks of A and rows of B that Linearize may write; the rest stays zero.
  virtual JacobianSparsity sparsity() const { return JacobianSparsity::Dense(dims()); }
  /// False where the model is undefined (e.g. a singular feedback linearization); `reason`
  /// names the player and the cause. The default accepts every finite state.
  virtual bool IsAdmissible(const VectorCRef& x, std::string* reason = nullptr) const;
  /// Indices in the joint state of player i's planar position, or nullopt when its model
  /// declares none. The default knows no players' models.
  virtual std::optional<PositionDims> position(int /*player*/) const { return std::nullopt; }

 protected:
  DiscreteDynamics(GameDims dims, double dt);

 private:
  GameDims dims_;
  double dt_{0.0};
};

/// The joint-state positions of the players whose models declare one, in player order.
std::vector<PositionDims> PlayerPositions(const DiscreteDynamics& dynamics);

}  // namespace flinq
