// SPDX-License-Identifier: BSD-3-Clause
#include "solve_glue.hpp"

#include "flinq/scenarios/bundled.hpp"

namespace flinq::python {

std::vector<std::string> BundledNames() {
  std::vector<std::string> names;
  for (const BundledScenario& bundled : BundledScenarios()) names.emplace_back(bundled.name);
  return names;
}

GameHandle LoadBundled(const std::string& name) {
  for (const BundledScenario& bundled : BundledScenarios()) {
    if (name == bundled.name) return LoadGame(name);
  }
  std::string known;
  for (const std::string& bundled : BundledNames()) known += (known.empty() ? "" : ", ") + bundled;
  throw ScenarioError("no bundled game \"" + name + "\" (bundled: " + known + ")");
}

GameHandle LoadGame(const std::string& name_or_path) {
  return std::make_shared<const ScenarioSource>(LoadScenarioSource(name_or_path));
}

GameHandle ParseGame(const std::string& text, const std::string& source) {
  return std::make_shared<const ScenarioSource>(
      ScenarioSource{text, source, ParseScenario(text, source)});
}

GameHandle WithOptions(const GameHandle& game, const ScenarioOverrides& overrides) {
  // Parsed with the overrides, so that messages name them rather than the edited text.
  Scenario nominal = ParseScenario(game->text, game->source, overrides);
  return std::make_shared<const ScenarioSource>(ScenarioSource{
      OverrideScenarioText(game->text, game->source, overrides), game->source, std::move(nominal)});
}

std::shared_ptr<const Solution> Solve(const GameHandle& game, const std::string& solver,
                                      const std::optional<Vector>& x0, const Solution* warm_start,
                                      const OptionOverrides& overrides) {
  const SolverKind kind = ParseSolverKind(solver);
  // One parsed game serves every x0: the solver starts its costs at x0 (ScenarioSolver).
  std::shared_ptr<const Scenario> scenario(game, &game->nominal);
  const IlqOptions options = ResolveOptions(*scenario, kind, overrides);
  SolveOutcome outcome = ScenarioSolver(*scenario, kind, options)
                             .Solve(x0 ? *x0 : scenario->baseline->initial_state,
                                    warm_start ? &warm_start->outcome : nullptr);
  return std::make_shared<const Solution>(Solution{std::move(scenario), std::move(outcome)});
}

CertificateResults Certify(const Solution& solution, const CertificateOptions& options) {
  return CertifyOutcome(*solution.scenario, solution.outcome, options);
}

}  // namespace flinq::python
