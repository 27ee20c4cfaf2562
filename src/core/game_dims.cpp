// SPDX-License-Identifier: BSD-3-Clause
#include "flinq/core/game_dims.hpp"

#include <utility>

#include "flinq/core/check.hpp"

namespace flinq {

GameDims::GameDims(std::vector<int> state_dims, std::vector<int> input_dims)
    : state_dims_(std::move(state_dims)), input_dims_(std::move(input_dims)) {
  FLINQ_THROW_UNLESS(!state_dims_.empty(), "a game needs at least one player");
  FLINQ_THROW_UNLESS(state_dims_.size() == input_dims_.size(),
                     "state_dims has " << state_dims_.size() << " players but input_dims has "
                                       << input_dims_.size());
  for (int i = 0; i < num_players(); ++i) {
    FLINQ_THROW_UNLESS(state_dims_[i] >= 0,
                       "player " << i << ": state dimension must be >= 0, got " << state_dims_[i]);
    FLINQ_THROW_UNLESS(input_dims_[i] > 0,
                       "player " << i << ": input dimension must be > 0, got " << input_dims_[i]);
    state_offsets_.push_back(nx_);
    input_offsets_.push_back(nu_);
    nx_ += state_dims_[i];
    nu_ += input_dims_[i];
  }
  FLINQ_THROW_UNLESS(nx_ > 0, "the joint state dimension must be positive");
}

}  // namespace flinq
