// SPDX-License-Identifier: BSD-3-Clause
// The receding-horizon planner (docs/mpc.md) for the Python module, free of Python types: one
// flinq::mpc::RecedingHorizonPlanner on a loaded game's nominal scenario, as `flinq mpc` builds
// it, behind a mutex, since Python threads may call it at once once the GIL is released; and
// one closed-loop run of `flinq mpc` with such a planner.
#pragma once

#include <limits>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include "flinq/mpc/closed_loop.hpp"
#include "flinq/mpc/receding_horizon.hpp"
#include "solve_glue.hpp"

namespace flinq::python {

struct PlannerSettings {
  std::string solver{"flat"};
  std::string horizon{"receding"};         ///< mpc::ParseHorizonMode
  std::string time_reference{"absolute"};  ///< "absolute" or "horizon"
  double budget_s{std::numeric_limits<double>::infinity()};
  double first_budget_s{std::numeric_limits<double>::infinity()};
  OptionOverrides overrides;  ///< the solver options; max_time_s is the budget's
};

/// A copy of one plan, and the inputs u_k its strategies give at its own nominal states.
struct PlanSnapshot {
  mpc::Plan plan;
  Matrix controls;  ///< (m, H): u_k at (t_k, x̂_k); NaN for a failed plan
};

class Planner {
 public:
  /// Throws InvalidArgument naming the setting (or the flat game's unavailability).
  Planner(GameHandle game, const PlannerSettings& settings);

  PlanSnapshot Plan(double t, const Vector& x_measured);
  /// Every player's input at absolute time t within the current plan, at state x.
  Vector Control(double t, const Vector& x);

  /// The replans' solver options (max_time_s: the budget less the margin, after the first plan).
  IlqOptions solver_options() const;
  /// The first plan's LQ-solve time per iteration, kept free in every replan's budget.
  double budget_margin_s() const;
  /// The solver's game's dimensions: of (ξ, z) for the flat solver.
  const GameDims& dims() const { return planner_.receding_problem()->dims(); }

 private:
  GameHandle game_;  ///< keeps the scenario the planner refers to alive
  mpc::PlannerOptions options_;
  mutable std::mutex mutex_;  ///< the first plan sets the margin and the replans' options
  mpc::RecedingHorizonPlanner planner_;
};

/// Run 0 of `flinq mpc` from x0 (the game's own when absent) with a planner of `settings` and
/// the loop's duration, replan interval, noise and seed (its runs, jobs and perturbation are
/// ignored): the planner on the game's own scenario, the true dynamics stepped from x0.
/// Throws InvalidArgument naming a bad setting or x0.
mpc::ClosedLoopRun RunClosedLoop(const GameHandle& game, const PlannerSettings& settings,
                                 const mpc::ClosedLoopOptions& loop,
                                 const std::optional<Vector>& x0);

}  // namespace flinq::python
