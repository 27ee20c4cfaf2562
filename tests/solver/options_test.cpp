// SPDX-License-Identifier: BSD-3-Clause
// Invalid options and problems are rejected with messages that name the field.
#include <gtest/gtest.h>

#include <limits>
#include <string>

#include "flinq/core/check.hpp"
#include "flinq/models/joint_dynamics.hpp"
#include "flinq/models/unicycle_4d.hpp"
#include "flinq/solver/ilq_solver.hpp"
#include "support/expect_invalid.hpp"
#include "support/games.hpp"

namespace flinq {
namespace {

using testing::ExpectInvalid;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

TEST(Options, EachInvalidOptionIsNamed) {
  const auto problem = testing::TwoUnicyclesSwapping();
  auto with = [&](auto modify) {
    return [=] {
      IlqOptions options;
      modify(options);
      IlqSolver solver(problem, options);
    };
  };
  ExpectInvalid(with([](IlqOptions& o) { o.max_iterations = 0; }), "max_iterations");
  ExpectInvalid(with([](IlqOptions& o) { o.convergence_tolerance = 0.0; }),
                "convergence_tolerance");
  ExpectInvalid(with([](IlqOptions& o) { o.convergence_tolerance = kNaN; }),
                "convergence_tolerance");
  ExpectInvalid(with([](IlqOptions& o) { o.initial_step = 1.5; }), "initial_step");
  ExpectInvalid(with([](IlqOptions& o) { o.initial_step = 0.0; }), "initial_step");
  ExpectInvalid(with([](IlqOptions& o) { o.step_decay = 1.0; }), "step_decay");
  ExpectInvalid(with([](IlqOptions& o) { o.max_backtracks = -1; }), "max_backtracks");
  ExpectInvalid(with([](IlqOptions& o) { o.stall_damping = -1; }), "stall_damping");
  ExpectInvalid(with([](IlqOptions& o) { o.stall_damping = 9; }), "stall_damping");
  ExpectInvalid(with([](IlqOptions& o) { o.saddle_escapes = -1; }), "saddle_escapes");
  ExpectInvalid(with([](IlqOptions& o) { o.saddle_escapes = 11; }), "saddle_escapes");
  ExpectInvalid(with([](IlqOptions& o) { o.trust_region = -1.0; }), "trust_region");
  ExpectInvalid(with([](IlqOptions& o) { o.trust_region = kNaN; }), "trust_region");
  ExpectInvalid(with([](IlqOptions& o) { o.trust_region_dims = {0, 8}; }), "trust_region_dims");
  ExpectInvalid(with([](IlqOptions& o) { o.trust_region_dims = {1, 1}; }), "trust_region_dims");
  ExpectInvalid(with([](IlqOptions& o) { o.control_regularization = -1.0; }),
                "control_regularization");
  ExpectInvalid(with([](IlqOptions& o) { o.max_time_s = 0.0; }), "max_time_s");
}

TEST(Options, InvalidProblemsAreNamed) {
  auto solve = [](std::shared_ptr<GameProblem> p) {
    return [p] { IlqSolver solver(p, IlqOptions{}); };
  };
  auto p = testing::TwoUnicyclesSwapping();
  p->horizon = 0;
  ExpectInvalid(solve(p), "horizon");
  p = testing::TwoUnicyclesSwapping();
  p->initial_state.resize(3);
  ExpectInvalid(solve(p), "initial_state");
  p = testing::TwoUnicyclesSwapping();
  p->initial_state(2) = kNaN;
  ExpectInvalid(solve(p), "initial_state");
  p = testing::TwoUnicyclesSwapping();
  p->costs.pop_back();
  ExpectInvalid(solve(p), "costs");
  p = testing::TwoUnicyclesSwapping();
  p->costs[1] = nullptr;
  ExpectInvalid(solve(p), "costs[1]");
  p = testing::TwoUnicyclesSwapping();
  p->dynamics = nullptr;
  ExpectInvalid(solve(p), "dynamics");
  ExpectInvalid([] { IlqSolver solver(nullptr, IlqOptions{}); }, "problem");
}

TEST(Options, InvalidModelsAndCostsAreNamed) {
  auto unicycle = std::make_shared<Unicycle4D>();
  ExpectInvalid([&] { JointDynamics({unicycle}, Discretization{0.0, Integrator::kRk4, 1}); }, "dt");
  ExpectInvalid(
      [&] {
        JointDynamics({unicycle}, Discretization{-0.1, Integrator::kEuler, 1});
      },
      "dt");
  ExpectInvalid([&] { JointDynamics({}, Discretization{}); }, "player");
  ExpectInvalid([] { GameDims({2, 2}, {1}); }, "input_dims");
  ExpectInvalid([] { QuadraticCost("speed", -1.0, {3}, 0.0); }, "weight");
  ExpectInvalid([] { QuadraticCost("speed", kNaN, {3}, 0.0); }, "weight");
  PlayerCost cost(GameDims({4}, {2}));
  ExpectInvalid(
      [&] { cost.AddStateTerm(std::make_shared<QuadraticCost>("far", 1.0, std::vector<int>{7})); },
      "far");
  ExpectInvalid(
      [&] {
        cost.AddControlTerm(1, std::make_shared<QuadraticCost>("u", 1.0, std::vector<int>{0}));
      },
      "player");
}

}  // namespace
}  // namespace flinq
