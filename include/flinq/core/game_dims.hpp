// SPDX-License-Identifier: BSD-3-Clause
// Dimensions of an N-player game: each player's state and input sizes and their offsets.
#pragma once

#include <vector>

namespace flinq {

/// Per-player state and input sizes. The joint state stacks the players' states in player
/// order, and the joint input stacks their inputs; offsets locate player i's block.
class GameDims {
 public:
  GameDims() = default;
  /// Throws InvalidArgument unless both lists are equally long, non-empty and positive.
  GameDims(std::vector<int> state_dims, std::vector<int> input_dims);

  int num_players() const { return static_cast<int>(state_dims_.size()); }
  int nx() const { return nx_; }  ///< joint state size n
  int nu() const { return nu_; }  ///< joint input size, the sum of all k_i
  int state_dim(int i) const { return state_dims_[i]; }
  int input_dim(int i) const { return input_dims_[i]; }
  int state_offset(int i) const { return state_offsets_[i]; }
  int input_offset(int i) const { return input_offsets_[i]; }

  bool operator==(const GameDims& other) const {
    return state_dims_ == other.state_dims_ && input_dims_ == other.input_dims_;
  }
  bool operator!=(const GameDims& other) const { return !(*this == other); }

 private:
  std::vector<int> state_dims_, input_dims_, state_offsets_, input_offsets_;
  int nx_{0}, nu_{0};
};

}  // namespace flinq
