// SPDX-License-Identifier: BSD-3-Clause
#include "flinq/core/game_dims.hpp"

#include <gtest/gtest.h>

#include "flinq/core/check.hpp"

namespace flinq {
namespace {

TEST(GameDims, OffsetsStackPlayersInOrder) {
  const GameDims dims({6, 6, 4}, {2, 2, 2});
  EXPECT_EQ(dims.num_players(), 3);
  EXPECT_EQ(dims.nx(), 16);
  EXPECT_EQ(dims.nu(), 6);
  EXPECT_EQ(dims.state_offset(2), 12);
  EXPECT_EQ(dims.input_offset(1), 2);
  EXPECT_EQ(dims.state_dim(2), 4);
  EXPECT_EQ(dims, GameDims({6, 6, 4}, {2, 2, 2}));
  EXPECT_NE(dims, GameDims({6, 6, 4}, {2, 2, 1}));
}

TEST(GameDims, RejectsInvalidSizes) {
  EXPECT_THROW(GameDims({}, {}), InvalidArgument);
  EXPECT_THROW(GameDims({2}, {1, 1}), InvalidArgument);
  EXPECT_THROW(GameDims({2}, {0}), InvalidArgument);
  EXPECT_THROW(GameDims({-1}, {1}), InvalidArgument);
  EXPECT_THROW(GameDims({0}, {1}), InvalidArgument);
}

}  // namespace
}  // namespace flinq
