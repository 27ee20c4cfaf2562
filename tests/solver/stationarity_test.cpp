// SPDX-License-Identifier: BSD-3-Clause
// The solver's per-iterate stationarity measure is the certifier's exact gradient residual,
// and `converged` under the stationarity test means the certificate's relative gap is small.
#include "flinq/solver/stationarity.hpp"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "flinq/scenarios/bundled.hpp"
#include "flinq/solver/ilq_solver.hpp"
#include "flinq/solver/nash_certificate.hpp"
#include "support/alloc_counter.hpp"
#include "support/games.hpp"
#include "support/random.hpp"

namespace flinq {
namespace {

struct Case {
  std::string game;
  bool flat;
};

std::string Name(const ::testing::TestParamInfo<Case>& info) {
  return info.param.game + (info.param.flat ? "_flat" : "_baseline");
}

class Stationarity : public ::testing::TestWithParam<Case> {
 protected:
  void SetUp() override {
    const Scenario scenario = LoadScenario(GetParam().game);
    problem_ = GetParam().flat ? scenario.flat.problem : scenario.baseline;
    options_ = GetParam().flat ? scenario.flat_options : scenario.baseline_options;
  }
  std::shared_ptr<const GameProblem> problem_;
  IlqOptions options_;
};

// The adjoint recursion of stationarity.hpp written out player by player on dense A and B.
void ReferenceStationarity(const LqGame& game, const std::vector<Matrix>& feedback,
                           const Vector& costs, Vector& norms, Vector& measures) {
  const GameDims& d = game.dims;
  for (int i = 0; i < d.num_players(); ++i) {
    const int o = d.input_offset(i), m = d.input_dim(i);
    double squared = 0.0, newton = 0.0;
    Vector lambda = game.terminal[i].l;
    for (int k = game.horizon() - 1; k >= 0; --k) {
      const LqStage& stage = game.stages[k];
      const StageQuadratic& q = stage.costs[i];
      const Vector b = stage.B.transpose() * lambda;
      const Vector g = q.r[i] + b.segment(o, m);
      squared += g.squaredNorm();
      Eigen::LLT<Matrix> llt(q.R[i]);
      if (llt.info() == Eigen::Success) {
        newton += 0.5 * g.dot(llt.solve(g));
      } else {
        const double floor = std::max(q.R[i].diagonal().cwiseAbs().maxCoeff(), 1.0) * 1e-12;
        newton +=
            0.5 * (g.array().square() / q.R[i].diagonal().cwiseAbs().array().max(floor)).sum();
      }
      Vector next = q.l + stage.A.transpose() * lambda;
      for (int j = 0; j < d.num_players(); ++j) {
        if (j == i) continue;
        Vector w = b.segment(d.input_offset(j), d.input_dim(j));
        if (game.reads_input[i][j]) w += q.r[j];
        next -= feedback[k].middleRows(d.input_offset(j), d.input_dim(j)).transpose() * w;
      }
      lambda = next;
    }
    norms(i) = std::sqrt(squared);
    measures(i) = newton / std::max(std::abs(costs(i)), std::numeric_limits<double>::epsilon());
  }
}

// Five players (two groups of lanes) of mixed sizes, per-player sparsity with NaN in every
// block the evaluator must not read, some R_ii indefinite, some players reading others'
// inputs: the evaluator agrees with the dense reference to rounding and allocates nothing.
TEST(StationarityEvaluator, EqualsTheDenseRecursionReadingOnlyDeclaredBlocks) {
  const GameDims d({3, 2, 4, 1, 2}, {2, 1, 2, 3, 1});
  const int K = 7, n = d.num_players();
  std::mt19937 rng(20261225);
  LqGame game(d, K), dense(d, K);
  game.sparsity = dense.sparsity = JacobianSparsity::PerPlayer(d);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::vector<Matrix> feedback;
  for (int k = 0; k < K; ++k) {
    LqStage &stage = game.stages[k], &plain = dense.stages[k];
    stage.A.setConstant(nan);
    stage.B.setConstant(nan);
    plain.A.setZero();
    plain.B.setZero();
    for (int j = 0; j < n; ++j) {
      const int xo = d.state_offset(j), nj = d.state_dim(j);
      const int uo = d.input_offset(j), mj = d.input_dim(j);
      stage.A.block(xo, xo, nj, nj) = plain.A.block(xo, xo, nj, nj) =
          testing::UniformMatrix(rng, nj, nj, -1.0, 1.0);
      stage.B.block(xo, uo, nj, mj) = plain.B.block(xo, uo, nj, mj) =
          testing::UniformMatrix(rng, nj, mj, -1.0, 1.0);
    }
    for (int i = 0; i < n; ++i) {
      StageQuadratic& q = stage.costs[i];
      q.l = testing::UniformVector(rng, d.nx(), -1.0, 1.0);
      for (int j = 0; j < n; ++j) q.r[j] = testing::UniformVector(rng, d.input_dim(j), -1.0, 1.0);
      const Matrix F = testing::UniformMatrix(rng, d.input_dim(i), d.input_dim(i), -1.0, 1.0);
      q.R[i] = F * F.transpose() + 0.1 * Matrix::Identity(d.input_dim(i), d.input_dim(i));
      if ((i + k) % 4 == 0) q.R[i](0, 0) = -0.5;  // not positive definite: the |diagonal|
      plain.costs[i] = q;
    }
    feedback.push_back(testing::UniformMatrix(rng, d.nu(), d.nx(), -1.0, 1.0));
  }
  for (int i = 0; i < n; ++i) {
    game.terminal[i].l = dense.terminal[i].l = testing::UniformVector(rng, d.nx(), -1.0, 1.0);
    for (int j = 0; j < n; ++j) {
      game.reads_input[i][j] = dense.reads_input[i][j] = (i == j || (i + j) % 2 == 1);
    }
  }
  const Vector costs = testing::UniformVector(rng, n, 1.0, 2.0);
  Vector norms(n), measures(n), expected_norms(n), expected_measures(n);
  ReferenceStationarity(dense, feedback, costs, expected_norms, expected_measures);
  StationarityEvaluator evaluator(d);
  const std::size_t before = testing::AllocationCount();
  evaluator.Evaluate(game, feedback, costs, norms, measures);
  if (testing::AllocationCountingEnabled()) {
    EXPECT_EQ(testing::AllocationCount(), before);
  }
  for (int i = 0; i < n; ++i) {
    EXPECT_NEAR(norms(i), expected_norms(i), 1e-12 * expected_norms(i)) << "player " << i;
    EXPECT_NEAR(measures(i), expected_measures(i), 1e-12 * expected_measures(i)) << "player " << i;
  }
}

// At iterates returned after a random number of iterations, ‖∇_{u_i} J_i‖ as the solver
// computes it from its LQ game equals the certifier's adjoint gradient of the closed loop.
TEST_P(Stationarity, GradientNormEqualsCertifierResidual) {
  std::mt19937 rng(20261215);
  std::uniform_int_distribution<int> iterations(1, 12);
  CertificateOptions evaluate_only;
  evaluate_only.max_iterations = 0;
  NashCertifier certifier(problem_, evaluate_only);
  for (int trial = 0; trial < 3; ++trial) {
    IlqOptions options = options_;
    options.max_iterations = iterations(rng);
    options.stall_window = 0;
    IlqSolver solver(problem_, options);
    const IlqResults& results = solver.Solve();
    if (results.status != SolveStatus::kMaxIterations) continue;  // converged early
    const CertificateResults& certificate = certifier.Certify(results);
    for (int i = 0; i < problem_->dims().num_players(); ++i) {
      const double residual = certificate.players[i].residual;
      EXPECT_NEAR(results.gradient_norms(i), residual, 1e-6 * residual)
          << "player " << i << " after " << options.max_iterations << " iterations";
      EXPECT_EQ(results.gradient_norm_log(i, results.returned_iteration),
                results.gradient_norms(i));
    }
    EXPECT_EQ(results.log[results.returned_iteration].stationarity,
              results.stationarity.maxCoeff());
  }
}

// Each iterate's logged J_i are its own: the line search's costs of an accepted trial, which
// the solver keeps instead of costing the iterate again, are those of the trial it accepted
// (and without trial evaluations, stationarity_backtracks = 0, the iterate is costed).
TEST_P(Stationarity, EveryLoggedCostIsThatOfItsIterate) {
  GameData data = problem_->CreateData();
  problem_->Start(problem_->initial_state, data);
  Vector costs(problem_->dims().num_players());
  for (int backtracks : {options_.stationarity_backtracks, 0}) {
    IlqOptions options = options_;
    options.stationarity_backtracks = backtracks;
    std::vector<Trajectory> iterates;
    IlqSolver solver(problem_, options);
    solver.SetIterationCallback(
        [&](const IterationRecord&, const Trajectory& iterate) { iterates.push_back(iterate); });
    const IlqResults& results = solver.Solve();
    ASSERT_EQ(static_cast<int>(iterates.size()), results.cost_log.cols());
    for (std::size_t p = 0; p < iterates.size(); ++p) {
      problem_->Costs(iterates[p], costs, data);
      EXPECT_EQ(costs, results.cost_log.col(static_cast<int>(p)))
          << "iterate " << p << ", stationarity_backtracks " << backtracks;
    }
  }
}

// The zero-input start is far from an equilibrium and the measure says so.
TEST_P(Stationarity, ZeroInputStartIsNotStationary) {
  IlqOptions options = options_;
  options.max_iterations = 1;
  IlqSolver solver(problem_, options);
  const IlqResults& results = solver.Solve();
  ASSERT_GE(results.log.size(), 1u);
  EXPECT_GT(results.stationarity_log.col(0).maxCoeff(), 100 * options.stationarity_tolerance);
}

// A line search's trial builds the LQ game with the gradients only
// (GameProblem::QuadraticizeGradients): σ_i and ‖g_i‖ from it are the full build's, bit for
// bit, at every iterate of a solve, though every Hessian the evaluation should not read is NaN;
// and Quadraticize completes that game to the full build.
TEST_P(Stationarity, TrialEvaluationEqualsTheFullBuild) {
  const GameDims& d = problem_->dims();
  const int K = problem_->horizon, n = d.num_players();
  std::vector<Trajectory> iterates;
  IlqSolver solver(problem_, options_);
  solver.SetIterationCallback(
      [&](const IterationRecord&, const Trajectory& iterate) { iterates.push_back(iterate); });
  const IlqResults& results = solver.Solve();
  ASSERT_GE(iterates.size(), 3u);
  GameData full_data = problem_->CreateData(), trial_data = problem_->CreateData();
  LqGame full(d, K), trial(d, K);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      full.reads_input[i][j] = trial.reads_input[i][j] = problem_->costs[i]->ReadsInput(j);
    }
  }
  StationarityEvaluator evaluator(d);
  Vector costs(n), full_norms(n), full_measures(n), trial_norms(n), trial_measures(n);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (const Trajectory& iterate : iterates) {
    for (LqStage& stage : trial.stages) {
      for (int i = 0; i < n; ++i) {
        StageQuadratic& q = stage.costs[i];
        q.Q.setConstant(nan);
        for (int j = 0; j < n; ++j) {
          if (!trial.reads_input[i][j]) continue;  // zero blocks that no build writes
          q.H[j].setConstant(nan);
          if (j != i) q.R[j].setConstant(nan);
        }
      }
    }
    problem_->Costs(iterate, costs, full_data);
    problem_->Linearize(iterate, full, full_data);
    problem_->Quadraticize(iterate, full, full_data);
    problem_->Linearize(iterate, trial, trial_data);
    problem_->QuadraticizeGradients(iterate, trial, trial_data);
    evaluator.Evaluate(full, results.feedback, costs, full_norms, full_measures);
    evaluator.Evaluate(trial, results.feedback, costs, trial_norms, trial_measures);
    EXPECT_TRUE(trial_norms == full_norms)
        << trial_norms.transpose() << " vs " << full_norms.transpose();
    EXPECT_TRUE(trial_measures == full_measures)
        << trial_measures.transpose() << " vs " << full_measures.transpose();
    problem_->Quadraticize(iterate, trial, trial_data);
    for (int k = 0; k < K; ++k) {
      for (int i = 0; i < n; ++i) {
        const StageQuadratic &a = trial.stages[k].costs[i], &b = full.stages[k].costs[i];
        EXPECT_TRUE(a.Q == b.Q && a.l == b.l) << "stage " << k << ", player " << i;
        for (int j = 0; j < n; ++j) {
          EXPECT_TRUE(a.R[j] == b.R[j] && a.r[j] == b.r[j] && a.H[j] == b.H[j])
              << "stage " << k << ", player " << i << ", input " << j;
        }
      }
    }
  }
}

// Converged means Nash: a solve that passes the stationarity test certifies.
TEST_P(Stationarity, ConvergedSolveCertifies) {
  IlqSolver solver(problem_, options_);
  const IlqResults& results = solver.Solve();
  ASSERT_EQ(results.status, SolveStatus::kConverged) << results.message;
  EXPECT_LE(results.stationarity.maxCoeff(), options_.stationarity_tolerance);
  NashCertifier certifier(problem_, CertificateOptions{});
  const CertificateResults& certificate = certifier.Certify(results);
  EXPECT_TRUE(certificate.certified) << "largest relative gap " << certificate.max_relative_gap;
  EXPECT_LE(certificate.max_relative_gap, 1e-3);
}

INSTANTIATE_TEST_SUITE_P(
    BundledGames, Stationarity,
    ::testing::Values(Case{"two_unicycles", false}, Case{"two_unicycles", true},
                      Case{"intersection", false}, Case{"intersection", true},
                      Case{"overtaking", false}, Case{"overtaking", true},
                      Case{"roundabout", false}, Case{"roundabout", true}),
    Name);

// σ_i is relative to |J_i|, floored at machine epsilon: a player at rounding-level cost has
// nothing to gain and is stationary, while a small but real cost is still measured relatively.
// (Without the floor the first case's σ is 0.5: a quadratic's predicted relative decrease near
// a minimum of value 0.)
TEST(StationarityTest, APlayerAtRoundingLevelCostHasNothingToGain) {
  const GameDims dims({1}, {1});
  LqGame game(dims, 1);
  game.stages[0].A.setIdentity();
  game.stages[0].B.setIdentity();
  game.stages[0].costs[0].R[0].setIdentity();
  StationarityEvaluator evaluator(dims);
  const std::vector<Matrix> feedback{Matrix::Zero(1, 1)};
  Vector norms(1), measures(1);
  for (const auto [gradient, cost, expected] :
       {std::array<double, 3>{1e-16, 1e-32, 0.5e-32 / std::numeric_limits<double>::epsilon()},
        std::array<double, 3>{1e-3, 1e-6, 0.5}}) {
    game.stages[0].costs[0].r[0].setConstant(gradient);
    evaluator.Evaluate(game, feedback, Vector::Constant(1, cost), norms, measures);
    EXPECT_DOUBLE_EQ(norms(0), gradient);
    EXPECT_NEAR(measures(0), expected, 1e-12 * expected) << "cost " << cost;
  }
}

// An untuned merge whose front car is alone on its lane at its nominal speed (J ≈ 4e-32):
// both solvers converge within a few iterations once the others have, and certify.
TEST(StationarityTest, AGameWithAPlayerAtItsGlobalMinimumConvergesPromptly) {
  const Scenario scenario = LoadScenarioFile(std::string(FLINQ_SOURCE_DIR) +
                                             "/scenarios/untuned/highway_merge_3car.json");
  for (bool flat : {false, true}) {
    const auto problem = flat ? scenario.flat.problem : scenario.baseline;
    IlqSolver solver(problem, flat ? scenario.flat_options : scenario.baseline_options);
    const IlqResults& results = solver.Solve();
    ASSERT_EQ(results.status, SolveStatus::kConverged) << results.message;
    EXPECT_LT(results.player_costs(0), 1e-20);  // the premise: the front car has nothing to gain
    EXPECT_LE(results.iterations, 20) << (flat ? "flat" : "baseline");  // about 100 without
    NashCertifier certifier(problem, CertificateOptions{});
    EXPECT_TRUE(certifier.Certify(results).certified) << (flat ? "flat" : "baseline");
  }
}

// The paper's trajectory test stops intersection/baseline and two_unicycles/baseline where a
// player can still gain; the stationarity test does not accept those points.
TEST(StationarityTest, CatchesThePaperTestsFalsePositives) {
  for (const char* game : {"intersection", "two_unicycles"}) {
    const Scenario scenario = LoadScenario(game);
    IlqOptions paper = IlqOptions::Paper();
    paper.initial_step = scenario.baseline_options.initial_step;
    paper.trust_region = scenario.baseline_options.trust_region;
    paper.trust_region_dims = scenario.baseline_options.trust_region_dims;
    paper.convergence_tolerance = scenario.baseline_options.convergence_tolerance;
    paper.max_iterations = scenario.baseline_options.max_iterations;
    IlqSolver solver(scenario.baseline, paper);
    const IlqResults& results = solver.Solve();
    ASSERT_EQ(results.status, SolveStatus::kConverged) << game << ": " << results.message;
    NashCertifier certifier(scenario.baseline, CertificateOptions{});
    EXPECT_FALSE(certifier.Certify(results).certified) << game;
    EXPECT_GT(results.stationarity.maxCoeff(), scenario.baseline_options.stationarity_tolerance)
        << game;
  }
}

// Three unicycles swapping places on a circle: started exactly symmetric, every gradient
// vanishes where all drive through the center, a saddle; the solve must not call it converged.
// Restarted from the certificate's best deviation there (the default), or with the symmetry
// broken, it reaches certified equilibria.
TEST(StationarityTest, SymmetricStartIsNeverAFalseConvergence) {
  for (double offset : {0.0, 0.1}) {
    const Scenario scenario = testing::ThreeUnicyclesOnACircle(offset);
    for (bool flat : {false, true}) {
      const auto problem = flat ? scenario.flat.problem : scenario.baseline;
      IlqOptions options = flat ? scenario.flat_options : scenario.baseline_options;
      const std::string what =
          std::string(flat ? "flat" : "baseline") + ", offset " + std::to_string(offset);
      if (offset == 0.0) {
        IlqOptions no_escape = options;
        no_escape.saddle_escapes = 0;
        IlqSolver stopped(problem, no_escape);
        EXPECT_EQ(stopped.Solve().status, SolveStatus::kSaddlePoint) << what;
      }
      IlqSolver solver(problem, options);
      const IlqResults& results = solver.Solve();
      ASSERT_EQ(results.status, SolveStatus::kConverged) << what << ": " << results.message;
      EXPECT_EQ(results.saddle_escapes > 0, offset == 0.0) << what;
      NashCertifier certifier(problem, CertificateOptions{});
      EXPECT_TRUE(certifier.Certify(results).certified) << what;
    }
  }
}

// The same start with convexified steps: the baseline stalls and ends `saddle_point` at a
// point the certificate cannot certify (docs/algorithm.md, "Convexified steps"); the flat
// solve reaches a certified roundabout. Where each ends is round-off's choice, so the test
// asserts only what must hold everywhere: converged means certified.
TEST(StationarityTest, ConvexifiedStepsFromTheSymmetricStartNeverConvergeUncertified) {
  const Scenario scenario = testing::ThreeUnicyclesOnACircle(0.0);
  for (bool flat : {false, true}) {
    const auto problem = flat ? scenario.flat.problem : scenario.baseline;
    IlqOptions options = flat ? scenario.flat_options : scenario.baseline_options;
    options.convexify_steps = true;
    IlqSolver solver(problem, options);
    const IlqResults& results = solver.Solve();
    if (results.status != SolveStatus::kConverged) continue;
    NashCertifier certifier(problem, CertificateOptions{});
    EXPECT_TRUE(certifier.Certify(results).certified) << (flat ? "flat" : "baseline");
  }
}

}  // namespace
}  // namespace flinq
