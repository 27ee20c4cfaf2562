// SPDX-License-Identifier: BSD-3-Clause
// The zero pattern of the step Jacobians A and B that an LQ solve may skip.
#pragma once

#include <vector>

#include "flinq/core/game_dims.hpp"

namespace flinq {

/// A = ∂Φ/∂x is block diagonal with square diagonal blocks of sizes `a_blocks` (in order,
/// summing to nx), and player j's columns of B are zero outside the rows
/// [b_row_offset[j], b_row_offset[j] + b_row_count[j]). Players with separate dynamics give
/// one block per player and B_j in the player's own rows.
struct JacobianSparsity {
  std::vector<int> a_blocks;
  std::vector<int> b_row_offset, b_row_count;

  /// No zeros assumed: one block for A, every row for every B_j.
  static JacobianSparsity Dense(const GameDims& dims);
  /// Each player's state evolves under its own input only (empty state blocks are skipped).
  static JacobianSparsity PerPlayer(const GameDims& dims);
  /// Throws InvalidArgument unless the blocks partition the state and the row ranges lie in it.
  void Validate(const GameDims& dims) const;
};

}  // namespace flinq
