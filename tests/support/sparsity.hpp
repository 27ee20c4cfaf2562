// SPDX-License-Identifier: BSD-3-Clause
// Checks that step Jacobians have no nonzero outside the sparsity their dynamics declare.
#pragma once

#include <gtest/gtest.h>

#include "flinq/core/jacobian_sparsity.hpp"
#include "flinq/core/types.hpp"

namespace flinq::testing {

/// The LQ solver reads only the declared blocks, so an entry outside them would be lost.
inline void ExpectWithinSparsity(const JacobianSparsity& sparsity, const GameDims& dims,
                                 const Matrix& A, const Matrix& B) {
  sparsity.Validate(dims);
  Matrix outside_a = A;
  int offset = 0;
  for (int size : sparsity.a_blocks) {
    outside_a.block(offset, offset, size, size).setZero();
    offset += size;
  }
  EXPECT_TRUE(outside_a.isZero(0.0)) << "A has entries outside its declared diagonal blocks";
  Matrix outside_b = B;
  for (int j = 0; j < dims.num_players(); ++j) {
    outside_b
        .block(sparsity.b_row_offset[j], dims.input_offset(j), sparsity.b_row_count[j],
               dims.input_dim(j))
        .setZero();
  }
  EXPECT_TRUE(outside_b.isZero(0.0)) << "B has entries outside its declared rows";
}

}  // namespace flinq::testing
