// SPDX-License-Identifier: BSD-3-Clause
#include "flinq/mpc/simulate.hpp"

#include <algorithm>
#include <cmath>
#include <memory>

#include "flinq/core/check.hpp"

namespace flinq::mpc {
namespace {

/// The saved strategies v_k = −P_k s_k − α_k at step k and solver state s.
void Strategy(const SavedSolve& saved, int k, const VectorCRef& s, VectorRef v) {
  v.noalias() = -saved.P[k] * s;
  v -= saved.alpha.col(k);
}

void Measure(const Scenario& scenario, const SavedSolve& saved, ExecutedPolicy& policy) {
  policy.aborted = !policy.abort_reason.empty();
  policy.costs = RealizedCosts(scenario, policy.realized);
  policy.max_deviation = MaxPositionDeviation(scenario, policy.realized.states, saved.states);
  policy.minimum_distance = MinimumDistance(scenario, policy.realized.states);
}

}  // namespace

void SimulationOptions::Validate() const {
  FLINQ_THROW_UNLESS(std::isfinite(perturb_sigma) && perturb_sigma >= 0.0,
                     "--perturb: must be a finite number >= 0, got " << perturb_sigma);
  FLINQ_THROW_UNLESS(std::isfinite(disturbance_sigma) && disturbance_sigma >= 0.0,
                     "--disturbance: must be a finite number >= 0, got " << disturbance_sigma);
  FLINQ_THROW_UNLESS(runs >= 1, "--runs: must be >= 1, got " << runs);
}

Simulation Simulate(const ScenarioSource& game, const SavedSolve& saved,
                    const SimulationOptions& options) {
  options.Validate();
  const Scenario& scenario = game.nominal;
  CheckSameGame(scenario, saved);
  const bool flat = saved.solver == SolverKind::kFlat;
  const GameProblem& solved = flat ? *scenario.flat.problem : *scenario.baseline;
  const int K = saved.horizon;
  Simulation simulation;

  // The re-execution check, on the dynamics the solver planned with.
  Trajectory replayed;
  const StepControl strategy = [&](int k, const VectorCRef& s, VectorRef v, std::string&) {
    Strategy(saved, k, s, v);
    return true;
  };
  const std::string stopped =
      Rollout(*solved.dynamics, ProcessNoise{}, saved.solver_states.col(0), K, strategy, replayed);
  simulation.reexecution_error = stopped.empty()
                                     ? (replayed.states - saved.solver_states).cwiseAbs().maxCoeff()
                                     : std::numeric_limits<double>::infinity();

  // On the true dynamics: the feedback measures x_k and plays the strategy in the solver's
  // coordinates (flat: ξ = ξ(x), z from the strategy, u over the step from FlatInputHold).
  Vector s(solved.dims().nx()), v(solved.dims().nu());
  std::unique_ptr<FlatInputHold> hold;
  if (flat) hold = std::make_unique<FlatInputHold>(*scenario.flat.flat);
  const StepControl feedback = [&](int k, const VectorCRef& x, VectorRef u, std::string& reason) {
    if (!flat) {
      Strategy(saved, k, x, u);
      return true;
    }
    scenario.flat.flat->ToFlatState(x, s);
    if (!s.allFinite() || !solved.dynamics->IsAdmissible(s, &reason)) {
      reason = "the flat model is singular at step " + std::to_string(k) + ": " + reason;
      return false;
    }
    Strategy(saved, k, s, v);
    hold->Input(s, v, u);
    return true;
  };
  const StepControl open_loop = [&](int k, const VectorCRef&, VectorRef u, std::string&) {
    u = saved.controls.col(k);
    return true;
  };
  const Vector scales = ProcessNoiseScales(scenario);
  const std::vector<Vector> starts =
      SampleInitialStates(game, options.perturb_sigma, options.runs, options.seed);
  for (int r = 0; r < options.runs; ++r) {
    SimulationRun run;
    run.index = r;
    run.initial_state = starts[r];
    const ProcessNoise noise{options.disturbance_sigma, scales, options.seed, r};
    run.feedback.abort_reason =
        Rollout(*scenario.baseline->dynamics, noise, starts[r], K, feedback, run.feedback.realized);
    run.open_loop.abort_reason = Rollout(*scenario.baseline->dynamics, noise, starts[r], K,
                                         open_loop, run.open_loop.realized);
    Measure(scenario, saved, run.feedback);
    Measure(scenario, saved, run.open_loop);
    simulation.runs.push_back(std::move(run));
  }
  return simulation;
}

PolicySummary Summarize(const Simulation& simulation, bool feedback) {
  PolicySummary s;
  int finished = 0;
  for (const SimulationRun& run : simulation.runs) {
    const ExecutedPolicy& p = feedback ? run.feedback : run.open_loop;
    if (s.mean_costs.size() == 0) s.mean_costs = Vector::Zero(p.costs.size());
    if (p.aborted) {
      ++s.aborted_runs;
      continue;
    }
    ++finished;
    s.mean_costs += p.costs;
    s.mean_max_deviation += p.max_deviation;
    s.max_deviation = std::max(s.max_deviation, p.max_deviation);
    s.mean_minimum_distance += p.minimum_distance;
    s.minimum_distance = std::min(s.minimum_distance, p.minimum_distance);
  }
  const double n = finished;
  s.mean_costs /= n;  // NaN when every run aborted
  s.mean_max_deviation /= n;
  s.mean_minimum_distance /= n;
  return s;
}

}  // namespace flinq::mpc
