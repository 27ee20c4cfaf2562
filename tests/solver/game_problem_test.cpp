// SPDX-License-Identifier: BSD-3-Clause
// The game problem's operations against step-by-step statements of their definitions: the
// feedback rollout from a given x0, each player's cost, the Jacobians (once for linear
// dynamics), the players' quadratics, admissibility, and no heap use once the data exists.
#include "flinq/solver/game_problem.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <tuple>

#include "flinq/flat/flat_game.hpp"
#include "support/alloc_counter.hpp"
#include "support/games.hpp"
#include "support/random.hpp"

namespace flinq {
namespace {

using testing::UniformMatrix;
using testing::UniformVector;

/// A trajectory of random states and inputs about the problem's x0 (not a rollout).
Trajectory RandomTrajectory(const GameProblem& problem, std::mt19937& rng) {
  const GameDims& d = problem.dims();
  Trajectory t(d.nx(), d.nu(), problem.horizon);
  for (int k = 0; k <= problem.horizon; ++k) {
    t.states.col(k) = problem.initial_state + UniformVector(rng, d.nx(), -0.5, 0.5);
  }
  t.controls = UniformMatrix(rng, d.nu(), problem.horizon, -1.0, 1.0);
  return t;
}

FeedbackStrategy RandomStrategy(const GameProblem& problem, std::mt19937& rng) {
  const GameDims& d = problem.dims();
  FeedbackStrategy strategy(d.nx(), d.nu(), problem.horizon);
  for (Matrix& P : strategy.P) P = UniformMatrix(rng, d.nu(), d.nx(), -0.2, 0.2);
  strategy.alpha = UniformMatrix(rng, d.nu(), problem.horizon, -1.0, 1.0);
  return strategy;
}

TEST(GameProblemRollout, FollowsTheFeedbackStrategyFromTheGivenInitialState) {
  const auto problem = testing::TwoUnicyclesSwapping();
  std::mt19937 rng(11);
  const Trajectory reference = RandomTrajectory(*problem, rng);
  const FeedbackStrategy strategy = RandomStrategy(*problem, rng);
  const Vector x0 = problem->initial_state + UniformVector(rng, problem->dims().nx(), -1.0, 1.0);
  const double step = 0.3;
  GameData data = problem->CreateData();
  Trajectory out(problem->dims().nx(), problem->dims().nu(), problem->horizon);
  ASSERT_TRUE(problem->Rollout(x0, reference, strategy, step, out, data));

  auto dynamics_data = problem->dynamics->CreateData();
  Vector x = x0, x_next(x0.size());
  EXPECT_EQ(out.states.col(0), x0);
  for (int k = 0; k < problem->horizon; ++k) {
    const Vector dx = x - reference.states.col(k);
    const Vector u = reference.controls.col(k) - strategy.P[k] * dx - step * strategy.alpha.col(k);
    EXPECT_LE((out.controls.col(k) - u).cwiseAbs().maxCoeff(), 1e-12) << "step " << k;
    problem->dynamics->Step(x, u, x_next, *dynamics_data);
    x = x_next;
    EXPECT_LE((out.states.col(k + 1) - x).cwiseAbs().maxCoeff(), 1e-10) << "step " << k + 1;
  }
}

TEST(GameProblemRollout, ReportsANonFiniteInput) {
  const auto problem = testing::TwoUnicyclesSwapping();
  std::mt19937 rng(12);
  const Trajectory reference = RandomTrajectory(*problem, rng);
  FeedbackStrategy strategy = RandomStrategy(*problem, rng);
  strategy.alpha(1, problem->horizon - 1) = std::numeric_limits<double>::quiet_NaN();
  GameData data = problem->CreateData();
  Trajectory out = reference;
  EXPECT_FALSE(problem->Rollout(problem->initial_state, reference, strategy, 1.0, out, data));
  // 0·NaN is NaN: a zero step does not hide a non-finite α.
  EXPECT_FALSE(problem->Rollout(problem->initial_state, reference, strategy, 0.0, out, data));
}

TEST(GameProblemCost, SumsEveryStageCostAndTheTerminalCost) {
  const auto problem = testing::TwoUnicyclesSwapping();
  std::mt19937 rng(13);
  const Trajectory t = RandomTrajectory(*problem, rng);
  GameData data = problem->CreateData();
  Vector costs(problem->dims().num_players());
  problem->Costs(t, costs, data);
  for (int i = 0; i < problem->dims().num_players(); ++i) {
    auto cost_data = problem->costs[i]->CreateData();
    double expected = 0.0;
    for (int k = 0; k < problem->horizon; ++k) {
      expected += problem->costs[i]->StageCost(problem->time(k), t.states.col(k),
                                               t.controls.col(k), *cost_data);
    }
    expected += problem->costs[i]->TerminalCost(problem->time(problem->horizon),
                                                t.states.col(problem->horizon), *cost_data);
    EXPECT_NEAR(costs(i), expected, 1e-12 * std::abs(expected)) << "player " << i;
    EXPECT_EQ(problem->Cost(i, t, data), costs(i));
  }
}

/// Every stage's A and B equal the dynamics' own Linearize at that step.
void ExpectJacobiansAlong(const GameProblem& problem, const Trajectory& t, const LqGame& game) {
  const GameDims& d = problem.dims();
  auto data = problem.dynamics->CreateData();
  Matrix A = Matrix::Zero(d.nx(), d.nx()), B = Matrix::Zero(d.nx(), d.nu());
  for (int k = 0; k < problem.horizon; ++k) {
    problem.dynamics->Linearize(t.states.col(k), t.controls.col(k), A, B, *data);
    EXPECT_EQ(game.stages[k].A, A) << "step " << k;
    EXPECT_EQ(game.stages[k].B, B) << "step " << k;
  }
}

TEST(GameProblemLinearize, NonlinearDynamicsAtEveryStepOfEveryTrajectory) {
  const auto problem = testing::TwoUnicyclesSwapping();
  ASSERT_FALSE(problem->dynamics->is_linear());
  std::mt19937 rng(14);
  GameData data = problem->CreateData();
  LqGame game(problem->dims(), problem->horizon);
  for (int trial = 0; trial < 2; ++trial) {
    const Trajectory t = RandomTrajectory(*problem, rng);
    EXPECT_TRUE(problem->Linearize(t, game, data));
    ExpectJacobiansAlong(*problem, t, game);
  }
}

TEST(GameProblemLinearize, LinearDynamicsOncePerData) {
  const auto problem = testing::LinearQuadraticGame(12);
  ASSERT_TRUE(problem->dynamics->is_linear());
  std::mt19937 rng(15);
  const Trajectory t = RandomTrajectory(*problem, rng);
  GameData data = problem->CreateData();
  LqGame game(problem->dims(), problem->horizon);
  EXPECT_TRUE(problem->Linearize(t, game, data));
  ExpectJacobiansAlong(*problem, t, game);
  // A marked entry survives a second call with this data: nothing is written again.
  game.stages[5].A(0, 0) = 42.0;
  EXPECT_FALSE(problem->Linearize(RandomTrajectory(*problem, rng), game, data));
  EXPECT_EQ(game.stages[5].A(0, 0), 42.0);
  GameData fresh = problem->CreateData();
  EXPECT_TRUE(problem->Linearize(t, game, fresh));
  ExpectJacobiansAlong(*problem, t, game);
}

TEST(GameProblemLinearize, IntoAnyStorageTheCallerNames) {
  const auto problem = testing::TwoUnicyclesSwapping();
  const GameDims& d = problem->dims();
  std::mt19937 rng(16);
  const Trajectory t = RandomTrajectory(*problem, rng);
  std::vector<Matrix> A(problem->horizon, Matrix::Zero(d.nx(), d.nx()));
  std::vector<Matrix> B(problem->horizon, Matrix::Zero(d.nx(), d.nu()));
  GameData data = problem->CreateData();
  problem->Linearize(t, [&](int k) { return std::tie(A[k], B[k]); }, data);
  LqGame game(d, problem->horizon);
  for (int k = 0; k < problem->horizon; ++k) {
    game.stages[k].A = A[k];
    game.stages[k].B = B[k];
  }
  ExpectJacobiansAlong(*problem, t, game);
}

TEST(GameProblemQuadraticize, EveryPlayersStageAndTerminalQuadratic) {
  const auto problem = testing::TwoUnicyclesSwapping();
  const GameDims& d = problem->dims();
  const int K = problem->horizon;
  std::mt19937 rng(17);
  const Trajectory t = RandomTrajectory(*problem, rng);
  GameData data = problem->CreateData();
  LqGame game(d, K);
  problem->Quadraticize(t, game, data);
  for (int i = 0; i < d.num_players(); ++i) {
    auto cost_data = problem->costs[i]->CreateData();
    StageQuadratic q(d);
    for (int k = 0; k < K; k += 7) {
      problem->costs[i]->QuadraticizeStage(problem->time(k), t.states.col(k), t.controls.col(k),
                                           q, *cost_data);
      const StageQuadratic& got = game.stages[k].costs[i];
      EXPECT_EQ(got.Q, q.Q) << "player " << i << " step " << k;
      EXPECT_EQ(got.l, q.l) << "player " << i << " step " << k;
      for (int j = 0; j < d.num_players(); ++j) {
        EXPECT_EQ(got.R[j], q.R[j]);
        EXPECT_EQ(got.r[j], q.r[j]);
        EXPECT_EQ(got.H[j], q.H[j]);
      }
    }
    Matrix Q = Matrix::Zero(d.nx(), d.nx());
    Vector l = Vector::Zero(d.nx());
    problem->costs[i]->QuadraticizeTerminal(problem->time(K), t.states.col(K), Q, l, *cost_data);
    EXPECT_EQ(game.terminal[i].Q, Q) << "player " << i;
    EXPECT_EQ(game.terminal[i].l, l) << "player " << i;
  }
}

TEST(GameProblemAdmissible, NamesTheFirstSingularStep) {
  const FlatGame flat = MakeTransformedFlatGame(*testing::TwoUnicyclesSwapping(), false);
  const GameProblem& problem = *flat.problem;
  const GameDims& d = problem.dims();
  Trajectory t(d.nx(), d.nu(), problem.horizon);
  for (int k = 0; k <= problem.horizon; ++k) t.states.col(k) = problem.initial_state;
  EXPECT_TRUE(problem.Admissible(t));
  std::string reason;
  EXPECT_TRUE(problem.Admissible(t, &reason));
  t.states.col(4).setZero();  // every player at rest: the flat map is singular
  t.states.col(9).setZero();
  std::string why_at_4;
  ASSERT_FALSE(problem.dynamics->IsAdmissible(t.states.col(4), &why_at_4));
  EXPECT_FALSE(problem.Admissible(t));
  EXPECT_FALSE(problem.Admissible(t, &reason));
  EXPECT_EQ(reason, "step 4, " + why_at_4);
}

TEST(GameProblemNoAllocation, OperationsOnceTheDataExists) {
  if (!testing::AllocationCountingEnabled()) GTEST_SKIP() << "allocation counting unavailable";
  const std::shared_ptr<const GameProblem> baseline = testing::TwoUnicyclesSwapping();
  const FlatGame flat = MakeTransformedFlatGame(*baseline, false);
  for (const GameProblem* problem : {baseline.get(), flat.problem.get()}) {
    const GameDims& d = problem->dims();
    std::mt19937 rng(18);
    Trajectory reference(d.nx(), d.nu(), problem->horizon);
    for (int k = 0; k <= problem->horizon; ++k) reference.states.col(k) = problem->initial_state;
    const FeedbackStrategy strategy = RandomStrategy(*problem, rng);
    GameData data = problem->CreateData();
    Trajectory out = reference;
    LqGame game(d, problem->horizon);
    Vector costs(d.num_players());
    const std::size_t before = testing::AllocationCount();
    problem->Rollout(problem->initial_state, reference, strategy, 0.1, out, data);
    problem->Costs(out, costs, data);
    problem->Linearize(out, game, data);
    problem->Quadraticize(out, game, data);
    problem->Admissible(out);
    EXPECT_EQ(testing::AllocationCount(), before);
  }
}

}  // namespace
}  // namespace flinq
