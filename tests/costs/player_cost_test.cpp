// SPDX-License-Identifier: BSD-3-Clause
#include "flinq/costs/player_cost.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "flinq/core/check.hpp"
#include "flinq/costs/basic_terms.hpp"
#include "flinq/costs/geometric_terms.hpp"
#include "support/alloc_counter.hpp"
#include "support/expect_invalid.hpp"
#include "support/finite_difference.hpp"
#include "support/random.hpp"

namespace flinq {
namespace {

using testing::ExpectInvalid;

using testing::CentralDifferences;
using testing::EntryBlocks;
using testing::MatchesPerBlock;
using testing::RelativeError;
using testing::StateBlocks;
using testing::UniformVector;

constexpr double kT = 0.3;

// Player 0 is a 4-D unicycle (p_x, p_y, θ, v), player 1 a 6-D car with position (4, 5).
GameDims Dims() { return GameDims({4, 6}, {2, 2}); }

struct Fixture {
  std::shared_ptr<const CostTerm> goal = std::make_shared<QuadraticCost>(
      "goal", 1.5, std::vector<int>{0, 1}, std::vector<double>{3.0, -1.0});
  std::shared_ptr<const CostTerm> speed =
      std::make_shared<SemiquadraticCost>("max speed", 2.0, 3, 1.0, Side::kAbove);
  std::shared_ptr<const CostTerm> proximity = std::make_shared<ProximityCost>(
      "proximity", 4.0, PositionDims{0, 1}, PositionDims{4, 5}, 2.0);
  std::shared_ptr<const CostTerm> lane = std::make_shared<LaneCenterCost>(
      "lane", 0.7,
      std::make_shared<const Polyline2>(std::vector<Point2>{Point2(-10, 0.5), Point2(10, -0.5)}),
      PositionDims{0, 1});
  std::shared_ptr<const CostTerm> effort =
      std::make_shared<QuadraticCost>("effort", 0.5, std::vector<int>{0, 1});
  std::shared_ptr<const CostTerm> other_steering =
      std::make_shared<SemiquadraticCost>("other steering", 0.3, 1, 0.2, Side::kAbove);
  std::shared_ptr<const CostTerm> other_norm =
      std::make_shared<QuadraticNormCost>("other norm", 0.4, 0, 1, 0.5);

  PlayerCost cost{Dims()};

  Fixture() {
    cost.AddStateTerm(goal).AddStateTerm(speed).AddStateTerm(proximity).AddStateTerm(lane);
    cost.AddControlTerm(0, effort).AddControlTerm(1, other_steering).AddControlTerm(1, other_norm);
  }

  // A random point where every one-sided term is active and away from its kink.
  static void Sample(std::mt19937& rng, Vector& x, Vector& u) {
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    x = UniformVector(rng, 10, -2.0, 2.0);
    x(3) = 1.5 + unit(rng);
    const double angle = 2.0 * 3.14159265358979 * unit(rng);
    x(4) = x(0) + 1.2 * std::cos(angle);
    x(5) = x(1) + 1.2 * std::sin(angle);
    u = UniformVector(rng, 4, -1.0, 1.0);
    u(3) = 0.6 + unit(rng);
  }
};

TEST(StageQuadratic, IsSizedFromTheGame) {
  const GameDims dims({4, 6, 3}, {2, 3, 1});
  StageQuadratic q(dims);
  EXPECT_EQ(q.Q.rows(), 13);
  EXPECT_EQ(q.Q.cols(), 13);
  EXPECT_EQ(q.l.size(), 13);
  ASSERT_EQ(q.R.size(), 3u);
  ASSERT_EQ(q.r.size(), 3u);
  ASSERT_EQ(q.H.size(), 3u);
  for (int j = 0; j < 3; ++j) {
    EXPECT_EQ(q.R[j].rows(), dims.input_dim(j));
    EXPECT_EQ(q.R[j].cols(), dims.input_dim(j));
    EXPECT_EQ(q.r[j].size(), dims.input_dim(j));
    EXPECT_EQ(q.H[j].rows(), dims.input_dim(j));
    EXPECT_EQ(q.H[j].cols(), 13);
    EXPECT_TRUE(q.R[j].isZero(0.0) && q.r[j].isZero(0.0) && q.H[j].isZero(0.0));
  }
  EXPECT_TRUE(q.Q.isZero(0.0) && q.l.isZero(0.0));
  q.Q.setOnes();
  q.l.setOnes();
  q.R[1].setOnes();
  q.r[2].setOnes();
  q.H[0].setOnes();
  q.SetZero();
  EXPECT_TRUE(q.Q.isZero(0.0) && q.l.isZero(0.0) && q.R[1].isZero(0.0) && q.r[2].isZero(0.0) &&
              q.H[0].isZero(0.0));
}

TEST(PlayerCost, StageCostIsTheSumOfTerms) {
  const Fixture f;
  std::mt19937 rng(42);
  for (int i = 0; i < 10; ++i) {
    Vector x, u;
    Fixture::Sample(rng, x, u);
    const double expected = f.goal->Evaluate(kT, x) + f.speed->Evaluate(kT, x) +
                            f.proximity->Evaluate(kT, x) + f.lane->Evaluate(kT, x) +
                            f.effort->Evaluate(kT, u.segment(0, 2)) +
                            f.other_steering->Evaluate(kT, u.segment(2, 2)) +
                            f.other_norm->Evaluate(kT, u.segment(2, 2));
    EXPECT_NEAR(f.cost.StageCost(kT, x, u), expected, 1e-12 * std::max(1.0, expected));
    // Every term contributes at these points.
    EXPECT_GT(f.speed->Evaluate(kT, x), 0.0);
    EXPECT_GT(f.proximity->Evaluate(kT, x), 0.0);
    EXPECT_GT(f.other_steering->Evaluate(kT, u.segment(2, 2)), 0.0);
  }
}

TEST(PlayerCost, QuadraticizeStageMatchesFiniteDifferences) {
  const Fixture f;
  const GameDims dims = Dims();
  std::mt19937 rng(43);
  for (int i = 0; i < 20; ++i) {
    Vector x, u;
    Fixture::Sample(rng, x, u);
    StageQuadratic q(dims);
    f.cost.QuadraticizeStage(kT, x, u, q);

    const auto l_at = [&](const Vector& xs) {
      StageQuadratic qs(dims);
      f.cost.QuadraticizeStage(kT, xs, u, qs);
      return Vector(qs.l);
    };
    const auto fd_l =
        CentralDifferences([&](const Vector& xs) { return f.cost.StageCost(kT, xs, u); }, x);
    EXPECT_TRUE(MatchesPerBlock(q.l, fd_l, StateBlocks(dims), {1})) << "l, point " << i;
    EXPECT_TRUE(
        MatchesPerBlock(q.Q, CentralDifferences(l_at, x), StateBlocks(dims), StateBlocks(dims)))
        << "Q, point " << i;

    for (int j = 0; j < 2; ++j) {
      const int offset = dims.input_offset(j), k = dims.input_dim(j);
      const auto with_uj = [&, offset, k](const Vector& uj) {
        Vector us = u;
        us.segment(offset, k) = uj;
        return us;
      };
      const auto r_at = [&, j](const Vector& uj) {
        StageQuadratic qs(dims);
        f.cost.QuadraticizeStage(kT, x, with_uj(uj), qs);
        return Vector(qs.r[j]);
      };
      const Vector uj = u.segment(offset, k);
      const auto fd_r = CentralDifferences(
          [&](const Vector& ujs) { return f.cost.StageCost(kT, x, with_uj(ujs)); }, uj);
      EXPECT_TRUE(MatchesPerBlock(q.r[j], fd_r, EntryBlocks(k), {1})) << "r of player " << j;
      EXPECT_TRUE(
          MatchesPerBlock(q.R[j], CentralDifferences(r_at, uj), EntryBlocks(k), EntryBlocks(k)))
          << "R of player " << j;
      EXPECT_TRUE(q.H[j].isZero(0.0)) << "player " << j;
      EXPECT_FALSE(q.r[j].isZero(0.0)) << "player " << j;
    }
  }
}

TEST(PlayerCost, QuadraticizeStageOverwritesAReusedOutput) {
  const Fixture f;
  std::mt19937 rng(44);
  Vector x1, u1, x2, u2;
  Fixture::Sample(rng, x1, u1);
  Fixture::Sample(rng, x2, u2);
  StageQuadratic reused(Dims()), fresh(Dims());
  f.cost.QuadraticizeStage(kT, x1, u1, reused);
  f.cost.QuadraticizeStage(kT, x2, u2, reused);
  f.cost.QuadraticizeStage(kT, x2, u2, fresh);
  EXPECT_TRUE(reused.Q == fresh.Q);
  EXPECT_TRUE(reused.l == fresh.l);
  for (int j = 0; j < 2; ++j) {
    EXPECT_TRUE(reused.R[j] == fresh.R[j]);
    EXPECT_TRUE(reused.r[j] == fresh.r[j]);
    EXPECT_TRUE(reused.H[j] == fresh.H[j]);
  }
}

TEST(PlayerCost, ReadsInputFlags) {
  const Fixture f;
  EXPECT_TRUE(f.cost.ReadsInput(0));
  EXPECT_TRUE(f.cost.ReadsInput(1));

  PlayerCost own(Dims());
  own.AddStateTerm(f.goal);
  EXPECT_FALSE(own.ReadsInput(0));
  EXPECT_FALSE(own.ReadsInput(1));
  own.AddControlTerm(1, f.effort);
  EXPECT_FALSE(own.ReadsInput(0));
  EXPECT_TRUE(own.ReadsInput(1));
  EXPECT_FALSE(own.ReadsInput(2));
  EXPECT_FALSE(own.ReadsInput(-1));
  EXPECT_EQ(own.state_terms().size(), 1u);
  ASSERT_EQ(own.control_terms().size(), 1u);
  EXPECT_EQ(own.control_terms()[0].player, 1);
  EXPECT_EQ(own.control_terms()[0].term, f.effort);
  EXPECT_EQ(own.dims(), Dims());
  for (int e = -1; e <= Dims().nx(); ++e) {
    EXPECT_EQ(own.ReadsState(e), f.goal->Reads(e)) << "state entry " << e;
  }

  // The blocks of a player whose input is not read stay zero.
  std::mt19937 rng(45);
  Vector x, u;
  Fixture::Sample(rng, x, u);
  StageQuadratic q(Dims());
  own.QuadraticizeStage(kT, x, u, q);
  EXPECT_TRUE(q.R[0].isZero(0.0) && q.r[0].isZero(0.0) && q.H[0].isZero(0.0));
  EXPECT_FALSE(q.r[1].isZero(0.0));
}

TEST(PlayerCost, TerminalCostExcludesControlTerms) {
  const Fixture f;
  const GameDims dims = Dims();
  std::mt19937 rng(46);
  for (int i = 0; i < 10; ++i) {
    Vector x, u;
    Fixture::Sample(rng, x, u);
    const double expected = f.goal->Evaluate(kT, x) + f.speed->Evaluate(kT, x) +
                            f.proximity->Evaluate(kT, x) + f.lane->Evaluate(kT, x);
    EXPECT_NEAR(f.cost.TerminalCost(kT, x), expected, 1e-12 * std::max(1.0, expected));
    EXPECT_GT(f.cost.StageCost(kT, x, u), f.cost.TerminalCost(kT, x));

    Matrix Q = Matrix::Constant(10, 10, 7.0);
    Vector l = Vector::Constant(10, -3.0);
    f.cost.QuadraticizeTerminal(kT, x, Q, l);
    StageQuadratic stage(dims);
    f.cost.QuadraticizeStage(kT, x, u, stage);
    EXPECT_LT(RelativeError(Q, stage.Q), 1e-14);
    EXPECT_LT(RelativeError(l, stage.l), 1e-14);
    const auto fd_l =
        CentralDifferences([&](const Vector& xs) { return f.cost.TerminalCost(kT, xs); }, x);
    EXPECT_TRUE(MatchesPerBlock(l, fd_l, StateBlocks(dims), {1}));
  }
}

TEST(PlayerCost, EvaluationDoesNotAllocate) {
  if (!testing::AllocationCountingEnabled()) GTEST_SKIP() << "allocation counting unavailable";
  const Fixture f;
  std::mt19937 rng(47);
  Vector x, u;
  Fixture::Sample(rng, x, u);
  StageQuadratic q(Dims());
  Matrix Q = Matrix::Zero(10, 10);
  Vector l = Vector::Zero(10);
  const std::size_t before = testing::AllocationCount();
  double sum = f.cost.StageCost(kT, x, u) + f.cost.TerminalCost(kT, x);
  f.cost.QuadraticizeStage(kT, x, u, q);
  f.cost.QuadraticizeTerminal(kT, x, Q, l);
  const std::size_t after = testing::AllocationCount();
  EXPECT_EQ(after, before);
  EXPECT_GT(sum, 0.0);
}

// A term that depends on the start reads it from the data that Start wrote: the cost started
// at x0 is the cost whose term was given x0's projection, and a restart moves it.
TEST(PlayerCost, StartFixesTheStartParametersInTheData) {
  const auto route =
      std::make_shared<const Polyline2>(std::vector<Point2>{Point2(-10, 0), Point2(10, 0)});
  const auto progress = [&](std::optional<double> s0) {
    PlayerCost cost(Dims());
    cost.AddStateTerm(std::make_shared<RouteProgressCost>("progress", 2.0, route,
                                                          PositionDims{0, 1}, 3.0, s0));
    cost.AddStateTerm(std::make_shared<QuadraticCost>("speed", 1.0, std::vector<int>{3}));
    return cost;
  };
  const PlayerCost from_start = progress(std::nullopt);
  std::mt19937 rng(7);
  const Vector x0 = UniformVector(rng, 10, -2.0, 2.0);
  const Vector x = UniformVector(rng, 10, -2.0, 2.0), u = UniformVector(rng, 4, -1.0, 1.0);
  auto data = from_start.CreateData();
  from_start.Start(x0, *data);
  const PlayerCost given = progress(x0(0) + 10.0);  // the projection's arc length
  EXPECT_NEAR(from_start.StageCost(kT, x, u, *data), given.StageCost(kT, x, u), 1e-12);
  EXPECT_NEAR(from_start.TerminalCost(kT, x, *data), given.TerminalCost(kT, x), 1e-12);
  StageQuadratic q(Dims()), expected(Dims());
  from_start.QuadraticizeStage(kT, x, u, q, *data);
  given.QuadraticizeStage(kT, x, u, expected);
  EXPECT_LT((q.l - expected.l).norm(), 1e-12);
  Vector moved = x0;
  moved(0) += 1.0;
  const double before = from_start.StageCost(kT, x, u, *data);
  from_start.Start(moved, *data);
  EXPECT_GT(std::abs(from_start.StageCost(kT, x, u, *data) - before), 1e-6);
  // Without data the term has no start.
  EXPECT_TRUE(std::isnan(from_start.StageCost(kT, x, u)));
}

TEST(PlayerCost, RejectsInvalidTerms) {
  const Fixture f;
  PlayerCost cost(Dims());
  ExpectInvalid([&] { cost.AddStateTerm(nullptr); }, "null");
  ExpectInvalid([&] { cost.AddControlTerm(0, nullptr); }, "null");
  ExpectInvalid([&] { cost.AddControlTerm(2, f.effort); },
                std::vector<std::string>{"'effort'", "player 2"});
  ExpectInvalid([&] { cost.AddControlTerm(-1, f.effort); },
                std::vector<std::string>{"'effort'", "player -1"});
  const auto wide = std::make_shared<QuadraticCost>("wide", 1.0, std::vector<int>{2});
  ExpectInvalid([&] { cost.AddControlTerm(0, wide); },
                std::vector<std::string>{"'wide'", "reads 3", "k = 2"});
  const auto far = std::make_shared<QuadraticCost>("far", 1.0, std::vector<int>{10});
  ExpectInvalid([&] { cost.AddStateTerm(far); },
                std::vector<std::string>{"'far'", "reads 11", "nx = 10"});
  EXPECT_TRUE(cost.state_terms().empty());
  EXPECT_TRUE(cost.control_terms().empty());
  EXPECT_FALSE(cost.ReadsInput(0));
  EXPECT_NO_THROW(
      cost.AddStateTerm(std::make_shared<QuadraticCost>("last", 1.0, std::vector<int>{9})));
}

}  // namespace
}  // namespace flinq
