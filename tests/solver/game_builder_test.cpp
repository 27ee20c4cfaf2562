// SPDX-License-Identifier: BSD-3-Clause
// GameBuilder assembles the same game as joint indices written by hand, and names the player
// at fault in its errors.
#include <gtest/gtest.h>

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "flinq/core/check.hpp"
#include "flinq/costs/basic_terms.hpp"
#include "flinq/models/linear_dynamics.hpp"
#include "flinq/models/unicycle_4d.hpp"
#include "flinq/solver/game_builder.hpp"
#include "flinq/solver/ilq_solver.hpp"
#include "support/games.hpp"

namespace flinq {
namespace {

// testing::LinearQuadraticGame, written with handles: each player's own indices only.
std::shared_ptr<GameProblem> BuiltLinearQuadraticGame() {
  Matrix A(2, 2), B(2, 1);
  A << 0.0, 1.0, 0.0, 0.0;
  B << 0.0, 1.0;
  auto model = std::make_shared<LinearDynamics>(LinearDynamics::Continuous(A, B));
  GameBuilder game(Discretization{0.1, Integrator::kEuler, 1}, 40);
  Vector x0(2);
  x0 << -1.0, 0.5;
  const PlayerHandle first = game.AddPlayer(model, x0);
  x0 << 2.0, 0.0;
  const PlayerHandle second = game.AddPlayer(model, x0);
  const PlayerHandle players[2] = {first, second};
  for (int i = 0; i < 2; ++i) {
    const PlayerHandle& me = players[i];
    const PlayerHandle& other = players[1 - i];
    game.AddStateTerm(me, std::make_shared<QuadraticCost>(
                              "track", 1.0 + i, std::vector<int>{me.state(0), me.state(1)},
                              std::vector<double>{1.0, 0.0}));
    game.AddStateTerm(me, std::make_shared<QuadraticCost>(
                              "other_position", 0.5, std::vector<int>{other.state(0)}, 0.5));
    game.AddControlTerm(me, std::make_shared<QuadraticCost>("effort", 0.3, std::vector<int>{0}));
  }
  return game.Build();
}

TEST(GameBuilder, BuildsTheGameWrittenWithJointIndices) {
  const std::shared_ptr<GameProblem> built = BuiltLinearQuadraticGame();
  const std::shared_ptr<GameProblem> by_hand = testing::LinearQuadraticGame(40);
  EXPECT_EQ(built->initial_state, by_hand->initial_state);
  EXPECT_TRUE(built->dims() == by_hand->dims());
  IlqSolver a(built, IlqOptions{});
  IlqSolver b(by_hand, IlqOptions{});
  const IlqResults& ra = a.Solve();
  const IlqResults& rb = b.Solve();
  ASSERT_EQ(ra.status, SolveStatus::kConverged) << ra.message;
  EXPECT_EQ(ra.iterations, rb.iterations);
  EXPECT_EQ(ra.trajectory.states, rb.trajectory.states);
  EXPECT_EQ(ra.player_costs, rb.player_costs);
}

TEST(GameBuilder, HandlesMapEachPlayersOwnIndices) {
  GameBuilder game(Discretization{0.1, Integrator::kRk4, 1}, 10);
  auto unicycle = std::make_shared<Unicycle4D>();
  const PlayerHandle a = game.AddPlayer(unicycle, Vector::Zero(4));
  const PlayerHandle b = game.AddPlayer(unicycle, Vector::Constant(4, 1.0));
  EXPECT_EQ(a.index(), 0);
  EXPECT_EQ(b.index(), 1);
  EXPECT_EQ(b.state(Unicycle4D::kV), 7);
  EXPECT_EQ(b.position(Unicycle4D::kPx, Unicycle4D::kPy).x, 4);
  EXPECT_EQ(b.position(Unicycle4D::kPx, Unicycle4D::kPy).y, 5);
  const std::shared_ptr<GameProblem> problem = game.Build();
  EXPECT_EQ(problem->initial_state.tail(4), Vector::Constant(4, 1.0));
}

void ExpectInvalid(const std::function<void()>& f, const std::string& expected) {
  try {
    f();
    ADD_FAILURE() << "no exception, expected one naming " << expected;
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what();
  }
}

TEST(GameBuilder, RejectsBadPlayersAndTermsNamingThem) {
  auto unicycle = std::make_shared<Unicycle4D>();
  const Discretization dt{0.1, Integrator::kRk4, 1};
  ExpectInvalid([&] { GameBuilder(dt, 10).AddPlayer(nullptr, Vector::Zero(4)); },
                "player 0: model is null");
  ExpectInvalid([&] { GameBuilder(dt, 10).AddPlayer(unicycle, Vector::Zero(3)); },
                "player 0: initial state has 3 entries");
  ExpectInvalid([&] { GameBuilder(dt, 10).Build(); }, "no player");
  ExpectInvalid(
      [&] {
        GameBuilder game(dt, 10);
        const PlayerHandle a = game.AddPlayer(unicycle, Vector::Zero(4));
        game.AddStateTerm(a, std::make_shared<QuadraticCost>("far", 1.0, std::vector<int>{4}));
        game.Build();
      },
      "player 0: state term 'far' reads 5 entries");
  ExpectInvalid(
      [&] {
        GameBuilder small(dt, 10), large(dt, 10);
        large.AddPlayer(unicycle, Vector::Zero(4));
        const PlayerHandle second = large.AddPlayer(unicycle, Vector::Zero(4));
        const PlayerHandle a = small.AddPlayer(unicycle, Vector::Zero(4));
        small.AddControlTerm(a, second, std::make_shared<QuadraticCost>("u", 1.0, std::vector<int>{0}));
        small.Build();
      },
      "player 1: a handle of another builder");
}

}  // namespace
}  // namespace flinq
