// SPDX-License-Identifier: BSD-3-Clause
// `flinq mpc GAME|FILE`: closed-loop receding-horizon game planning (docs/mpc.md).
#include <cmath>
#include <cstdio>
#include <iostream>
#include <map>
#include <memory>
#include <string>

#include "commands.hpp"
#include "flinq/mpc/closed_loop.hpp"
#include "result_output.hpp"
#include "shared_flags.hpp"

namespace flinq::cli {
namespace {

struct MpcArgs {
  std::string game;
  std::string solver{"flat"};
  std::string horizon{"receding"};
  bool horizon_time{false};
  double budget_ms{INFINITY};
  double first_budget_ms{INFINITY};
  mpc::ClosedLoopOptions loop;
  ScenarioOverrides overrides;
  std::string output;
};

void PrintSummary(std::FILE* out, const Scenario& scenario, const mpc::PlannerOptions& planner,
                  const mpc::ClosedLoopOptions& loop, const mpc::MpcStudy& study) {
  const mpc::MpcSummary s = mpc::Summarize(study);
  std::fprintf(out, "%s (%s, %s horizon): %zu run(s), %d replans every %d steps\n",
               scenario.name.c_str(), ToString(planner.solver), ToString(planner.horizon_mode),
               study.runs.size(), s.replans, loop.replan_every);
  std::fprintf(out, "  replan latency (ms): p50 %.2f  p90 %.2f  p99 %.2f  max %.2f\n",
               1e3 * s.latency_p50_s, 1e3 * s.latency_p90_s, 1e3 * s.latency_p99_s,
               1e3 * s.latency_max_s);
  std::fprintf(out,
               "  deadline misses %d (%d with the replan's CPU time within the budget, %d with a "
               "piece of work over twice the margin), fallbacks %d, cold starts %d, aborted runs "
               "%d\n",
               s.deadline_misses, s.preempted_misses, s.held_up_misses, s.fallbacks, s.cold_starts,
               s.aborted_runs);
  // The plans' statuses: a loop that executes unconverged plans reads otherwise like a clean one.
  std::map<std::string, int> plans, unconverged;
  for (const mpc::ClosedLoopRun& run : study.runs) {
    for (const mpc::ReplanRecord& replan : run.replans) {
      ++plans[ToString(replan.status)];
      if (replan.status == mpc::PlanStatus::kNotConverged)
        ++unconverged[ToString(replan.solve_status)];
    }
  }
  std::string line;
  for (const auto& [status, count] : plans) {
    line += (line.empty() ? "" : ", ") + std::to_string(count) + " " + status;
    if (status != ToString(mpc::PlanStatus::kNotConverged)) continue;
    std::string why;
    for (const auto& [solve_status, n] : unconverged)
      why += (why.empty() ? "" : ", ") + std::to_string(n) + " " + solve_status;
    line += " (" + why + ")";
  }
  std::fprintf(out, "  plans, the first included: %s\n", line.c_str());
  std::fprintf(out, "  minimum distance between players: %.2f m\n", s.minimum_distance);
  std::fprintf(out, "  largest distance from the first plan's open-loop path: %.3f m\n",
               s.max_open_loop_deviation);
  for (std::size_t i = 0; i < scenario.players.size(); ++i) {
    std::fprintf(out, "  %-12s realized cost %12.3f%s\n", scenario.players[i].name.c_str(),
                 s.mean_realized_costs(static_cast<int>(i)),
                 study.runs.size() > 1 ? " (mean)" : "");
  }
  for (const mpc::ClosedLoopRun& run : study.runs) {
    if (run.aborted)
      std::fprintf(out, "  run %d aborted: %s\n", run.index, run.abort_reason.c_str());
  }
}

int RunMpc(const MpcArgs& args) {
  mpc::PlannerOptions planner;
  planner.solver = ParseSolver(args.solver);
  const ScenarioSource game = LoadGame(args.game, args.overrides);
  planner.horizon_mode = mpc::ParseHorizonMode(args.horizon);
  planner.time_reference =
      args.horizon_time ? mpc::TimeReference::kHorizon : mpc::TimeReference::kAbsolute;
  planner.budget_s = 1e-3 * args.budget_ms;
  planner.first_budget_s = 1e-3 * args.first_budget_ms;
  planner.Validate();
  const IlqOptions options = ResolveOptions(game.nominal, planner.solver, OptionOverrides{});
  args.loop.Validate(game.nominal.baseline->horizon);

  ResultOutput output;
  if (!output.Open(args.output)) return kExitInvalidInput;
  std::FILE* summary = output.summary();
  const mpc::MpcStudy study = mpc::RunMpcStudy(game, planner, options, args.loop);
  PrintSummary(summary, game.nominal, planner, args.loop, study);
  const std::string json = mpc::MpcJson(game.nominal, planner, args.loop, study);
  if (!output.Write(json)) return kExitInvalidInput;
  return mpc::Summarize(study).aborted_runs == 0 ? kExitOk : kExitNotConverged;
}

}  // namespace

void AddMpcCommand(CLI::App& app) {
  auto args = std::make_shared<MpcArgs>();
  CLI::App* mpc = app.add_subcommand(
      "mpc",
      "Closed-loop receding-horizon game planning on the true nonlinear dynamics: replan the\n"
      "equilibrium from the measured state, warm-started, under a wall-clock budget; between\n"
      "replans every player applies its own feedback strategy (docs/mpc.md). Exit code 0,\n"
      "1 when a run aborted (its first plan failed or the state diverged), 2 for invalid input.");
  mpc->add_option("game", args->game, "a bundled game (see `flinq list`) or a scenario file")
      ->required();
  AddSolverFlag(*mpc, args->solver, false);
  AddScenarioFlags(*mpc, args->overrides);
  mpc->add_option("--horizon", args->horizon,
                  "receding: every plan has the game's K steps; shrinking: every plan ends at\n"
                  "the game's final time")
      ->check(OneOf({"receding", "shrinking"}))
      ->capture_default_str();
  mpc->add_flag("--horizon-time", args->horizon_time,
                "time-varying terms (goal start_time, route t0) move with the horizon instead of\n"
                "staying at absolute times (receding horizon only)");
  mpc->add_option("--duration", args->loop.duration_s,
                  "simulated time in seconds (default: the game's horizon K·dt)");
  mpc->add_option("--replan-every", args->loop.replan_every, "steps between replans")
      ->capture_default_str();
  mpc->add_option("--budget-ms", args->budget_ms,
                  "wall-clock budget of each replan after the first, ms (default: none)")
      ->check(PositiveValue());
  mpc->add_option("--first-budget-ms", args->first_budget_ms,
                  "wall-clock budget of the first, cold plan, ms (default: none)")
      ->check(PositiveValue());
  mpc->add_option("--perturb", args->loop.perturb_sigma,
                  "initial-state spread sigma in the Monte Carlo study's units (1 m, 0.05 rad,\n"
                  "0.5 m/s)")
      ->capture_default_str();
  mpc->add_option("--disturbance", args->loop.disturbance_sigma,
                  "process noise per step, sigma_w in the same units")
      ->capture_default_str();
  mpc->add_option("--seed", args->loop.seed, "seed of the initial states and the noise")
      ->capture_default_str();
  mpc->add_option("--runs", args->loop.runs, "Monte Carlo runs")->capture_default_str();
  mpc->add_option("--jobs", args->loop.jobs, "worker threads; 0 means one per core")
      ->capture_default_str();
  mpc->add_option("--record-plans", args->loop.record_plans,
                  "the first N runs keep every plan's path in the JSON (flinq report draws them)")
      ->capture_default_str();
  mpc->add_option("-o,--output", args->output,
                  "write the runs as JSON (docs/mpc.md) to this file; - for stdout");
  mpc->callback([args] { throw CLI::RuntimeError(RunMpc(*args)); });
}

}  // namespace flinq::cli
