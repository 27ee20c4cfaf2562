// SPDX-License-Identifier: BSD-3-Clause
#include "flinq/solver/ilq_solver.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>
#include <utility>

#include "flinq/core/check.hpp"
#include "flinq/core/nomalloc.hpp"

namespace flinq {
namespace {

using Clock = std::chrono::steady_clock;

double SecondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

const GameProblem& Validated(const std::shared_ptr<const GameProblem>& problem) {
  FLINQ_THROW_UNLESS(problem != nullptr, "problem is null");
  problem->Validate();
  return *problem;
}

}  // namespace

IlqWorkspace::IlqWorkspace(const GameProblem& problem, int max_log)
    : dynamics_data(problem.dynamics->CreateData()),
      lq_game(problem.dims(), problem.horizon),
      strategy(problem.dims().nx(), problem.dims().nu(), problem.horizon),
      current(problem.dims().nx(), problem.dims().nu(), problem.horizon),
      trial(current),
      best(current),
      best_feedback(strategy.P),
      dx(Vector::Zero(problem.dims().nx())),
      u(Vector::Zero(problem.dims().nu())),
      x_trial(Vector::Zero(problem.dims().nx())),
      x_reference(Vector::Zero(problem.dims().nx())),
      cost_history(Matrix::Zero(problem.dims().num_players(), max_log)) {
  lq_game.sparsity = problem.dynamics->sparsity();
  const int n = problem.dims().num_players();
  for (int i = 0; i < n; ++i) {
    cost_data.push_back(problem.costs[i]->CreateData());
    for (int j = 0; j < n; ++j) lq_game.reads_input[i][j] = problem.costs[i]->ReadsInput(j);
  }
}

IlqSolver::IlqSolver(std::shared_ptr<const GameProblem> problem, IlqOptions options)
    : problem_(std::move(problem)),
      options_((Validated(problem_), std::move(options))),
      workspace_(*problem_, options_.max_iterations + 1),
      lq_solver_(problem_->dims(), problem_->horizon) {
  options_.Validate(problem_->dims().nx());
  results_.trajectory = workspace_.current;
  results_.feedback = workspace_.strategy.P;
  results_.player_costs = Vector::Zero(problem_->dims().num_players());
  results_.log.reserve(options_.max_iterations + 1);
}

const IlqResults& IlqSolver::Solve() {
  workspace_.current.controls.setZero();
  for (Matrix& P : workspace_.strategy.P) P.setZero();
  workspace_.strategy.alpha.setZero();
  Rollout(workspace_.current, 0.0, workspace_.trial);
  std::swap(workspace_.current, workspace_.trial);
  Run();
  return results_;
}

const IlqResults& IlqSolver::Solve(const Trajectory& initial, const std::vector<Matrix>& feedback) {
  const GameDims& d = problem_->dims();
  const int K = problem_->horizon;
  FLINQ_THROW_UNLESS(initial.states.rows() == d.nx() && initial.states.cols() == K + 1,
                     "initial trajectory states must be " << d.nx() << " x " << K + 1);
  FLINQ_THROW_UNLESS(initial.controls.rows() == d.nu() && initial.controls.cols() == K,
                     "initial trajectory controls must be " << d.nu() << " x " << K);
  FLINQ_THROW_UNLESS(feedback.empty() || static_cast<int>(feedback.size()) == K,
                     "initial feedback must be empty or hold " << K << " gains");
  for (int k = 0; k < K; ++k) {
    if (feedback.empty()) {
      workspace_.strategy.P[k].setZero();
    } else {
      FLINQ_THROW_UNLESS(feedback[k].rows() == d.nu() && feedback[k].cols() == d.nx(),
                         "initial feedback gain " << k << " must be " << d.nu() << " x " << d.nx());
      workspace_.strategy.P[k] = feedback[k];
    }
  }
  workspace_.strategy.alpha.setZero();
  Rollout(initial, 0.0, workspace_.current);
  Run();
  return results_;
}

bool IlqSolver::Rollout(const Trajectory& reference, double step, Trajectory& out) {
  const DiscreteDynamics& dynamics = *problem_->dynamics;
  const FeedbackStrategy& strategy = workspace_.strategy;
  Vector& dx = workspace_.dx;
  Vector& u = workspace_.u;
  out.states.col(0) = problem_->initial_state;
  for (int k = 0; k < problem_->horizon; ++k) {
    dx = out.states.col(k) - reference.states.col(k);
    u = reference.controls.col(k) - step * strategy.alpha.col(k);
    u.noalias() -= strategy.P[k] * dx;
    out.controls.col(k) = u;
    dynamics.Step(out.states.col(k), u, out.states.col(k + 1), *workspace_.dynamics_data);
  }
  return out.states.allFinite();
}

void IlqSolver::ComputeCosts(const Trajectory& trajectory, VectorRef costs) {
  const int K = problem_->horizon;
  for (int i = 0; i < problem_->dims().num_players(); ++i) {
    const PlayerCostModel& cost = *problem_->costs[i];
    CostData& data = *workspace_.cost_data[i];
    double total = cost.TerminalCost(problem_->time(K), trajectory.states.col(K), data);
    for (int k = 0; k < K; ++k) {
      total += cost.StageCost(problem_->time(k), trajectory.states.col(k),
                              trajectory.controls.col(k), data);
    }
    costs(i) = total;
  }
}

void IlqSolver::BuildLqGame(const Trajectory& trajectory, PhaseTimes& times) {
  const DiscreteDynamics& dynamics = *problem_->dynamics;
  LqGame& game = workspace_.lq_game;
  const int K = problem_->horizon;
  const int n = problem_->dims().num_players();
  const auto start = Clock::now();
  if (!(dynamics.is_linear() && workspace_.linearized)) {
    for (int k = 0; k < K; ++k) {
      LqStage& stage = game.stages[k];
      if (dynamics.is_linear() && k > 0) {
        stage.A = game.stages[0].A;
        stage.B = game.stages[0].B;
      } else {
        dynamics.Linearize(trajectory.states.col(k), trajectory.controls.col(k), stage.A, stage.B,
                           *workspace_.dynamics_data);
      }
    }
    workspace_.linearized = true;
  }
  const auto linearized = Clock::now();
  for (int k = 0; k < K; ++k) {
    for (int i = 0; i < n; ++i) {
      StageQuadratic& q = game.stages[k].costs[i];
      problem_->costs[i]->QuadraticizeStage(problem_->time(k), trajectory.states.col(k),
                                            trajectory.controls.col(k), q,
                                            *workspace_.cost_data[i]);
      if (options_.control_regularization > 0.0) {
        q.R[i].diagonal().array() += options_.control_regularization;
      }
    }
  }
  for (int i = 0; i < n; ++i) {
    problem_->costs[i]->QuadraticizeTerminal(problem_->time(K), trajectory.states.col(K),
                                             game.terminal[i].Q, game.terminal[i].l,
                                             *workspace_.cost_data[i]);
  }
  times.linearize_s += std::chrono::duration<double>(linearized - start).count();
  times.quadraticize_s += SecondsSince(linearized);
}

bool IlqSolver::Admissible(const Trajectory& trajectory) const {
  for (int k = 0; k <= problem_->horizon; ++k) {
    if (!problem_->dynamics->IsAdmissible(trajectory.states.col(k))) return false;
  }
  return true;
}

std::string IlqSolver::SingularityReason(const Trajectory& trajectory) const {
  std::string reason;
  for (int k = 0; k <= problem_->horizon; ++k) {
    if (!problem_->dynamics->IsAdmissible(trajectory.states.col(k), &reason)) {
      return "step " + std::to_string(k) + ", " + reason;
    }
  }
  return reason;
}

bool IlqSolver::WithinTrustRegion(const Trajectory& trial, const Trajectory& reference) {
  if (!options_.trust_region_in_nonlinear_state) {
    double largest = 0.0;
    if (options_.trust_region_dims.empty()) {
      largest = (trial.states - reference.states).cwiseAbs().maxCoeff();
    } else {
      for (int d : options_.trust_region_dims) {
        largest = std::max(largest,
                           (trial.states.row(d) - reference.states.row(d)).cwiseAbs().maxCoeff());
      }
    }
    return largest < options_.trust_region;
  }
  const DiscreteDynamics& dynamics = *problem_->dynamics;
  const int nx = problem_->dims().nx();
  const bool all_dims = options_.trust_region_dims.empty();
  const int count = all_dims ? nx : static_cast<int>(options_.trust_region_dims.size());
  for (int k = 0; k <= problem_->horizon; ++k) {
    dynamics.ToNonlinearState(trial.states.col(k), workspace_.x_trial);
    dynamics.ToNonlinearState(reference.states.col(k), workspace_.x_reference);
    for (int c = 0; c < count; ++c) {
      const int d = all_dims ? c : options_.trust_region_dims[c];
      double gap = workspace_.x_trial(d) - workspace_.x_reference(d);
      if (dynamics.IsHeading(d)) gap = std::remainder(gap, 2.0 * kPi);
      if (!(std::abs(gap) < options_.trust_region)) return false;
    }
  }
  return true;
}

void IlqSolver::Run() {
  const auto start = Clock::now();
  IlqWorkspace& ws = workspace_;
  PhaseTimes& times = results_.phase_times;
  times = PhaseTimes{};
  results_.log.clear();
  results_.failed_iteration = -1;
  results_.iterations = 0;
  results_.status = SolveStatus::kMaxIterations;
  std::string message;
  int best_iteration = 0;
  double best_change = std::numeric_limits<double>::infinity();

  auto finish = [&](SolveStatus status, std::string why) {
    results_.status = status;
    message = std::move(why);
  };
  auto fail = [&](SolveStatus status, int iteration, std::string why) {
    finish(status, std::move(why));
    results_.failed_iteration = iteration;
  };
  auto record = [&](int iteration, double step, int backtracks, double change) {
    const auto costs_start = Clock::now();
    ComputeCosts(ws.current, ws.cost_history.col(iteration));
    times.costs_s += SecondsSince(costs_start);
    results_.log.push_back({iteration, step, backtracks, change, SecondsSince(start)});
    if (callback_) callback_(results_.log.back(), ws.current);
  };

  bool done = false;
  if (!ws.current.states.allFinite() || !ws.current.controls.allFinite()) {
    fail(SolveStatus::kNumericalFailure, 0, "the initial rollout is not finite");
    done = true;
  }
  if (!done) {
    record(0, 0.0, 0, 0.0);
    if (!ws.cost_history.col(0).allFinite()) {
      fail(SolveStatus::kNumericalFailure, 0, "the initial trajectory's cost is not finite");
      done = true;
    }
  }

  for (int p = 1; !done && p <= options_.max_iterations; ++p) {
    if (SecondsSince(start) > options_.max_time_s) {
      finish(SolveStatus::kTimeLimit, "the time budget max_time_s ran out");
      break;
    }
    NoMallocScope no_malloc;
    BuildLqGame(ws.current, times);
    const auto lq_start = Clock::now();
    const LqSolveStatus lq_status = lq_solver_.Solve(ws.lq_game, ws.strategy);
    times.lq_solve_s += SecondsSince(lq_start);
    if (lq_status != LqSolveStatus::kSuccess) {
      std::ostringstream why;
      why << "the LQ game of iteration " << p << " is "
          << (lq_status == LqSolveStatus::kSingular ? "singular" : "not finite") << " at step "
          << lq_solver_.failed_stage();
      fail(SolveStatus::kNumericalFailure, p, why.str());
      break;
    }

    const auto search_start = Clock::now();
    double step = options_.initial_step;
    bool accepted = false;
    bool any_finite = false;
    bool last_trial_singular = false;
    int backtracks = 0;
    for (; backtracks <= options_.max_backtracks; ++backtracks) {
      const bool finite = Rollout(ws.current, step, ws.trial);
      any_finite |= finite;
      last_trial_singular = finite && !Admissible(ws.trial);
      if (finite && !last_trial_singular && WithinTrustRegion(ws.trial, ws.current)) {
        accepted = true;
        break;
      }
      step *= options_.step_decay;
    }
    times.line_search_s += SecondsSince(search_start);
    if (!accepted) {
      std::ostringstream why;
      if (!any_finite) {
        why << "every trial rollout of iteration " << p << " was not finite";
        fail(SolveStatus::kNumericalFailure, p, why.str());
      } else if (last_trial_singular) {
        why << "every trial step of iteration " << p
            << " crossed a singular state: " << SingularityReason(ws.trial);
        fail(SolveStatus::kSingular, p, why.str());
      } else {
        why << "no step in " << options_.max_backtracks + 1 << " trials of iteration " << p
            << " stayed inside the trust region";
        fail(SolveStatus::kLineSearchFailed, p, why.str());
      }
      break;
    }
    const double change = (ws.trial.states - ws.current.states).cwiseAbs().maxCoeff();
    std::swap(ws.current, ws.trial);
    results_.iterations = p;
    record(p, step, backtracks, change);
    if (!ws.cost_history.col(p).allFinite()) {
      fail(SolveStatus::kNumericalFailure, p, "a player's cost is not finite");
      break;
    }
    if (std::isfinite(options_.max_time_s) && change < best_change) {
      best_change = change;
      best_iteration = p;
      ws.best = ws.current;
      for (int k = 0; k < problem_->horizon; ++k) ws.best_feedback[k] = ws.strategy.P[k];
    }
    // A backtracked step is bounded by the trust region, not by the game: never converged.
    if (change < options_.convergence_tolerance && backtracks == 0) {
      finish(SolveStatus::kConverged, "the trajectory changed by less than the tolerance");
      break;
    }
    if (p == options_.max_iterations) {
      finish(SolveStatus::kMaxIterations, "max_iterations reached before convergence");
    }
  }
  results_.message = std::move(message);
  const bool return_best = results_.status == SolveStatus::kTimeLimit && best_iteration > 0;
  results_.returned_iteration = return_best ? best_iteration : results_.iterations;
  results_.trajectory = return_best ? ws.best : ws.current;
  results_.feedback = return_best ? ws.best_feedback : ws.strategy.P;
  const int logged = static_cast<int>(results_.log.size());
  results_.cost_log = ws.cost_history.leftCols(logged);
  if (logged > 0) {
    results_.player_costs = ws.cost_history.col(return_best ? best_iteration : logged - 1);
  } else {
    results_.player_costs.setConstant(std::numeric_limits<double>::quiet_NaN());
  }
  results_.solve_time_s = SecondsSince(start);
}

}  // namespace flinq
