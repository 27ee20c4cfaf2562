// SPDX-License-Identifier: BSD-3-Clause
#include "flinq/core/jacobian_sparsity.hpp"

#include "flinq/core/check.hpp"

namespace flinq {

JacobianSparsity JacobianSparsity::Dense(const GameDims& dims) {
  const int n = dims.num_players();
  return JacobianSparsity{{dims.nx()}, std::vector<int>(n, 0), std::vector<int>(n, dims.nx())};
}

JacobianSparsity JacobianSparsity::PerPlayer(const GameDims& dims) {
  JacobianSparsity sparsity;
  for (int j = 0; j < dims.num_players(); ++j) {
    if (dims.state_dim(j) > 0) sparsity.a_blocks.push_back(dims.state_dim(j));
    sparsity.b_row_offset.push_back(dims.state_offset(j));
    sparsity.b_row_count.push_back(dims.state_dim(j));
  }
  return sparsity;
}

void JacobianSparsity::Validate(const GameDims& dims) const {
  int total = 0;
  for (int size : a_blocks) {
    FLINQ_THROW_UNLESS(size > 0, "sparsity: A block sizes must be positive, got " << size);
    total += size;
  }
  FLINQ_THROW_UNLESS(total == dims.nx(),
                     "sparsity: A blocks sum to " << total << ", the state has " << dims.nx());
  const int n = dims.num_players();
  FLINQ_THROW_UNLESS(static_cast<int>(b_row_offset.size()) == n &&
                         static_cast<int>(b_row_count.size()) == n,
                     "sparsity: B row ranges must be given for each of the " << n << " players");
  for (int j = 0; j < n; ++j) {
    FLINQ_THROW_UNLESS(b_row_offset[j] >= 0 && b_row_count[j] >= 0 &&
                           b_row_offset[j] + b_row_count[j] <= dims.nx(),
                       "sparsity: player " << j << "'s B rows [" << b_row_offset[j] << ", "
                                           << b_row_offset[j] + b_row_count[j]
                                           << ") leave the state of size " << dims.nx());
  }
}

}  // namespace flinq
