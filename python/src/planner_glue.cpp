// SPDX-License-Identifier: BSD-3-Clause
#include "planner_glue.hpp"

#include <limits>

#include "flinq/core/check.hpp"

namespace flinq::python {
namespace {

mpc::PlannerOptions PlannerOptionsOf(const PlannerSettings& settings) {
  mpc::PlannerOptions options;
  options.solver = ParseSolverKind(settings.solver);
  options.horizon_mode = mpc::ParseHorizonMode(settings.horizon);
  FLINQ_THROW_UNLESS(settings.time_reference == "absolute" || settings.time_reference == "horizon",
                     "time_reference must be \"absolute\" or \"horizon\", got \""
                         << settings.time_reference << "\"");
  options.time_reference = settings.time_reference == "absolute" ? mpc::TimeReference::kAbsolute
                                                                 : mpc::TimeReference::kHorizon;
  options.budget_s = settings.budget_s;
  options.first_budget_s = settings.first_budget_s;
  return options;
}

}  // namespace

Planner::Planner(GameHandle game, const PlannerSettings& settings)
    : game_(std::move(game)),
      options_(PlannerOptionsOf(settings)),
      planner_(game_->nominal, options_,
               ResolveOptions(game_->nominal, options_.solver, settings.overrides)) {}

PlanSnapshot Planner::Plan(double t, const Vector& x_measured) {
  std::lock_guard<std::mutex> lock(mutex_);
  PlanSnapshot snapshot{planner_.Replan(t, x_measured), Matrix()};
  const mpc::Plan& plan = snapshot.plan;
  const GameProblem& game = *game_->nominal.baseline;
  const int steps = plan.nominal.horizon();
  snapshot.controls =
      Matrix::Constant(game.dims().nu(), steps, std::numeric_limits<double>::quiet_NaN());
  if (plan.status == mpc::PlanStatus::kFailed) return snapshot;
  for (int k = 0; k < steps; ++k) {
    planner_.Control(plan.start_time + k * game.dt(), plan.states.col(k), snapshot.controls.col(k));
  }
  return snapshot;
}

Vector Planner::Control(double t, const Vector& x) {
  const int nx = game_->nominal.baseline->dims().nx();
  FLINQ_THROW_UNLESS(x.size() == nx && x.allFinite(), "x must be a finite state of size " << nx);
  std::lock_guard<std::mutex> lock(mutex_);
  Vector u(game_->nominal.baseline->dims().nu());
  planner_.Control(t, x, u);
  return u;
}

IlqOptions Planner::solver_options() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return planner_.warm_options();
}

double Planner::budget_margin_s() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return planner_.budget_margin_s();
}

mpc::ClosedLoopRun RunClosedLoop(const GameHandle& game, const PlannerSettings& settings,
                                 const mpc::ClosedLoopOptions& loop,
                                 const std::optional<Vector>& x0) {
  const Scenario& scenario = game->nominal;
  const mpc::PlannerOptions options = PlannerOptionsOf(settings);
  const Vector& start = x0 ? *x0 : scenario.baseline->initial_state;
  const int nx = scenario.baseline->dims().nx();
  FLINQ_THROW_UNLESS(start.size() == nx && start.allFinite(),
                     "x0 must be a finite state of size " << nx);
  return mpc::RunClosedLoop(scenario, options,
                            ResolveOptions(scenario, options.solver, settings.overrides), loop,
                            start);
}

}  // namespace flinq::python
