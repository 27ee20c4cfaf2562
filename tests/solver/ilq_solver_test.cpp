// SPDX-License-Identifier: BSD-3-Clause
// The iterative LQ game solver: exactness on LQ games, convergence and local Nash on a
// nonlinear game, the line search's trust region, statuses, warm starts and determinism.
#include "flinq/solver/ilq_solver.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "flinq/core/check.hpp"
#include "flinq/lq/dense_lq_game_solver.hpp"
#include "support/games.hpp"
#include "support/random.hpp"

namespace flinq {
namespace {

using testing::LinearQuadraticGame;
using testing::TwoUnicyclesSwapping;

/// The LQ game of a linear-quadratic problem about the zero trajectory.
LqGame LqGameAboutZero(const GameProblem& problem) {
  const GameDims& dims = problem.dims();
  LqGame game(dims, problem.horizon);
  auto data = problem.dynamics->CreateData();
  const Vector x0 = Vector::Zero(dims.nx()), u0 = Vector::Zero(dims.nu());
  for (int k = 0; k < problem.horizon; ++k) {
    problem.dynamics->Linearize(x0, u0, game.stages[k].A, game.stages[k].B, *data);
  }
  for (int i = 0; i < dims.num_players(); ++i) {
    auto cost_data = problem.costs[i]->CreateData();
    for (int k = 0; k < problem.horizon; ++k) {
      problem.costs[i]->QuadraticizeStage(problem.time(k), x0, u0, game.stages[k].costs[i],
                                          *cost_data);
    }
    problem.costs[i]->QuadraticizeTerminal(problem.time(problem.horizon), x0, game.terminal[i].Q,
                                           game.terminal[i].l, *cost_data);
  }
  return game;
}

TEST(IlqSolver, SolvesAnLqGameInOneStep) {
  const auto problem = LinearQuadraticGame();
  IlqOptions options;
  options.initial_step = 1.0;
  options.trust_region = std::numeric_limits<double>::infinity();
  options.convergence_tolerance = 1e-9;
  IlqSolver solver(problem, options);
  const IlqResults& results = solver.Solve();
  ASSERT_EQ(results.status, SolveStatus::kConverged) << results.message;
  EXPECT_EQ(results.iterations, 2);  // the second LQ step only confirms the first
  EXPECT_LT(results.log[2].trajectory_change, 1e-9);

  // Independent: the LQ game about zero, solved once by the textbook dense solver and rolled
  // out from x0.
  const LqGame game = LqGameAboutZero(*problem);
  DenseLqGameSolver lq(game.dims, game.horizon());
  FeedbackStrategy strategy(game.dims.nx(), game.dims.nu(), game.horizon());
  ASSERT_EQ(lq.Solve(game, strategy), LqSolveStatus::kSuccess);
  Vector x = problem->initial_state;
  for (int k = 0; k < problem->horizon; ++k) {
    const Vector u = -strategy.P[k] * x - strategy.alpha.col(k);
    EXPECT_LT((results.trajectory.controls.col(k) - u).cwiseAbs().maxCoeff(), 1e-9);
    x = game.stages[k].A * x + game.stages[k].B * u;
    EXPECT_LT((results.trajectory.states.col(k + 1) - x).cwiseAbs().maxCoeff(), 1e-9);
  }
}

/// Player i's cost when it adds `deviation` (nu_i × K) to its equilibrium feedback policy
/// and everybody else keeps theirs: u_j = û_j − P_j (x − x̂) for j ≠ i.
double DeviatedCost(const GameProblem& problem, const IlqResults& equilibrium, int i,
                    const Matrix& deviation) {
  const GameDims& dims = problem.dims();
  auto data = problem.dynamics->CreateData();
  auto cost_data = problem.costs[i]->CreateData();
  Vector x = problem.initial_state, x_next(dims.nx());
  double cost = 0.0;
  for (int k = 0; k < problem.horizon; ++k) {
    Vector u = equilibrium.trajectory.controls.col(k) -
               equilibrium.feedback[k] * (x - equilibrium.trajectory.states.col(k));
    u.segment(dims.input_offset(i), dims.input_dim(i)) += deviation.col(k);
    cost += problem.costs[i]->StageCost(problem.time(k), x, u, *cost_data);
    problem.dynamics->Step(x, u, x_next, *data);
    x = x_next;
  }
  return cost + problem.costs[i]->TerminalCost(problem.time(problem.horizon), x, *cost_data);
}

TEST(IlqSolver, TwoUnicyclesConvergeToALocalNashEquilibrium) {
  const auto problem = TwoUnicyclesSwapping();
  IlqOptions options;
  options.convergence_tolerance = 1e-2;
  options.initial_step = 0.5;
  IlqSolver solver(problem, options);
  const IlqResults& results = solver.Solve();
  ASSERT_EQ(results.status, SolveStatus::kConverged) << results.message;

  // The players swapped sides without colliding.
  const Matrix& X = results.trajectory.states;
  const int K = problem->horizon;
  EXPECT_GT(X(0, K), 7.0);
  EXPECT_LT(X(4, K), 3.0);
  double closest = std::numeric_limits<double>::infinity();
  for (int k = 0; k <= K; ++k) {
    closest = std::min(closest, std::hypot(X(0, k) - X(4, k), X(1, k) - X(5, k)));
  }
  EXPECT_GT(closest, 1.0);

  // No small unilateral deviation from the feedback strategies lowers a player's cost.
  std::mt19937 rng(42);
  for (int i = 0; i < 2; ++i) {
    const double nash = DeviatedCost(*problem, results, i, Matrix::Zero(2, K));
    EXPECT_NEAR(nash, results.player_costs(i), 1e-9 * std::max(1.0, std::abs(nash)));
    for (int sample = 0; sample < 30; ++sample) {
      const Matrix deviation = testing::UniformMatrix(rng, 2, K, -0.05, 0.05);
      EXPECT_GE(DeviatedCost(*problem, results, i, deviation), nash - 1e-7) << "player " << i;
    }
  }
}

TEST(IlqSolver, EveryAcceptedStepSatisfiesTheTrustRegion) {
  const auto problem = TwoUnicyclesSwapping();
  IlqOptions options;
  options.trust_region = 0.4;
  options.trust_region_dims = {0, 1, 4, 5};  // positions only
  options.initial_step = 0.5;
  IlqSolver solver(problem, options);
  Trajectory previous;
  int checked = 0;
  solver.SetIterationCallback([&](const IterationRecord& record, const Trajectory& current) {
    if (record.iteration > 0) {
      for (int d : {0, 1, 4, 5}) {
        EXPECT_LT((current.states.row(d) - previous.states.row(d)).cwiseAbs().maxCoeff(), 0.4);
      }
      ++checked;
    }
    previous = current;
  });
  const IlqResults& results = solver.Solve();
  EXPECT_EQ(results.status, SolveStatus::kConverged) << results.message;
  EXPECT_EQ(checked, results.iterations);
  bool backtracked = false;
  for (const IterationRecord& r : results.log) backtracked |= r.backtracks > 0;
  EXPECT_TRUE(backtracked) << "the trust region should have been active at least once";
}

TEST(IlqSolver, ReportsLineSearchFailure) {
  IlqOptions options;
  options.trust_region = 1e-6;
  options.max_backtracks = 2;
  IlqSolver solver(TwoUnicyclesSwapping(), options);
  const IlqResults& results = solver.Solve();
  EXPECT_EQ(results.status, SolveStatus::kLineSearchFailed);
  EXPECT_EQ(results.failed_iteration, 1);
  EXPECT_NE(results.message.find("trust region"), std::string::npos);
  EXPECT_TRUE(results.trajectory.states.allFinite());
}

TEST(IlqSolver, ReportsMaxIterations) {
  IlqOptions options;
  options.max_iterations = 2;
  options.convergence_tolerance = 1e-12;
  IlqSolver solver(TwoUnicyclesSwapping(), options);
  const IlqResults& results = solver.Solve();
  EXPECT_EQ(results.status, SolveStatus::kMaxIterations);
  EXPECT_EQ(results.iterations, 2);
  EXPECT_EQ(results.log.size(), 3u);
  EXPECT_EQ(results.cost_log.cols(), 3);
}

// A solve that runs out of iterations returns its evaluated iterate with the smallest max_i σ_i,
// with that iterate's costs and the feedback it was rolled out with (the solve that stops
// there); under the paper's protocol it returns its last iterate, as the reference does.
TEST(IlqSolver, ASolveThatRunsOutReturnsItsIterateClosestToStationarity) {
  IlqOptions options;
  options.trust_region = 0.5;
  options.stationarity_tolerance = 1e-30;       // σ falls to rounding (≈ 1e-28) by iteration 18,
  const auto problem = TwoUnicyclesSwapping();  // then goes up and down
  int earlier_returned = 0;
  for (int limit = 1; limit <= 30; ++limit) {
    options.max_iterations = limit;
    const IlqResults results = IlqSolver(problem, options).Solve();
    ASSERT_EQ(results.status, SolveStatus::kMaxIterations) << limit;
    int closest = 0;
    for (int p = 1; p <= limit; ++p) {
      if (results.log[p].stationarity < results.log[closest].stationarity) closest = p;
    }
    ASSERT_EQ(results.returned_iteration, closest) << limit;
    EXPECT_EQ(results.player_costs, results.cost_log.col(closest)) << limit;
    EXPECT_EQ(results.stationarity, results.stationarity_log.col(closest)) << limit;
    if (closest == limit) continue;
    ++earlier_returned;
    options.max_iterations = closest;  // this solve's last iterate is the one returned above
    const IlqResults stopped_there = IlqSolver(problem, options).Solve();
    EXPECT_EQ(results.trajectory.states, stopped_there.trajectory.states) << limit;
    EXPECT_EQ(results.trajectory.controls, stopped_there.trajectory.controls) << limit;
    for (std::size_t k = 0; k < results.feedback.size(); ++k) {
      EXPECT_EQ(results.feedback[k], stopped_there.feedback[k]) << limit << ", step " << k;
    }
  }
  EXPECT_GT(earlier_returned, 0);

  options.convergence_test = ConvergenceTest::kTrajectoryChange;
  options.convergence_tolerance = 1e-300;
  options.max_iterations = 30;
  const IlqResults paper = IlqSolver(problem, options).Solve();
  ASSERT_EQ(paper.status, SolveStatus::kMaxIterations);
  EXPECT_EQ(paper.returned_iteration, 30);
}

/// A term whose value is NaN beyond a threshold, to provoke a numerical failure.
class NanBeyond final : public CostTerm {
 public:
  NanBeyond(int dim, double threshold) : CostTerm("nan_beyond", 1.0), dim_(dim), t_(threshold) {}
  int required_dim() const override { return dim_ + 1; }
  double Evaluate(double, const VectorCRef& v) const override {
    return v(dim_) > t_ ? std::numeric_limits<double>::quiet_NaN() : 0.0;
  }
  void AddDerivatives(double, const VectorCRef&, VectorRef, MatrixRef) const override {}
  void AddGradient(double, const VectorCRef&, VectorRef) const override {}

 private:
  int dim_;
  double t_;
};

TEST(IlqSolver, ReportsNumericalFailureInsteadOfANanSuccess) {
  auto problem = TwoUnicyclesSwapping();
  auto cost =
      std::make_shared<PlayerCost>(*std::static_pointer_cast<const PlayerCost>(problem->costs[0]));
  cost->AddStateTerm(std::make_shared<NanBeyond>(0, 0.5));  // the first rollout reaches x > 0.5
  problem->costs[0] = cost;
  IlqSolver solver(problem, IlqOptions{});
  const IlqResults& results = solver.Solve();
  EXPECT_EQ(results.status, SolveStatus::kNumericalFailure);
  EXPECT_EQ(results.failed_iteration, 0);
  EXPECT_FALSE(results.converged());
}

/// Linear dynamics whose step is NaN for any input beyond a bound, so that a long step's
/// rollout blows up while the zero-input start stays finite.
class NanForLargeInputs final : public DiscreteDynamics {
 public:
  explicit NanForLargeInputs(double bound) : DiscreteDynamics(GameDims({1}, {1}), 0.1), bound_(bound) {}
  std::unique_ptr<DiscreteDynamicsData> CreateData() const override {
    return std::make_unique<DiscreteDynamicsData>();
  }
  void Step(const VectorCRef& x, const VectorCRef& u, VectorRef x_next,
            DiscreteDynamicsData&) const override {
    x_next(0) = std::abs(u(0)) > bound_ ? std::numeric_limits<double>::quiet_NaN() : x(0) + u(0);
  }
  void Linearize(const VectorCRef&, const VectorCRef&, MatrixRef A, MatrixRef B,
                 DiscreteDynamicsData&) const override {
    A(0, 0) = 1.0;
    B(0, 0) = 1.0;
  }

 private:
  double bound_;
};

TEST(IlqSolver, ReportsNumericalFailureWhenEveryTrialRolloutIsNotFinite) {
  auto problem = std::make_shared<GameProblem>();
  problem->dynamics = std::make_shared<NanForLargeInputs>(1e-12);
  auto cost = std::make_shared<PlayerCost>(problem->dims());
  cost->AddStateTerm(std::make_shared<QuadraticCost>("goal", 1.0, std::vector<int>{0}, 5.0));
  cost->AddControlTerm(0, std::make_shared<QuadraticCost>("effort", 1.0, std::vector<int>{0}));
  problem->costs = {cost};
  problem->initial_state = Vector::Zero(1);
  problem->horizon = 5;
  IlqOptions options;
  options.max_backtracks = 3;
  IlqSolver solver(problem, options);
  const IlqResults& results = solver.Solve();
  EXPECT_EQ(results.status, SolveStatus::kNumericalFailure);
  EXPECT_EQ(results.failed_iteration, 1);
  EXPECT_NE(results.message.find("not finite"), std::string::npos) << results.message;
  EXPECT_TRUE(results.trajectory.states.allFinite()) << "the last finite iterate is returned";
}

TEST(IlqSolver, PhaseTimesAddUpToAtMostTheSolveTime) {
  IlqSolver solver(TwoUnicyclesSwapping(), IlqOptions{});
  const IlqResults& results = solver.Solve();
  const PhaseTimes& t = results.phase_times;
  for (double phase : {t.linearize_s, t.quadraticize_s, t.lq_solve_s, t.line_search_s, t.costs_s}) {
    EXPECT_GT(phase, 0.0);
  }
  EXPECT_LE(t.linearize_s + t.quadraticize_s + t.lq_solve_s + t.line_search_s + t.costs_s,
            results.solve_time_s);
}

TEST(IlqSolver, WarmStartFromASolutionConvergesAtOnce) {
  const auto problem = TwoUnicyclesSwapping();
  IlqOptions options;
  options.initial_step = 0.5;
  IlqSolver solver(problem, options);
  const IlqResults first = solver.Solve();
  ASSERT_EQ(first.status, SolveStatus::kConverged) << first.message;
  const IlqResults& second = solver.Solve(first.trajectory, first.feedback);
  ASSERT_EQ(second.status, SolveStatus::kConverged) << second.message;
  EXPECT_LE(second.iterations, 2);
  EXPECT_LT((second.trajectory.states - first.trajectory.states).cwiseAbs().maxCoeff(), 1e-4);

  Trajectory wrong(3, 2, 5);
  EXPECT_THROW(solver.Solve(wrong), InvalidArgument);
}

// SetFirstStep moves the first line search's start; η0 stays the options' (the floor after a
// backtrack), and a step outside (0, 1] is refused.
TEST(IlqSolver, TheFirstLineSearchStartsAtTheSetFirstStep) {
  const auto problem = TwoUnicyclesSwapping();
  IlqOptions options;
  options.initial_step = 0.25;
  options.max_iterations = 1;
  IlqSolver solver(problem, options);
  const IlqResults& at_eta0 = solver.Solve();
  ASSERT_EQ(at_eta0.log[1].backtracks, 0);
  EXPECT_EQ(at_eta0.log[1].step_size, 0.25);
  solver.SetFirstStep(0.5);
  const IlqResults& at_half = solver.Solve();
  ASSERT_EQ(at_half.log[1].backtracks, 0);
  EXPECT_EQ(at_half.log[1].step_size, 0.5);
  EXPECT_EQ(solver.options().initial_step, 0.25);
  EXPECT_THROW(solver.SetFirstStep(0.0), InvalidArgument);
  EXPECT_THROW(solver.SetFirstStep(1.5), InvalidArgument);
}

TEST(IlqSolver, RepeatedSolvesAreBitIdentical) {
  const auto problem = TwoUnicyclesSwapping();
  IlqSolver a(problem, IlqOptions{}), b(problem, IlqOptions{});
  const IlqResults& ra = a.Solve();
  const IlqResults& rb = b.Solve();
  EXPECT_EQ(ra.iterations, rb.iterations);
  EXPECT_TRUE(ra.trajectory.states == rb.trajectory.states);
  EXPECT_TRUE(ra.cost_log == rb.cost_log);
}

}  // namespace
}  // namespace flinq
