// SPDX-License-Identifier: BSD-3-Clause
// The solver's per-iterate stationarity measure is the certifier's exact gradient residual,
// and `converged` under the stationarity test means the certificate's relative gap is small.
#include <gtest/gtest.h>

#include <random>
#include <string>
#include <vector>

#include "flinq/scenarios/bundled.hpp"
#include "flinq/scenarios/circle_crossing.hpp"
#include "flinq/solver/ilq_solver.hpp"
#include "flinq/solver/nash_certificate.hpp"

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

// At iterates stopped after a random number of iterations, ‖∇_{u_i} J_i‖ as the solver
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
      EXPECT_EQ(results.gradient_norm_log(i, results.iterations), results.gradient_norms(i));
    }
    EXPECT_EQ(results.log.back().stationarity, results.stationarity.maxCoeff());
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
// With the symmetry broken the default test reaches certified equilibria.
TEST(StationarityTest, SymmetricStartIsNeverAFalseConvergence) {
  for (double offset : {0.0, 0.1}) {
    CircleCrossingConfig config;
    config.num_players = 3;
    config.heading_offset = offset;
    const Scenario scenario = MakeCircleCrossing(config);
    for (bool flat : {false, true}) {
      const auto problem = flat ? scenario.flat.problem : scenario.baseline;
      IlqSolver solver(problem, flat ? scenario.flat_options : scenario.baseline_options);
      const IlqResults& results = solver.Solve();
      const std::string what =
          std::string(flat ? "flat" : "baseline") + ", offset " + std::to_string(offset);
      if (offset == 0.0) {
        EXPECT_EQ(results.status, SolveStatus::kSaddlePoint) << what << ": " << results.message;
        continue;
      }
      ASSERT_EQ(results.status, SolveStatus::kConverged) << what << ": " << results.message;
      NashCertifier certifier(problem, CertificateOptions{});
      EXPECT_TRUE(certifier.Certify(results).certified) << what;
    }
  }
}

}  // namespace
}  // namespace flinq
