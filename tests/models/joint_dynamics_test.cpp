// SPDX-License-Identifier: BSD-3-Clause
// The joint step map of independent players: layout, block structure, and validation.
#include "flinq/models/joint_dynamics.hpp"

#include <gtest/gtest.h>

#include <limits>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "flinq/core/check.hpp"
#include "flinq/models/car_6d.hpp"
#include "flinq/models/linear_dynamics.hpp"
#include "flinq/models/unicycle_4d.hpp"
#include "support/alloc_counter.hpp"
#include "support/expect_invalid.hpp"
#include "support/finite_difference.hpp"
#include "support/random.hpp"
#include "support/sparsity.hpp"

namespace flinq {
namespace {

using testing::CentralDifferences;
using testing::ExpectInvalid;
using testing::InputBlocks;
using testing::MatchesPerBlock;
using testing::StateBlocks;
using testing::UniformMatrix;
using testing::UniformVector;
using Players = std::vector<std::shared_ptr<const ControlAffineDynamics>>;

Players CarsAndUnicycle() {
  return {std::make_shared<Car6D>(4.0), std::make_shared<Car6D>(2.5),
          std::make_shared<Unicycle4D>()};
}

// A joint state with every car's steering angle well inside (−π/2, π/2).
Vector SampleJointState(std::mt19937& rng, const JointDynamics& dynamics) {
  Vector x = UniformVector(rng, dynamics.dims().nx(), -2.0, 2.0);
  for (int i = 0; i < dynamics.num_players(); ++i) {
    if (dynamics.player(i).name() == "Car6D") {
      x(dynamics.dims().state_offset(i) + Car6D::kPhi) = UniformVector(rng, 1, -1.0, 1.0)(0);
    }
  }
  return x;
}

class JointDynamicsTest : public ::testing::Test {
 protected:
  JointDynamics dynamics_{CarsAndUnicycle(), Discretization{0.1, Integrator::kRk4, 2}};
};

TEST_F(JointDynamicsTest, PositionsAreEachModelsOwnInTheJointState) {
  Matrix A = Matrix::Zero(4, 4), B = Matrix::Identity(4, 2);
  const auto velocities_first = std::make_shared<LinearDynamics>(
      LinearDynamics::Continuous(A, B).WithPosition(PositionDims{2, 3}));
  const JointDynamics joint({std::make_shared<Unicycle4D>(), velocities_first,
                             std::make_shared<LinearDynamics>(LinearDynamics::Continuous(A, B))},
                            Discretization{0.1, Integrator::kEuler, 1});
  ASSERT_TRUE(joint.position(0) && joint.position(1));
  EXPECT_EQ(joint.position(0)->x, Unicycle4D::kPx);
  EXPECT_EQ(joint.position(0)->y, Unicycle4D::kPy);
  EXPECT_EQ(joint.position(1)->x, 4 + 2);
  EXPECT_EQ(joint.position(1)->y, 4 + 3);
  EXPECT_FALSE(joint.position(2));
  const std::vector<PositionDims> all = PlayerPositions(joint);
  ASSERT_EQ(all.size(), 2u);
  EXPECT_EQ(all[1].x, 6);
  ExpectInvalid(
      [&] {
        LinearDynamics::Continuous(A, B).WithPosition(PositionDims{1, 1});
      },
      "position must be two distinct states of 4, got (1, 1)");
  ExpectInvalid(
      [&] {
        LinearDynamics::Continuous(A, B).WithPosition(PositionDims{3, 4});
      },
      "got (3, 4)");
}

TEST_F(JointDynamicsTest, StacksPlayerDimensions) {
  const GameDims& dims = dynamics_.dims();
  EXPECT_EQ(dims.num_players(), 3);
  EXPECT_EQ(dims.nx(), 16);
  EXPECT_EQ(dims.nu(), 6);
  EXPECT_EQ(dims.state_offset(0), 0);
  EXPECT_EQ(dims.state_offset(1), 6);
  EXPECT_EQ(dims.state_offset(2), 12);
  EXPECT_EQ(dims.input_offset(0), 0);
  EXPECT_EQ(dims.input_offset(1), 2);
  EXPECT_EQ(dims.input_offset(2), 4);
  EXPECT_EQ(dims.state_dim(2), 4);
  EXPECT_EQ(dynamics_.dt(), 0.1);
  EXPECT_EQ(dynamics_.discretization().substeps, 2);
  EXPECT_FALSE(dynamics_.is_linear());
}

TEST_F(JointDynamicsTest, StepIntegratesEachPlayerOnItsSegment) {
  const GameDims& dims = dynamics_.dims();
  auto data = dynamics_.CreateData();
  std::mt19937 rng(8);
  const Vector x = SampleJointState(rng, dynamics_);
  const Vector u = UniformVector(rng, dims.nu(), -1.0, 1.0);
  Vector x_next(dims.nx());
  dynamics_.Step(x, u, x_next, *data);
  for (int i = 0; i < dims.num_players(); ++i) {
    const ControlAffineDynamics& model = dynamics_.player(i);
    StepWorkspace ws(model.state_dim(), model.input_dim());
    Vector expected(model.state_dim());
    IntegrateStep(model, dynamics_.discretization(),
                  x.segment(dims.state_offset(i), dims.state_dim(i)),
                  u.segment(dims.input_offset(i), dims.input_dim(i)), expected, ws);
    EXPECT_EQ(x_next.segment(dims.state_offset(i), dims.state_dim(i)), expected) << "player " << i;
  }
}

TEST_F(JointDynamicsTest, LinearizeIsBlockStructuredAndMatchesFiniteDifferences) {
  const GameDims& dims = dynamics_.dims();
  auto data = dynamics_.CreateData();
  std::mt19937 rng(21);
  for (int p = 0; p < 5; ++p) {
    const Vector x = SampleJointState(rng, dynamics_);
    const Vector u = UniformVector(rng, dims.nu(), -1.0, 1.0);
    Matrix A = Matrix::Zero(dims.nx(), dims.nx());
    Matrix B = Matrix::Zero(dims.nx(), dims.nu());
    dynamics_.Linearize(x, u, A, B, *data);
    testing::ExpectWithinSparsity(dynamics_.sparsity(), dims, A, B);
    for (int i = 0; i < dims.num_players(); ++i) {
      for (int j = 0; j < dims.num_players(); ++j) {
        if (i == j) continue;
        EXPECT_TRUE(A.block(dims.state_offset(i), dims.state_offset(j), dims.state_dim(i),
                            dims.state_dim(j))
                        .isZero(0.0))
            << "A block (" << i << ", " << j << ")";
        EXPECT_TRUE(B.block(dims.state_offset(i), dims.input_offset(j), dims.state_dim(i),
                            dims.input_dim(j))
                        .isZero(0.0))
            << "B block (" << i << ", " << j << ")";
      }
    }
    const auto step_of_x = [&](const Vector& xs) {
      Vector x_next(dims.nx());
      dynamics_.Step(xs, u, x_next, *data);
      return x_next;
    };
    const auto step_of_u = [&](const Vector& us) {
      Vector x_next(dims.nx());
      dynamics_.Step(x, us, x_next, *data);
      return x_next;
    };
    EXPECT_TRUE(
        MatchesPerBlock(A, CentralDifferences(step_of_x, x), StateBlocks(dims), StateBlocks(dims)))
        << "A, point " << p;
    EXPECT_TRUE(
        MatchesPerBlock(B, CentralDifferences(step_of_u, u), StateBlocks(dims), InputBlocks(dims)))
        << "B, point " << p;
  }
}

TEST_F(JointDynamicsTest, StepAndLinearizeDoNotAllocate) {
  if (!testing::AllocationCountingEnabled()) GTEST_SKIP() << "allocation counting unavailable";
  const GameDims& dims = dynamics_.dims();
  auto data = dynamics_.CreateData();
  std::mt19937 rng(2);
  const Vector x = SampleJointState(rng, dynamics_);
  const Vector u = UniformVector(rng, dims.nu(), -1.0, 1.0);
  Vector x_next(dims.nx());
  Matrix A = Matrix::Zero(dims.nx(), dims.nx());
  Matrix B = Matrix::Zero(dims.nx(), dims.nu());
  const std::size_t before = testing::AllocationCount();
  dynamics_.Step(x, u, x_next, *data);
  dynamics_.Linearize(x, u, A, B, *data);
  EXPECT_EQ(testing::AllocationCount(), before);
}

TEST_F(JointDynamicsTest, IsAdmissibleRejectsNonFiniteState) {
  std::mt19937 rng(4);
  Vector x = SampleJointState(rng, dynamics_);
  EXPECT_TRUE(dynamics_.IsAdmissible(x));
  std::string reason;
  EXPECT_TRUE(dynamics_.IsAdmissible(x, &reason));
  x(dynamics_.dims().state_offset(1) + 2) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(dynamics_.IsAdmissible(x));
  EXPECT_FALSE(dynamics_.IsAdmissible(x, &reason));
  EXPECT_NE(reason.find("player 1"), std::string::npos) << reason;
}

TEST(JointDynamicsDiscreteTest, DiscreteLinearPlayerIsSteppedByItsPair) {
  std::mt19937 rng(31);
  const double dt = 0.2;
  const Matrix Ad = UniformMatrix(rng, 3, 3, -1.0, 1.0);
  const Matrix Bd = UniformMatrix(rng, 3, 2, -1.0, 1.0);
  const Players players = {std::make_shared<Unicycle4D>(),
                           std::make_shared<LinearDynamics>(LinearDynamics::Discrete(Ad, Bd, dt))};
  const JointDynamics dynamics(players, Discretization{dt, Integrator::kRk4, 3});
  const GameDims& dims = dynamics.dims();
  auto data = dynamics.CreateData();
  const Vector x = UniformVector(rng, dims.nx(), -1.0, 1.0);
  const Vector u = UniformVector(rng, dims.nu(), -1.0, 1.0);
  Vector x_next(dims.nx());
  dynamics.Step(x, u, x_next, *data);
  const Vector expected = Ad * x.segment(4, 3) + Bd * u.segment(2, 2);
  EXPECT_LT((x_next.segment(4, 3) - expected).cwiseAbs().maxCoeff(), 1e-15);

  Matrix A = Matrix::Zero(dims.nx(), dims.nx());
  Matrix B = Matrix::Zero(dims.nx(), dims.nu());
  dynamics.Linearize(x, u, A, B, *data);
  EXPECT_EQ(Matrix(A.block(4, 4, 3, 3)), Ad);
  EXPECT_EQ(Matrix(B.block(4, 2, 3, 2)), Bd);
  EXPECT_TRUE(B.block(4, 0, 3, 2).isZero(0.0));
  EXPECT_TRUE(B.block(0, 2, 4, 2).isZero(0.0));
  EXPECT_FALSE(dynamics.is_linear());  // the unicycle is not
}

TEST(JointDynamicsDiscreteTest, OnlyLinearPlayersMakeALinearGame) {
  const auto linear = std::make_shared<LinearDynamics>(
      LinearDynamics::Continuous(Matrix::Identity(2, 2), Matrix::Ones(2, 1)));
  EXPECT_TRUE(JointDynamics(Players{linear, linear}, Discretization{}).is_linear());
  EXPECT_FALSE(
      JointDynamics(Players{linear, std::make_shared<Unicycle4D>()}, Discretization{}).is_linear());
}

// Returns what() of the InvalidArgument thrown by constructing the dynamics, or "".
std::string ConstructionMessage(const Players& players, const Discretization& discretization) {
  try {
    const JointDynamics dynamics(players, discretization);
  } catch (const InvalidArgument& e) {
    return e.what();
  }
  return "";
}

TEST(JointDynamicsValidationTest, RejectsMismatchedDiscretePlayer) {
  const auto linear = std::make_shared<LinearDynamics>(
      LinearDynamics::Discrete(Matrix::Identity(2, 2), Matrix::Ones(2, 1), 0.1));
  const std::string message =
      ConstructionMessage({std::make_shared<Unicycle4D>(), linear}, Discretization{0.2});
  EXPECT_NE(message.find("player 1"), std::string::npos) << message;
  EXPECT_EQ(ConstructionMessage({linear}, Discretization{0.1}), "");
}

TEST(JointDynamicsValidationTest, RejectsEmptyNullAndInvalidDiscretization) {
  EXPECT_THROW(JointDynamics(Players{}, Discretization{}), InvalidArgument);
  EXPECT_THROW(JointDynamics(Players{std::make_shared<Unicycle4D>(), nullptr}, Discretization{}),
               InvalidArgument);
  EXPECT_NE(ConstructionMessage({nullptr}, Discretization{}).find("player 0"), std::string::npos);
  EXPECT_NE(ConstructionMessage(CarsAndUnicycle(), Discretization{-1.0}).find("dt"),
            std::string::npos);
  EXPECT_NE(ConstructionMessage(CarsAndUnicycle(), Discretization{0.1, Integrator::kEuler, 0})
                .find("substeps"),
            std::string::npos);
}

}  // namespace
}  // namespace flinq
