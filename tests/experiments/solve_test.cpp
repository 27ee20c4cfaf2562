// SPDX-License-Identifier: BSD-3-Clause
// Solving scenarios through the experiments layer, and the result JSON's round trip.
#include "flinq/experiments/solve.hpp"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "flinq/scenarios/bundled.hpp"

namespace flinq {
namespace {

TEST(SolveScenario, ResultJsonRoundTripsWithTheRightShapes) {
  const Scenario scenario = LoadScenario("two_unicycles");
  for (SolverKind kind : {SolverKind::kBaseline, SolverKind::kFlat}) {
    const SolveOutcome outcome =
        SolveScenario(scenario, kind, ResolveOptions(scenario, kind, OptionOverrides{}));
    ASSERT_TRUE(outcome.results.converged()) << outcome.results.message;
    const nlohmann::json json = nlohmann::json::parse(ResultJson(scenario, outcome));
    EXPECT_EQ(json.at("scenario"), "two_unicycles");
    EXPECT_EQ(json.at("solver"), ToString(kind));
    EXPECT_EQ(json.at("status"), "converged");
    EXPECT_EQ(json.at("iterations"), outcome.results.iterations);
    EXPECT_DOUBLE_EQ(json.at("dt").get<double>(), 0.1);
    EXPECT_EQ(json.at("log").size(), outcome.results.log.size());
    EXPECT_EQ(json.at("log")[0].at("costs").size(), 2u);
    const int K = scenario.baseline->horizon;
    ASSERT_EQ(json.at("players").size(), 2u);
    for (const auto& player : json.at("players")) {
      EXPECT_EQ(player.at("model"), "Unicycle4D");
      EXPECT_EQ(player.at("states").size(), static_cast<std::size_t>(K + 1));
      EXPECT_EQ(player.at("states")[0].size(), 4u);
      EXPECT_EQ(player.at("controls").size(), static_cast<std::size_t>(K));
      EXPECT_EQ(player.at("controls")[0].size(), 2u);
      EXPECT_EQ(player.contains("flat_states"), kind == SolverKind::kFlat);
      if (kind == SolverKind::kFlat) {
        EXPECT_EQ(player.at("flat_states").size(), static_cast<std::size_t>(K + 1));
        EXPECT_EQ(player.at("flat_controls")[0].size(), 2u);
      }
    }
    // The first state is the scenario's initial state.
    EXPECT_DOUBLE_EQ(json.at("players")[1].at("states")[0][0].get<double>(), 10.0);
    EXPECT_GT(json.at("minimum_distance").get<double>(), 1.0);
  }
}

TEST(SolveScenario, OverridesReachTheSolverAndAreValidated) {
  const Scenario scenario = LoadScenario("two_unicycles");
  OptionOverrides overrides;
  overrides.eta0 = 0.3;
  overrides.max_iterations = 7;
  const IlqOptions options = ResolveOptions(scenario, SolverKind::kFlat, overrides);
  EXPECT_DOUBLE_EQ(options.initial_step, 0.3);
  EXPECT_EQ(options.max_iterations, 7);
  overrides.eta0 = 2.0;
  EXPECT_THROW(ResolveOptions(scenario, SolverKind::kFlat, overrides), InvalidArgument);
  EXPECT_THROW(ParseSolverKind("fast"), InvalidArgument);
}

}  // namespace
}  // namespace flinq
