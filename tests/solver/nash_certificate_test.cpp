// SPDX-License-Identifier: BSD-3-Clause
// The Nash certificate against independent computations: the exact feedback Nash solution of
// an LQ game, one-player optima by batch least squares over rollouts, and finite differences
// of J_i through the closed-loop dynamics.
#include "flinq/solver/nash_certificate.hpp"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <thread>

#include "flinq/costs/basic_terms.hpp"
#include "flinq/costs/cost_term.hpp"
#include "flinq/flat/flat_game.hpp"
#include "flinq/solver/ilq_solver.hpp"
#include "support/alloc_counter.hpp"
#include "support/expect_invalid.hpp"
#include "support/finite_difference.hpp"
#include "support/games.hpp"
#include "support/random.hpp"

namespace flinq {
namespace {

using testing::ExpectInvalid;
using Needles = std::vector<std::string>;

/// ½w (v_a − v_b − n)²: couples two entries of the joint state, so that each player's
/// equilibrium gain reads the other player's state.
class DifferenceCost final : public CostTerm {
 public:
  DifferenceCost(double weight, int a, int b, double nominal)
      : CostTerm("difference", weight), a_(a), b_(b), nominal_(nominal) {}
  int required_dim() const override { return std::max(a_, b_) + 1; }
  double Evaluate(double /*t*/, const VectorCRef& v) const override {
    const double e = v(a_) - v(b_) - nominal_;
    return 0.5 * weight() * e * e;
  }
  void AddDerivatives(double /*t*/, const VectorCRef& v, VectorRef grad,
                      MatrixRef hess) const override {
    const double w = weight();
    AddGradient(0.0, v, grad);
    hess(a_, a_) += w;
    hess(b_, b_) += w;
    hess(a_, b_) -= w;
    hess(b_, a_) -= w;
  }
  void AddGradient(double /*t*/, const VectorCRef& v, VectorRef grad) const override {
    const double e = weight() * (v(a_) - v(b_) - nominal_);
    grad(a_) += e;
    grad(b_) -= e;
  }

 private:
  int a_, b_;
  double nominal_;
};

/// The shared LQ game with costs that also read the other player's input (R_ij, r_ij ≠ 0)
/// and the players' relative position, so the certificate's chain rule through
/// u_j = û_j − P_j (x − x̂) is exercised and every P_j depends on both players' states.
std::shared_ptr<GameProblem> CoupledLqGame() {
  auto problem = testing::LinearQuadraticGame(30);
  for (int i = 0; i < 2; ++i) {
    auto cost = std::make_shared<PlayerCost>(static_cast<const PlayerCost&>(*problem->costs[i]));
    cost->AddControlTerm(
        1 - i, std::make_shared<QuadraticCost>("other_effort", 0.2, std::vector<int>{0}, 0.3));
    cost->AddStateTerm(std::make_shared<DifferenceCost>(2.0 + i, 0, 2, 1.0 - i));
    problem->costs[i] = cost;
  }
  return problem;
}

/// The two unicycles, each also charged for the other's turn rate: a nonlinear game whose
/// closed-loop model folds R_ij through the others' gains.
std::shared_ptr<GameProblem> CoupledUnicycles() {
  auto problem = testing::TwoUnicyclesSwapping();
  for (int i = 0; i < 2; ++i) {
    auto cost = std::make_shared<PlayerCost>(static_cast<const PlayerCost&>(*problem->costs[i]));
    cost->AddControlTerm(
        1 - i, std::make_shared<QuadraticCost>("other_turn", 0.5, std::vector<int>{0}, 0.0));
    problem->costs[i] = cost;
  }
  return problem;
}

/// An iterate of the game's own solver: its trajectory and gains.
IlqResults SolveWith(std::shared_ptr<const GameProblem> problem, int max_iterations,
                     double initial_step = 1.0) {
  IlqOptions options;
  options.max_iterations = max_iterations;
  options.initial_step = initial_step;
  options.convergence_tolerance = 1e-10;
  return IlqSolver(std::move(problem), options).Solve();
}

/// Player i's J_i when it plays `inputs` (k_i × K) open loop and the others play
/// u_j = û_j − P_j (x − x̂): a rollout of its own, independent of the certifier.
double DeviationCost(const GameProblem& problem, const Trajectory& solution,
                     const std::vector<Matrix>& feedback, int player, const Matrix& inputs) {
  const GameDims& d = problem.dims();
  auto dynamics_data = problem.dynamics->CreateData();
  auto cost_data = problem.costs[player]->CreateData();
  Vector x = problem.initial_state, x_next(d.nx());
  double total = 0.0;
  for (int k = 0; k < problem.horizon; ++k) {
    Vector u = solution.controls.col(k) - feedback[k] * (x - solution.states.col(k));
    u.segment(d.input_offset(player), d.input_dim(player)) = inputs.col(k);
    total += problem.costs[player]->StageCost(problem.time(k), x, u, *cost_data);
    problem.dynamics->Step(x, u, x_next, *dynamics_data);
    x = x_next;
  }
  return total + problem.costs[player]->TerminalCost(problem.time(problem.horizon), x, *cost_data);
}

Matrix PlayerInputs(const GameProblem& problem, const Trajectory& solution, int player) {
  const GameDims& d = problem.dims();
  return solution.controls.middleRows(d.input_offset(player), d.input_dim(player));
}

/// Minimum of J_i over player i's inputs for a game whose closed-loop J_i is exactly
/// quadratic in them: gradient and Hessian from central differences with unit steps (exact
/// for a quadratic), then one Newton step, evaluated by a rollout.
double BatchOptimalCost(const GameProblem& problem, const Trajectory& solution,
                        const std::vector<Matrix>& feedback, int player) {
  const int m = problem.dims().input_dim(player), K = problem.horizon, n = m * K;
  const Matrix base = PlayerInputs(problem, solution, player);
  auto J = [&](const Vector& shift) {
    const Matrix inputs = base + Eigen::Map<const Matrix>(shift.data(), m, K);
    return DeviationCost(problem, solution, feedback, player, inputs);
  };
  Vector g(n);
  Matrix H(n, n);
  for (int a = 0; a < n; ++a) {
    const Vector ea = Vector::Unit(n, a);
    g(a) = 0.5 * (J(ea) - J(-ea));
    for (int b = 0; b <= a; ++b) {
      const Vector eb = Vector::Unit(n, b);
      H(a, b) = H(b, a) = 0.25 * (J(ea + eb) - J(ea - eb) - J(eb - ea) + J(-ea - eb));
    }
  }
  const Eigen::LLT<Matrix> llt(H);
  EXPECT_EQ(llt.info(), Eigen::Success) << "player " << player << "'s problem is not convex";
  return J(llt.solve(-g));
}

TEST(NashCertificate, ExactLqNashSolutionHasNoGap) {
  const auto problem = CoupledLqGame();
  const IlqResults solved = SolveWith(problem, 5);
  ASSERT_TRUE(solved.converged()) << solved.message;
  NashCertifier certifier(problem, CertificateOptions{});
  const CertificateResults& c = certifier.Certify(solved);
  ASSERT_EQ(c.players.size(), 2u);
  EXPECT_TRUE(c.certified);
  for (int i = 0; i < 2; ++i) {
    const PlayerCertificate& p = c.players[i];
    EXPECT_EQ(p.status, BestResponseStatus::kConverged) << p.message;
    EXPECT_NEAR(p.cost, solved.player_costs(i), 1e-12 * std::abs(p.cost));
    EXPECT_LE(std::abs(p.relative_nash_gap), 1e-9) << "player " << i;
    EXPECT_LE(p.residual, 1e-8) << "player " << i;
    EXPECT_TRUE(p.certified);
  }
}

TEST(NashCertificate, ScaledGainOfOnePlayerGivesTheOtherAGapEqualToItsLqrOptimum) {
  const auto problem = CoupledLqGame();
  const IlqResults solved = SolveWith(problem, 5);
  ASSERT_TRUE(solved.converged()) << solved.message;
  // Player 0 reacts more strongly to deviations; the trajectory itself is unchanged.
  std::vector<Matrix> feedback = solved.feedback;
  for (Matrix& P : feedback) P.row(0) *= 3.0;
  // The gap is second order in the gain change, far below the default threshold.
  CertificateOptions options;
  options.relative_gap_threshold = 1e-9;
  NashCertifier certifier(problem, options);
  const CertificateResults& c = certifier.Certify(solved.trajectory, feedback);
  // Player 0's own problem sees only player 1's gains, which are unchanged.
  EXPECT_LE(std::abs(c.players[0].relative_nash_gap), 1e-9);
  EXPECT_TRUE(c.players[0].certified);
  const PlayerCertificate& p1 = c.players[1];
  EXPECT_EQ(p1.status, BestResponseStatus::kConverged) << p1.message;
  EXPECT_GT(p1.relative_nash_gap, 1e-6);
  EXPECT_GT(p1.residual, 1e-4);
  const double optimum = BatchOptimalCost(*problem, solved.trajectory, feedback, 1);
  EXPECT_LT(optimum, p1.cost);
  EXPECT_NEAR(p1.best_response_cost, optimum, 1e-9 * std::abs(optimum));
  EXPECT_FALSE(p1.certified);
  EXPECT_FALSE(c.certified);
}

TEST(NashCertificate, ShiftedFeedforwardGivesThatPlayerAGapEqualToItsLqrOptimum) {
  const auto problem = CoupledLqGame();
  const IlqResults solved = SolveWith(problem, 5);
  ASSERT_TRUE(solved.converged()) << solved.message;
  // Player 0 plays û_0 + 0.2 (its gains unchanged): re-roll the joint trajectory.
  Matrix shifted = PlayerInputs(*problem, solved.trajectory, 0).array() + 0.2;
  IlqResults perturbed = solved;
  auto data = problem->dynamics->CreateData();
  for (int k = 0; k < problem->horizon; ++k) {
    Trajectory& t = perturbed.trajectory;
    t.controls.col(k) = solved.trajectory.controls.col(k) -
                        solved.feedback[k] * (t.states.col(k) - solved.trajectory.states.col(k));
    t.controls(0, k) = shifted(0, k);
    problem->dynamics->Step(t.states.col(k), t.controls.col(k), t.states.col(k + 1), *data);
  }
  NashCertifier certifier(problem, CertificateOptions{});
  const CertificateResults& c = certifier.Certify(perturbed.trajectory, perturbed.feedback);
  const PlayerCertificate& p0 = c.players[0];
  EXPECT_EQ(p0.status, BestResponseStatus::kConverged) << p0.message;
  EXPECT_GT(p0.relative_nash_gap, 1e-4);
  EXPECT_FALSE(p0.certified);
  for (int i = 0; i < 2; ++i) {
    const double optimum = BatchOptimalCost(*problem, perturbed.trajectory, perturbed.feedback, i);
    EXPECT_NEAR(c.players[i].best_response_cost, optimum, 1e-9 * std::abs(optimum)) << i;
  }
}

/// ∇_{u_i} J_i of the certificate against central differences of an independent rollout.
void ExpectGradientMatchesFiniteDifferences(std::shared_ptr<const GameProblem> problem,
                                            const IlqResults& iterate) {
  CertificateOptions options;
  options.max_iterations = 0;  // the gradient only
  NashCertifier certifier(problem, options);
  const CertificateResults& c = certifier.Certify(iterate);
  for (int i = 0; i < problem->dims().num_players(); ++i) {
    const Matrix base = PlayerInputs(*problem, iterate.trajectory, i);
    const Vector flat = Eigen::Map<const Vector>(base.data(), base.size());
    const Vector numeric = testing::NumericalGradient(
        [&](const Vector& v) {
          const Matrix inputs = Eigen::Map<const Matrix>(v.data(), base.rows(), base.cols());
          return DeviationCost(*problem, iterate.trajectory, iterate.feedback, i, inputs);
        },
        flat);
    const PlayerCertificate& p = c.players[i];
    ASSERT_EQ(p.gradient.rows(), base.rows());
    ASSERT_EQ(p.gradient.cols(), base.cols());
    const Vector analytic = Eigen::Map<const Vector>(p.gradient.data(), p.gradient.size());
    EXPECT_GT(numeric.norm(), 1e-3) << "player " << i << ": a trivial gradient tests nothing";
    EXPECT_LT(testing::RelativeError(analytic, numeric), 1e-6) << "player " << i;
    EXPECT_NEAR(p.residual, numeric.norm(), 1e-6 * numeric.norm());
  }
}

TEST(NashCertificate, GradientMatchesFiniteDifferencesOnTheCoupledLqGame) {
  const auto problem = CoupledLqGame();
  ExpectGradientMatchesFiniteDifferences(problem, SolveWith(problem, 1, 0.5));
}

TEST(NashCertificate, GradientMatchesFiniteDifferencesOnNonlinearUnicycles) {
  const auto problem = testing::TwoUnicyclesSwapping();
  ExpectGradientMatchesFiniteDifferences(problem, SolveWith(problem, 2, 0.5));
}

TEST(NashCertificate, GradientMatchesFiniteDifferencesInFlatCoordinates) {
  // Transformed costs have ξ–z cross terms H_ij.
  const FlatGame flat = MakeTransformedFlatGame(*testing::TwoUnicyclesSwapping(), false);
  ExpectGradientMatchesFiniteDifferences(flat.problem, SolveWith(flat.problem, 2, 0.5));
}

/// d²/ds² J_i(u_i + s·d) of the exact model against second differences of an independent
/// rollout, along seeded random directions d; the Gauss–Newton model must miss it by more
/// than `gauss_newton_miss` (relative) on at least one, or the test could not tell a model
/// that omits the curvature.
void ExpectExactCurvatureMatchesFiniteDifferences(std::shared_ptr<const GameProblem> problem,
                                                  const IlqResults& iterate,
                                                  double gauss_newton_miss) {
  NashCertifier certifier(problem, CertificateOptions{});
  std::mt19937 rng(7);
  double largest_gauss_newton_error = 0.0;
  for (int i = 0; i < problem->dims().num_players(); ++i) {
    const Matrix base = PlayerInputs(*problem, iterate.trajectory, i);
    for (int sample = 0; sample < 3; ++sample) {
      const Matrix d = testing::UniformMatrix(rng, base.rows(), base.cols(), -1.0, 1.0);
      const double s = 1e-3;
      auto J = [&](double step) {
        return DeviationCost(*problem, iterate.trajectory, iterate.feedback, i, base + step * d);
      };
      const double numeric = (J(s) - 2.0 * J(0.0) + J(-s)) / (s * s);
      const double exact =
          certifier.ModelCurvature(i, iterate.trajectory, iterate.feedback, d, true);
      const double gauss_newton =
          certifier.ModelCurvature(i, iterate.trajectory, iterate.feedback, d, false);
      EXPECT_NEAR(exact, numeric, 1e-5 * std::abs(numeric)) << "player " << i;
      largest_gauss_newton_error = std::max(largest_gauss_newton_error,
                                            std::abs(gauss_newton - numeric) / std::abs(numeric));
    }
  }
  EXPECT_GT(largest_gauss_newton_error, gauss_newton_miss);
}

TEST(NashCertificate, ExactCurvatureMatchesFiniteDifferencesOnNonlinearUnicycles) {
  const auto problem = testing::TwoUnicyclesSwapping();
  ExpectExactCurvatureMatchesFiniteDifferences(problem, SolveWith(problem, 2, 0.5), 1e-2);
}

TEST(NashCertificate, ExactCurvatureMatchesFiniteDifferencesInFlatCoordinates) {
  // Linear dynamics: what the Gauss–Newton model misses are the maps' second derivatives.
  const FlatGame flat = MakeTransformedFlatGame(*testing::TwoUnicyclesSwapping(), false);
  ExpectExactCurvatureMatchesFiniteDifferences(flat.problem, SolveWith(flat.problem, 2, 0.5), 3e-3);
}

TEST(NashCertificate, BestResponseLowersTheCostToAStationaryPoint) {
  const auto problem = testing::TwoUnicyclesSwapping();
  const IlqResults iterate = SolveWith(problem, 2, 0.5);
  NashCertifier certifier(problem, CertificateOptions{});
  const CertificateResults& c = certifier.Certify(iterate);
  for (int i = 0; i < 2; ++i) {
    const PlayerCertificate& p = c.players[i];
    EXPECT_EQ(p.status, BestResponseStatus::kConverged) << p.message;
    EXPECT_GT(p.nash_gap, 0.0);
    EXPECT_GT(p.iterations, 0);
    // The reported best response is what it claims: its cost by an independent rollout,
    // and with the others on their strategies about the solution.
    const Matrix inputs = PlayerInputs(*problem, p.best_response, i);
    EXPECT_NEAR(DeviationCost(*problem, iterate.trajectory, iterate.feedback, i, inputs),
                p.best_response_cost, 1e-9 * std::abs(p.best_response_cost));
    // Along the best response the others' affine strategies are the same functions of x,
    // so certifying it poses player i the same problem, now solved: no gap, no gradient.
    NashCertifier again(problem, CertificateOptions{});
    const PlayerCertificate& q = again.Certify(p.best_response, iterate.feedback).players[i];
    EXPECT_NEAR(q.cost, p.best_response_cost, 1e-12 * std::abs(p.cost));
    EXPECT_LE(q.relative_nash_gap, 1e-9);
    EXPECT_LT(q.residual, 1e-3 * p.residual);
  }
}

TEST(NashCertificate, ZeroInputTrajectoryIsNotCertified) {
  const auto problem = testing::TwoUnicyclesSwapping();
  IlqOptions options;
  options.max_iterations = 1;
  IlqSolver solver(problem, options);
  IlqResults zero = solver.Solve();
  // The initial rollout: zero inputs, zero gains.
  zero.trajectory.controls.setZero();
  auto data = problem->dynamics->CreateData();
  zero.trajectory.states.col(0) = problem->initial_state;
  for (int k = 0; k < problem->horizon; ++k) {
    problem->dynamics->Step(zero.trajectory.states.col(k), zero.trajectory.controls.col(k),
                            zero.trajectory.states.col(k + 1), *data);
    zero.feedback[k].setZero();
  }
  NashCertifier certifier(problem, CertificateOptions{});
  const CertificateResults& c = certifier.Certify(zero);
  EXPECT_FALSE(c.certified);
  for (const PlayerCertificate& p : c.players) {
    EXPECT_FALSE(p.certified);
    EXPECT_GT(p.relative_nash_gap, 1e-2);
  }
}

// Three unicycles swapping places on a circle, started exactly symmetric: the solver stops
// where all drive through the center, stationary but a saddle of each player's problem
// (SymmetricStartIsNeverAFalseConvergence). A descent from there sees no gradient; the
// certificate steps along the negative curvature of the undamped model instead and finds a
// deviation that pays: a proof, not a certificate. (Before, the damped model's stationarity
// certified it.)
TEST(NashCertificate, ASaddleIsRefutedByADeviationAlongItsNegativeCurvature) {
  const Scenario scenario = testing::ThreeUnicyclesOnACircle(0.0);
  for (bool flat : {false, true}) {
    const auto problem = flat ? scenario.flat.problem : scenario.baseline;
    IlqOptions options = flat ? scenario.flat_options : scenario.baseline_options;
    options.saddle_escapes = 0;
    IlqSolver solver(problem, options);
    const IlqResults& saddle = solver.Solve();
    ASSERT_EQ(saddle.status, SolveStatus::kSaddlePoint) << saddle.message;
    NashCertifier certifier(problem, CertificateOptions{});
    const CertificateResults& c = certifier.Certify(saddle);
    EXPECT_EQ(c.status, CertificateStatus::kNotCertified) << (flat ? "flat" : "baseline");
    double largest_gap = 0.0;
    GameData data = problem->CreateData();
    for (std::size_t i = 0; i < c.players.size(); ++i) {
      const PlayerCertificate& p = c.players[i];
      EXPECT_LT(p.residual, 1e-3 * std::abs(p.cost));  // stationary: no gradient to descend
      EXPECT_FALSE(p.certified);
      // A gap is a deviation's true cost, recomputed here from its trajectory.
      EXPECT_NEAR(problem->Cost(static_cast<int>(i), p.best_response, data),
                  p.best_response_cost, 1e-9 * std::abs(p.cost));
      largest_gap = std::max(largest_gap, p.relative_nash_gap);
    }
    EXPECT_GT(largest_gap, 1e-2) << (flat ? "flat" : "baseline");
  }
}

/// Adds −w to the Hessian of state entry `a` and nothing to the cost or its gradient: a model
/// that reports negative curvature where the true J_i has none.
class PhantomNegativeCurvature final : public CostTerm {
 public:
  PhantomNegativeCurvature(double weight, int a) : CostTerm("phantom", weight), a_(a) {}
  int required_dim() const override { return a_ + 1; }
  double Evaluate(double /*t*/, const VectorCRef& /*v*/) const override { return 0.0; }
  void AddDerivatives(double /*t*/, const VectorCRef& /*v*/, VectorRef /*grad*/,
                      MatrixRef hess) const override {
    hess(a_, a_) -= weight();
  }
  void AddGradient(double /*t*/, const VectorCRef& /*v*/, VectorRef /*grad*/) const override {}

 private:
  int a_;
};

// The exact LQ Nash solution, but player 0's model claims negative curvature its true J_i
// does not have: stationary, the undamped model indefinite, and no step along that curvature
// lowers J_i (the true problem is convex at its minimum). The exact curvature, differences of
// the true gradient, has no phantom: it proves the minimum, and the point is certified (before
// it the status was `indefinite`, neither certified nor refuted).
TEST(NashCertificate, IndefiniteModelOfAConvexProblemIsCertifiedByItsExactCurvature) {
  const auto problem = CoupledLqGame();
  const IlqResults solved = SolveWith(problem, 5);
  ASSERT_TRUE(solved.converged()) << solved.message;
  auto cost = std::make_shared<PlayerCost>(static_cast<const PlayerCost&>(*problem->costs[0]));
  cost->AddStateTerm(std::make_shared<PhantomNegativeCurvature>(1e3, 0));
  problem->costs[0] = cost;
  NashCertifier certifier(problem, CertificateOptions{});
  const Matrix d = Matrix::Ones(problem->dims().input_dim(0), problem->horizon);
  EXPECT_LT(certifier.ModelCurvature(0, solved.trajectory, solved.feedback, d, false), 0.0);
  EXPECT_GT(certifier.ModelCurvature(0, solved.trajectory, solved.feedback, d, true), 0.0);
  const CertificateResults& c = certifier.Certify(solved);
  const PlayerCertificate& p0 = c.players[0];
  EXPECT_EQ(p0.status, BestResponseStatus::kConverged) << p0.message;
  EXPECT_NE(p0.message.find("exact curvature"), std::string::npos) << p0.message;
  EXPECT_LE(std::abs(p0.relative_nash_gap), 1e-9);
  EXPECT_TRUE(p0.certified);
  EXPECT_EQ(c.players[1].status, BestResponseStatus::kConverged) << c.players[1].message;
  EXPECT_TRUE(c.certified);
}

/// Costs nothing, and adds g to the gradient and h to the Hessian of entry `a`: a model that
/// predicts a decrease the true J_i cannot show, as when J_i is at its rounding level.
class PhantomQuadratic final : public CostTerm {
 public:
  PhantomQuadratic(double g, double h, int a) : CostTerm("phantom", 1.0), g_(g), h_(h), a_(a) {}
  int required_dim() const override { return a_ + 1; }
  double Evaluate(double /*t*/, const VectorCRef& /*v*/) const override { return 0.0; }
  void AddDerivatives(double t, const VectorCRef& v, VectorRef grad,
                      MatrixRef hess) const override {
    AddGradient(t, v, grad);
    hess(a_, a_) += h_;
  }
  void AddGradient(double /*t*/, const VectorCRef& /*v*/, VectorRef grad) const override {
    grad(a_) += g_;
  }

 private:
  double g_, h_;
  int a_;
};

// Player 0's J_i is exactly 0 everywhere, but its convex model predicts a decrease: every line
// search fails (deterministically: no rounding decides it) until damping makes the model
// stationary. The damping must not then drop back to the failed search's level and retry it
// forever (it did: minutes, no iteration counted). A predicted decrease too small to move the
// verdict is J_i's rounding, a minimum; a larger one is a failed line search. (The budget
// only keeps a regression from hanging.)
TEST(NashCertificate, AModelDecreaseNoStepRealizesEndsTheBestResponse) {
  const auto problem = CoupledLqGame();
  const IlqResults solved = SolveWith(problem, 5);
  ASSERT_TRUE(solved.converged()) << solved.message;
  // Predicted decreases about 6e-23 and 6e-15; the verdict's resolution is 1e-3·ε ≈ 2e-19.
  for (const double gradient : {1e-12, 1e-8}) {
    auto cost = std::make_shared<PlayerCost>(problem->dims());
    cost->AddStateTerm(std::make_shared<PhantomQuadratic>(gradient, 0.0, 0));
    cost->AddControlTerm(0, std::make_shared<PhantomQuadratic>(0.0, 1.0, 0));
    problem->costs[0] = cost;
    CertificateOptions options;
    options.max_time_s = 60.0;
    NashCertifier certifier(problem, options);
    const PlayerCertificate& p0 = certifier.Certify(solved).players[0];
    EXPECT_EQ(p0.best_response_cost, 0.0) << p0.message;
    EXPECT_EQ(p0.iterations, 0) << p0.message;
    if (gradient < 1e-10) {
      EXPECT_EQ(p0.status, BestResponseStatus::kConverged) << p0.message;
      EXPECT_NE(p0.message.find("rounding"), std::string::npos) << p0.message;
      EXPECT_TRUE(p0.certified);
    } else {
      EXPECT_EQ(p0.status, BestResponseStatus::kLineSearchFailed) << p0.message;
      EXPECT_NE(p0.message.find("predicts a decrease"), std::string::npos) << p0.message;
      EXPECT_FALSE(p0.certified);
    }
  }
}

TEST(NashCertificate, ExhaustedTimeBudgetIsInconclusiveNotCertified) {
  const auto problem = testing::TwoUnicyclesSwapping();
  const IlqResults iterate = SolveWith(problem, 2, 0.5);  // far from an equilibrium
  CertificateOptions options;
  options.max_time_s = 1e-9;
  NashCertifier certifier(problem, options);
  const CertificateResults& c = certifier.Certify(iterate);
  EXPECT_EQ(c.status, CertificateStatus::kInconclusive);
  EXPECT_FALSE(c.certified);
  for (const PlayerCertificate& p : c.players) {
    EXPECT_EQ(p.status, BestResponseStatus::kInconclusive);
    EXPECT_EQ(p.iterations, 0);
    EXPECT_FALSE(p.certified);
    EXPECT_NE(p.message.find("time budget"), std::string::npos) << p.message;
    EXPECT_GT(p.residual, 0.0);  // J_i and its gradient are still evaluated
  }
  // With no budget the same iterate is refuted: the budget, not the iterate, was the limit.
  EXPECT_EQ(NashCertifier(problem, CertificateOptions{}).Certify(iterate).status,
            CertificateStatus::kNotCertified);
}

TEST(NashCertificate, GapFoundBeforeTheBudgetRanOutRefutesTheSolution) {
  const auto problem = testing::TwoUnicyclesSwapping();
  const IlqResults iterate = SolveWith(problem, 2, 0.5);
  CertificateOptions options;
  options.max_time_s = 0.5;  // ample for one step, even in a sanitizer build
  NashCertifier certifier(problem, options);
  // Player 0's first accepted step takes longer than the whole budget.
  certifier.SetProgressCallback([](const CertificateProgress& progress) {
    if (progress.player == 0 && progress.iterations == 1 && !progress.finished) {
      std::this_thread::sleep_for(std::chrono::milliseconds(600));
    }
  });
  const CertificateResults& c = certifier.Certify(iterate);
  const PlayerCertificate& p0 = c.players[0];
  EXPECT_EQ(p0.status, BestResponseStatus::kInconclusive);
  EXPECT_EQ(p0.iterations, 1);
  EXPECT_GT(p0.relative_nash_gap, options.relative_gap_threshold);
  // The deviation found is a real one: its cost by an independent rollout.
  EXPECT_NEAR(DeviationCost(*problem, iterate.trajectory, iterate.feedback, 0,
                            PlayerInputs(*problem, p0.best_response, 0)),
              p0.best_response_cost, 1e-9 * std::abs(p0.best_response_cost));
  EXPECT_EQ(c.players[1].status, BestResponseStatus::kInconclusive);
  EXPECT_EQ(c.status, CertificateStatus::kNotCertified);
}

TEST(NashCertificate, ProgressReportsEveryStepAndEachPlayersEnd) {
  const auto problem = testing::TwoUnicyclesSwapping();
  const IlqResults iterate = SolveWith(problem, 2, 0.5);
  NashCertifier certifier(problem, CertificateOptions{});
  std::vector<CertificateProgress> reports;
  certifier.SetProgressCallback([&](const CertificateProgress& p) { reports.push_back(p); });
  const CertificateResults& c = certifier.Certify(iterate);
  for (int i = 0; i < 2; ++i) {
    std::vector<CertificateProgress> own;
    for (const CertificateProgress& p : reports) {
      if (p.player == i) own.push_back(p);
    }
    const PlayerCertificate& result = c.players[i];
    ASSERT_EQ(own.size(), static_cast<std::size_t>(result.iterations + 1)) << "player " << i;
    for (std::size_t r = 0; r < own.size(); ++r) {
      EXPECT_EQ(own[r].num_players, 2);
      EXPECT_EQ(own[r].finished, r + 1 == own.size());
      EXPECT_EQ(own[r].iterations, std::min<int>(r + 1, result.iterations));
      EXPECT_EQ(own[r].cost, result.cost);
      if (r == 0) continue;
      EXPECT_LE(own[r].best_response_cost, own[r - 1].best_response_cost);
      EXPECT_GE(own[r].elapsed_s, own[r - 1].elapsed_s);
    }
    EXPECT_EQ(own.back().best_response_cost, result.best_response_cost);
  }
}

/// Heap allocations between consecutive best-response iterations of each player, read in
/// the progress callback (which itself allocates nothing).
void ExpectBestResponseIterationsDoNotAllocate(std::shared_ptr<const GameProblem> problem,
                                               const IlqResults& iterate) {
  NashCertifier certifier(problem, CertificateOptions{});
  std::vector<std::vector<std::size_t>> counts(problem->dims().num_players());
  for (auto& c : counts) c.reserve(CertificateOptions{}.max_iterations + 2);
  certifier.SetProgressCallback([&](const CertificateProgress& p) {
    if (!p.finished) counts[p.player].push_back(testing::AllocationCount());
  });
  certifier.Certify(iterate);
  for (std::size_t i = 0; i < counts.size(); ++i) {
    // Each iteration rebuilds the model, runs the Riccati pass over every stage and a line
    // search: K = problem->horizon stages that may not touch the heap.
    ASSERT_GE(counts[i].size(), 3u) << "player " << i << ": too few iterations to tell";
    for (std::size_t p = 1; p < counts[i].size(); ++p) {
      EXPECT_EQ(counts[i][p], counts[i][0]) << "player " << i << ", iteration " << p + 1;
    }
  }
}

TEST(NashCertificate, BestResponseIterationsDoNotAllocate) {
  if (!testing::AllocationCountingEnabled()) GTEST_SKIP() << "allocation counting unavailable";
  const auto problem = CoupledUnicycles();
  ExpectBestResponseIterationsDoNotAllocate(problem, SolveWith(problem, 2, 0.5));
  // Flat coordinates: transformed costs with ξ–z cross terms H_ij.
  const FlatGame flat = MakeTransformedFlatGame(*testing::TwoUnicyclesSwapping(), false);
  ExpectBestResponseIterationsDoNotAllocate(flat.problem, SolveWith(flat.problem, 2, 0.5));
}

TEST(NashCertificate, RejectsMalformedSolutions) {
  const auto problem = CoupledLqGame();
  const IlqResults solved = SolveWith(problem, 5);
  NashCertifier certifier(problem, CertificateOptions{});
  const int K = problem->horizon;
  ExpectInvalid(
      [&] {
        Trajectory t = solved.trajectory;
        t.states.conservativeResize(Eigen::NoChange, K);
        certifier.Certify(t, solved.feedback);
      },
      Needles{"solution states", "4 x 31"});
  ExpectInvalid(
      [&] {
        Trajectory t = solved.trajectory;
        t.controls.conservativeResize(1, Eigen::NoChange);
        certifier.Certify(t, solved.feedback);
      },
      Needles{"solution controls", "2 x 30"});
  ExpectInvalid(
      [&] {
        std::vector<Matrix> P = solved.feedback;
        P.pop_back();
        certifier.Certify(solved.trajectory, P);
      },
      Needles{"feedback", "30 gains"});
  ExpectInvalid(
      [&] {
        std::vector<Matrix> P = solved.feedback;
        P[3] = Matrix::Zero(2, 3);
        certifier.Certify(solved.trajectory, P);
      },
      Needles{"feedback gain 3", "2 x 4"});
  ExpectInvalid(
      [&] {
        Trajectory t = solved.trajectory;
        t.controls(1, 7) = std::numeric_limits<double>::quiet_NaN();
        certifier.Certify(t, solved.feedback);
      },
      "controls are not all finite");
  ExpectInvalid(
      [&] {
        Trajectory t = solved.trajectory;
        t.controls(1, 7) += 0.1;  // no longer the trajectory's own rollout
        certifier.Certify(t, solved.feedback);
      },
      Needles{"not the rollout", "step 8"});
}

TEST(NashCertificate, RejectsInvalidOptions) {
  const auto problem = CoupledLqGame();
  auto with = [&](auto change) {
    return [&problem, change] {
      CertificateOptions options;
      change(options);
      NashCertifier(problem, options);
    };
  };
  ExpectInvalid(with([](CertificateOptions& o) { o.max_iterations = -1; }), "max_iterations");
  ExpectInvalid(with([](CertificateOptions& o) { o.tolerance = 0.0; }), "tolerance");
  ExpectInvalid(with([](CertificateOptions& o) { o.relative_gap_threshold = -1e-3; }),
                "relative_gap_threshold");
  ExpectInvalid(with([](CertificateOptions& o) { o.armijo_fraction = 0.5; }), "armijo_fraction");
  ExpectInvalid(with([](CertificateOptions& o) { o.damping_growth = 1.0; }), "damping_growth");
  ExpectInvalid(with([](CertificateOptions& o) { o.max_damping = 1e-9; }), "max_damping");
  ExpectInvalid(with([](CertificateOptions& o) { o.max_time_s = 0.0; }), "max_time_s");
  ExpectInvalid(with([](CertificateOptions& o) { o.max_time_s = std::nan(""); }), "max_time_s");
  ExpectInvalid([] { NashCertifier(nullptr, CertificateOptions{}); }, "problem is null");
}

}  // namespace
}  // namespace flinq
