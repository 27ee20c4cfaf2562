// SPDX-License-Identifier: BSD-3-Clause
// Every bundled game's equilibrium, from either solver, certifies as a local feedback Nash
// equilibrium of the game that solver solved; the games' zero-input starts do not.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <ostream>
#include <string>

#include "flinq/experiments/solve.hpp"
#include "flinq/scenarios/bundled.hpp"
#include "flinq/solver/nash_certificate.hpp"

namespace flinq {
namespace {

struct GameCase {
  std::string game;
  SolverKind solver;
};

void PrintTo(const GameCase& c, std::ostream* os) { *os << c.game << " " << ToString(c.solver); }

std::string Name(const ::testing::TestParamInfo<GameCase>& info) {
  return info.param.game + "_" + ToString(info.param.solver);
}

const GameProblem& SolvedGame(const Scenario& scenario, SolverKind solver) {
  return solver == SolverKind::kBaseline ? *scenario.baseline : *scenario.flat.problem;
}

class CertifiedGame : public ::testing::TestWithParam<GameCase> {};

TEST_P(CertifiedGame, EquilibriumCertifies) {
  const GameCase& c = GetParam();
  const Scenario scenario = LoadScenario(c.game);
  SolveOutcome outcome =
      SolveScenario(scenario, c.solver, ResolveOptions(scenario, c.solver, OptionOverrides{}));
  ASSERT_EQ(outcome.results.status, SolveStatus::kConverged) << outcome.results.message;
  outcome.certificate = CertifyOutcome(scenario, outcome);
  const CertificateResults& certificate = *outcome.certificate;
  ASSERT_EQ(certificate.players.size(), scenario.players.size());
  for (std::size_t i = 0; i < certificate.players.size(); ++i) {
    const PlayerCertificate& p = certificate.players[i];
    const std::string& who = scenario.players[i].name;
    EXPECT_EQ(p.status, BestResponseStatus::kConverged) << who << ": " << p.message;
    // The certificate measures the solver's own J_i, in the solver's coordinates.
    EXPECT_NEAR(p.cost, outcome.results.player_costs(i), 1e-9 * std::abs(p.cost)) << who;
    EXPECT_GE(p.nash_gap, 0.0) << who;
    EXPECT_LE(p.relative_nash_gap, 1e-3)
        << who << ": J_i " << p.cost << ", best response " << p.best_response_cost;
    EXPECT_TRUE(p.certified) << who;
  }
  EXPECT_TRUE(certificate.certified);
  EXPECT_EQ(certificate.status, CertificateStatus::kCertified);

  // The result file carries the certificate.
  const nlohmann::json json = nlohmann::json::parse(ResultJson(scenario, outcome));
  ASSERT_TRUE(json.contains("certificate"));
  const nlohmann::json& section = json["certificate"];
  EXPECT_EQ(section["certified"], true);
  EXPECT_EQ(section["status"], "certified");
  EXPECT_EQ(section["relative_gap_threshold"], 1e-3);
  ASSERT_EQ(section["players"].size(), scenario.players.size());
  for (std::size_t i = 0; i < scenario.players.size(); ++i) {
    const nlohmann::json& p = section["players"][i];
    EXPECT_EQ(p["name"], scenario.players[i].name);
    EXPECT_DOUBLE_EQ(p["relative_nash_gap"].get<double>(),
                     certificate.players[i].relative_nash_gap);
    EXPECT_DOUBLE_EQ(p["best_response_cost"].get<double>(),
                     certificate.players[i].best_response_cost);
    for (const char* key : {"cost", "nash_gap", "residual", "iterations", "status", "certified"}) {
      EXPECT_TRUE(p.contains(key)) << key;
    }
  }
}

TEST_P(CertifiedGame, ZeroInputStartIsNotCertified) {
  const GameCase& c = GetParam();
  const Scenario scenario = LoadScenario(c.game);
  const GameProblem& game = SolvedGame(scenario, c.solver);
  const GameDims& d = game.dims();
  Trajectory zero(d.nx(), d.nu(), game.horizon);
  zero.states.col(0) = game.initial_state;
  auto data = game.dynamics->CreateData();
  for (int k = 0; k < game.horizon; ++k) {
    game.dynamics->Step(zero.states.col(k), zero.controls.col(k), zero.states.col(k + 1), *data);
  }
  CertificateOptions options;
  options.max_iterations = 10;  // enough to find a gap, which is all this asserts
  NashCertifier certifier(
      c.solver == SolverKind::kBaseline ? scenario.baseline : scenario.flat.problem, options);
  const CertificateResults& certificate =
      certifier.Certify(zero, std::vector<Matrix>(game.horizon, Matrix::Zero(d.nu(), d.nx())));
  EXPECT_FALSE(certificate.certified);
  // Not merely inconclusive: some player found a cheaper deviation beyond the threshold.
  EXPECT_EQ(certificate.status, CertificateStatus::kNotCertified);
  EXPECT_GT(certificate.max_relative_gap, 1e-3);
}

// Every bundled game × solver at its defaults: converged under the stationarity test must
// mean certified (issue "converged means Nash"; docs/algorithm.md).
INSTANTIATE_TEST_SUITE_P(
    AllGames, CertifiedGame,
    ::testing::Values(GameCase{"two_unicycles", SolverKind::kBaseline},
                      GameCase{"two_unicycles", SolverKind::kFlat},
                      GameCase{"intersection", SolverKind::kBaseline},
                      GameCase{"intersection", SolverKind::kFlat},
                      GameCase{"overtaking", SolverKind::kBaseline},
                      GameCase{"overtaking", SolverKind::kFlat},
                      GameCase{"roundabout", SolverKind::kBaseline},
                      GameCase{"roundabout", SolverKind::kFlat}),
    Name);

}  // namespace
}  // namespace flinq
