// SPDX-License-Identifier: BSD-3-Clause
#include "flinq/mpc/closed_loop.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <thread>

#include "flinq/core/check.hpp"
#include "flinq/core/percentile.hpp"

namespace flinq::mpc {
namespace {

ReplanRecord RecordOf(const Plan& plan, bool record_plan) {
  ReplanRecord r;
  r.step = plan.start_step;
  r.time_s = plan.start_time;
  r.latency_s = plan.latency_s;
  r.iterations = plan.iterations;
  r.cold_start = plan.cold_start;
  r.status = plan.status;
  r.solve_status = plan.solve_status;
  r.stationarity = plan.stationarity.size() ? plan.stationarity.maxCoeff() : 0.0;
  if (plan.stationarity.hasNaN()) r.stationarity = std::numeric_limits<double>::quiet_NaN();
  r.deadline_met = plan.deadline_met;
  r.cpu_time_s = plan.cpu_time_s;
  r.cpu_deadline_met = plan.cpu_deadline_met;
  r.message = plan.message;
  r.longest_piece_s = plan.longest_piece_s;
  if (record_plan) r.planned_states = plan.states;
  return r;
}

}  // namespace

void ClosedLoopOptions::Validate(int horizon) const {
  FLINQ_THROW_UNLESS(std::isfinite(duration_s), "--duration: must be finite");
  FLINQ_THROW_UNLESS(replan_every >= 1 && replan_every < horizon,
                     "--replan-every: must be in 1 … " << horizon - 1 << " (the horizon K = "
                                                      << horizon << "), got " << replan_every);
  FLINQ_THROW_UNLESS(std::isfinite(perturb_sigma) && perturb_sigma >= 0.0,
                     "--perturb: must be a finite number >= 0, got " << perturb_sigma);
  FLINQ_THROW_UNLESS(std::isfinite(disturbance_sigma) && disturbance_sigma >= 0.0,
                     "--disturbance: must be a finite number >= 0, got " << disturbance_sigma);
  FLINQ_THROW_UNLESS(runs >= 1, "--runs: must be >= 1, got " << runs);
  FLINQ_THROW_UNLESS(jobs >= 0, "--jobs: must be >= 0, got " << jobs);
  FLINQ_THROW_UNLESS(record_plans >= 0, "--record-plans: must be >= 0, got " << record_plans);
}

ClosedLoopRun RunClosedLoop(const Scenario& scenario, const PlannerOptions& planner_options,
                            const IlqOptions& solver_options, const ClosedLoopOptions& loop,
                            const Vector& x0, int index) {
  const GameProblem& game = *scenario.baseline;
  loop.Validate(game.horizon);
  const double dt = game.dt();
  const int steps = loop.duration_s < 0.0
                        ? game.horizon
                        : static_cast<int>(std::floor(loop.duration_s / dt + 1e-9));
  FLINQ_THROW_UNLESS(steps >= 1, "--duration: must cover at least one step of " << dt << " s");
  FLINQ_THROW_UNLESS(
      planner_options.horizon_mode == HorizonMode::kReceding || steps <= game.horizon,
      "--duration: must not exceed K·dt = " << game.horizon * dt << " s with --horizon shrinking");
  RecedingHorizonPlanner planner(scenario, planner_options, solver_options);

  ClosedLoopRun run;
  run.index = index;
  run.initial_state = x0;
  run.replans.reserve(steps / loop.replan_every + 1);
  const ProcessNoise noise{loop.disturbance_sigma, ProcessNoiseScales(scenario), loop.seed, index};
  const StepControl control = [&](int k, const VectorCRef& x, VectorRef u, std::string& reason) {
    const double t = game.time(k);
    if (k % loop.replan_every == 0) {
      const Plan& plan = planner.Replan(t, x);
      run.replans.push_back(RecordOf(plan, index < loop.record_plans));
      if (k == 0) run.open_loop_states = plan.states;
      if (plan.status == PlanStatus::kFailed) {
        reason = std::string("the first plan failed: ") + ToString(plan.solve_status);
        return false;
      }
    }
    planner.Control(t, x, u);
    return true;
  };
  run.abort_reason = Rollout(*game.dynamics, noise, x0, steps, control, run.realized);
  run.aborted = !run.abort_reason.empty();
  run.budget_margin_s = planner.budget_margin_s();
  run.realized_costs = RealizedCosts(scenario, run.realized);
  run.minimum_distance = MinimumDistance(scenario, run.realized.states);
  run.open_loop_deviation =
      MaxPositionDeviation(scenario, run.realized.states, run.open_loop_states);
  return run;
}

MpcStudy RunMpcStudy(const ScenarioSource& game, const PlannerOptions& planner,
                     const IlqOptions& solver_options, const ClosedLoopOptions& loop) {
  loop.Validate(game.nominal.baseline->horizon);
  const std::vector<Vector> starts =
      SampleInitialStates(game, loop.perturb_sigma, loop.runs, loop.seed);
  MpcStudy study;
  study.runs.resize(loop.runs);
  const int jobs =
      std::max(1, std::min(loop.runs, loop.jobs > 0
                                          ? loop.jobs
                                          : static_cast<int>(std::thread::hardware_concurrency())));
  std::atomic<int> next{0};
  std::vector<std::exception_ptr> errors(jobs);
  const auto work = [&](int worker) {
    try {
      for (int r = next++; r < loop.runs; r = next++) {
        study.runs[r] = RunClosedLoop(game.nominal, planner, solver_options, loop, starts[r], r);
      }
    } catch (...) {
      errors[worker] = std::current_exception();
      next = loop.runs;
    }
  };
  std::vector<std::thread> threads;
  for (int w = 1; w < jobs; ++w) threads.emplace_back(work, w);
  work(0);
  for (std::thread& thread : threads) thread.join();
  for (const std::exception_ptr& error : errors) {
    if (error) std::rethrow_exception(error);
  }
  return study;
}

MpcSummary Summarize(const MpcStudy& study) {
  MpcSummary s;
  std::vector<double> latencies;
  for (const ClosedLoopRun& run : study.runs) {
    s.aborted_runs += run.aborted;
    s.minimum_distance = std::min(s.minimum_distance, run.minimum_distance);
    s.max_open_loop_deviation = std::max(s.max_open_loop_deviation, run.open_loop_deviation);
    if (s.mean_realized_costs.size() == 0)
      s.mean_realized_costs = Vector::Zero(run.realized_costs.size());
    s.mean_realized_costs += run.realized_costs / static_cast<double>(study.runs.size());
    for (std::size_t r = 1; r < run.replans.size(); ++r) {
      const ReplanRecord& record = run.replans[r];
      latencies.push_back(record.latency_s);
      ++s.replans;
      s.deadline_misses += !record.deadline_met;
      s.preempted_misses += !record.deadline_met && record.cpu_deadline_met;
      s.held_up_misses += !record.deadline_met && !record.cpu_deadline_met &&
                          record.longest_piece_s > 2.0 * run.budget_margin_s;
      s.fallbacks += record.status == PlanStatus::kFallback;
      s.cold_starts += record.cold_start;
    }
  }
  s.latency_p50_s = Percentile(latencies, 0.5);
  s.latency_p90_s = Percentile(latencies, 0.9);
  s.latency_p99_s = Percentile(latencies, 0.99);
  s.latency_max_s =
      latencies.empty() ? std::nan("") : *std::max_element(latencies.begin(), latencies.end());
  return s;
}

}  // namespace flinq::mpc
