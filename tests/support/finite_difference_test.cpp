// SPDX-License-Identifier: BSD-3-Clause
// The per-block finite-difference comparison: exact derivatives pass, and an error far below
// the largest entry of the matrix but above the differencing error of its block fails.
#include "support/finite_difference.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

namespace flinq {
namespace {

using testing::CentralDifferences;
using testing::InputBlocks;
using testing::MatchesPerBlock;
using testing::StateBlocks;

// Three "players" of 2, 1 and 3 entries: large own blocks, cross blocks of order 1e-3.
const GameDims kDims({2, 1, 3}, {1, 1, 1});

Vector Field(const Vector& x) {
  Vector y(6);
  for (int r = 0; r < 6; ++r) y(r) = 100.0 * std::sin(x(r)) + 40.0 * x(r) * x(r);
  y(0) += 1e-3 * std::cos(x(4));
  y(5) += 2e-3 * x(0) * x(1);
  return y;
}

Matrix FieldJacobian(const Vector& x) {
  Matrix J = Matrix::Zero(6, 6);
  for (int r = 0; r < 6; ++r) J(r, r) = 100.0 * std::cos(x(r)) + 80.0 * x(r);
  J(0, 4) = -1e-3 * std::sin(x(4));
  J(5, 0) = 2e-3 * x(1);
  J(5, 1) = 2e-3 * x(0);
  return J;
}

Vector Point() {
  Vector x(6);
  x << 0.3, -1.2, 2.0, 0.7, -0.4, 1.9;
  return x;
}

TEST(FiniteDifferencePerBlock, ExactJacobianPasses) {
  const Vector x = Point();
  EXPECT_TRUE(MatchesPerBlock(FieldJacobian(x), CentralDifferences(Field, x), StateBlocks(kDims),
                              StateBlocks(kDims)));
}

TEST(FiniteDifferencePerBlock, SmallErrorInACrossBlockFails) {
  const Vector x = Point();
  Matrix wrong = FieldJacobian(x);
  wrong(5, 0) += 1e-5;  // relative to the matrix's largest entry (≈ 170): 6e-8
  EXPECT_LT(testing::RelativeError(wrong, testing::NumericalJacobian(Field, x)), 1e-6)
      << "the whole-matrix comparison at the models' old tolerance does not see it";
  const ::testing::AssertionResult result =
      MatchesPerBlock(wrong, CentralDifferences(Field, x), StateBlocks(kDims), StateBlocks(kDims));
  ASSERT_FALSE(result);
  EXPECT_NE(std::string(result.message()).find("block (2, 0)"), std::string::npos)
      << result.message();
  EXPECT_EQ(std::string(result.message()).find("block (0, 0)"), std::string::npos);
}

TEST(FiniteDifferencePerBlock, GradientOfAScalarFunction) {
  const Vector x = Point();
  const auto energy = [](const Vector& v) { return 0.5 * v.squaredNorm() + 1e-4 * v(2) * v(3); };
  Vector gradient = x;
  gradient(2) += 1e-4 * x(3);
  gradient(3) += 1e-4 * x(2);
  const auto fd = CentralDifferences(energy, x);
  EXPECT_TRUE(MatchesPerBlock(gradient, fd, StateBlocks(kDims), {1}));
  gradient(2) += 1e-6;  // the costs' old whole-vector tolerance was 1e-5
  EXPECT_LT(testing::RelativeError(gradient, testing::NumericalGradient(energy, x)), 1e-5);
  EXPECT_FALSE(MatchesPerBlock(gradient, fd, StateBlocks(kDims), {1}));
}

TEST(FiniteDifferencePerBlock, CancellationCountsTheRoundingOfTheLargestEntry) {
  // (cos θ, sin θ)/r of θ = atan2(y, x) at θ = π/2: cos θ ≈ 6e-17 carries θ's rounding.
  const auto polar = [](const Vector& v) {
    const double theta = std::atan2(v(1), v(0)), r = std::hypot(v(0), v(1));
    Vector out(2);
    out << std::cos(theta) / r, std::sin(theta) / r;
    return out;
  };
  Vector v(2);
  v << 8.0 * std::cos(0.5 * kPi), 8.0;
  // (x, y)/r²: ∂/∂x = (1/r² − 2x²/r⁴, −2xy/r⁴), ∂/∂y = (−2xy/r⁴, 1/r² − 2y²/r⁴).
  const double r2 = v.squaredNorm();
  Matrix exact(2, 2);
  exact << 1.0 / r2 - 2.0 * v(0) * v(0) / (r2 * r2), -2.0 * v(0) * v(1) / (r2 * r2),
      -2.0 * v(0) * v(1) / (r2 * r2), 1.0 / r2 - 2.0 * v(1) * v(1) / (r2 * r2);
  const auto largest = CentralDifferences(polar, v, testing::Rounding::kOfLargestEntry);
  const auto own = CentralDifferences(polar, v);
  EXPECT_TRUE((largest.error.array() >= own.error.array()).all());
  EXPECT_GT(largest.error(0, 0), 10.0 * own.error(0, 0));  // row 0 is ~1e-17, row 1 is 1/8
  EXPECT_TRUE(MatchesPerBlock(exact, largest, {1, 1}, {1, 1}));
}

TEST(FiniteDifferencePerBlock, MismatchedPartitionFails) {
  const Vector x = Point();
  const auto fd = CentralDifferences(Field, x);
  EXPECT_FALSE(MatchesPerBlock(FieldJacobian(x), fd, InputBlocks(kDims), StateBlocks(kDims)));
  EXPECT_FALSE(MatchesPerBlock(FieldJacobian(x).leftCols(5), fd, StateBlocks(kDims), {2, 1, 2}));
}

}  // namespace
}  // namespace flinq
