// SPDX-License-Identifier: BSD-3-Clause
// Where a planar position sits in a vector: a model declares its own, cost terms read them.
#pragma once

namespace flinq {

/// Indices of a position (p_x, p_y) in a state vector (a player's own or the joint one).
struct PositionDims {
  int x;
  int y;

  /// The same position in a vector where this one starts at `offset` (a player's state
  /// inside the joint state).
  PositionDims Shifted(int offset) const { return {x + offset, y + offset}; }
};

}  // namespace flinq
