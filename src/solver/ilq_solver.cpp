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
#include "flinq/solver/nash_certificate.hpp"

namespace flinq {
namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr int kNonmonotoneMemory = 5;  // iterates the stationarity line search compares with
// Prefixes the end of a solve whose damped convergence the undamped steps did not confirm.
constexpr const char* kPolishingFailed = "converged with damped steps, then undamped: ";

double SteadyClockSeconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

const GameProblem& Validated(const std::shared_ptr<const GameProblem>& problem) {
  FLINQ_THROW_UNLESS(problem != nullptr, "problem is null");
  problem->Validate();
  return *problem;
}

}  // namespace

IlqWorkspace::IlqWorkspace(const GameProblem& problem, int max_log)
    : problem_data(problem.CreateData()),
      lq_game(problem.dims(), problem.horizon),
      strategy(problem.dims().nx(), problem.dims().nu(), problem.horizon),
      check_strategy(strategy),
      current(problem.dims().nx(), problem.dims().nu(), problem.horizon),
      trial(current),
      best(current),
      best_feedback(strategy.P),
      x0(problem.initial_state),
      distance_data(problem.state_distance ? problem.state_distance->CreateData() : nullptr),
      state_difference(Vector::Zero(problem.dims().nx())),
      cost_history(Matrix::Zero(problem.dims().num_players(), max_log)),
      stationarity_history(cost_history),
      gradient_history(cost_history),
      best_measure(Vector::Zero(max_log)),
      trial_costs(Vector::Zero(problem.dims().num_players())),
      trial_gradients(trial_costs),
      trial_stationarity(trial_costs),
      own_input_diagonal(Matrix::Zero(problem.dims().nu(), problem.horizon)) {
  lq_game.sparsity = problem.dynamics->sparsity();
  const int n = problem.dims().num_players();
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) lq_game.reads_input[i][j] = problem.costs[i]->ReadsInput(j);
  }
}

IlqSolver::IlqSolver(std::shared_ptr<const GameProblem> problem, IlqOptions options)
    : problem_(std::move(problem)),
      options_((Validated(problem_), std::move(options))),
      first_step_(options_.initial_step),
      workspace_(*problem_, options_.max_iterations + 1),
      lq_solver_(problem_->dims(), problem_->horizon),
      stationarity_(problem_->dims()),
      clock_(SteadyClockSeconds) {
  options_.Validate(problem_->dims().nx());
  results_.trajectory = workspace_.current;
  results_.feedback = workspace_.strategy.P;
  results_.player_costs = Vector::Zero(problem_->dims().num_players());
  results_.stationarity = results_.player_costs;
  results_.gradient_norms = results_.player_costs;
  results_.log.reserve(options_.max_iterations + 1);
}

void IlqSolver::SetFirstStep(double step) {
  FLINQ_THROW_UNLESS(step > 0.0 && step <= 1.0, "the first step must lie in (0, 1], got " << step);
  first_step_ = step;
}

void IlqSolver::SetMaxTime(double max_time_s) {
  FLINQ_THROW_UNLESS(max_time_s > 0.0 && !std::isnan(max_time_s),
                     "max_time_s must be positive, got " << max_time_s);
  options_.max_time_s = max_time_s;
}

void IlqSolver::SetInitialState(const VectorCRef& x0) {
  FLINQ_THROW_UNLESS(x0.size() == problem_->dims().nx(),
                     "x0 has " << x0.size() << " entries, the game's state " << problem_->dims().nx());
  FLINQ_THROW_UNLESS(x0.allFinite(), "x0 is not finite");
  workspace_.x0 = x0;
  problem_->Start(x0, workspace_.problem_data);
}

void IlqSolver::SetClock(Clock clock) {
  clock_ = clock ? std::move(clock) : Clock(SteadyClockSeconds);
}

const IlqResults& IlqSolver::Solve() { return Solve(problem_->initial_state); }

const IlqResults& IlqSolver::Solve(const Trajectory& initial, const std::vector<Matrix>& feedback) {
  return Solve(problem_->initial_state, initial, feedback);
}

const IlqResults& IlqSolver::Solve(const VectorCRef& x0) {
  const double start = Now();  // the budget max_time_s covers the initial rollout
  SetInitialState(x0);
  workspace_.current.controls.setZero();
  for (Matrix& P : workspace_.strategy.P) P.setZero();
  workspace_.strategy.alpha.setZero();
  Rollout(workspace_.current, 0.0, workspace_.trial);
  std::swap(workspace_.current, workspace_.trial);
  RunEscapingSaddles(start);
  return results_;
}

const IlqResults& IlqSolver::Solve(const VectorCRef& x0, const Trajectory& initial,
                                   const std::vector<Matrix>& feedback) {
  const double start = Now();  // the budget max_time_s covers the initial rollout
  SetInitialState(x0);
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
  RunEscapingSaddles(start);
  return results_;
}

bool IlqSolver::Rollout(const Trajectory& reference, double step, Trajectory& out) {
  IlqWorkspace& ws = workspace_;
  return problem_->Rollout(ws.x0, reference, ws.strategy, step, out, ws.problem_data);
}

void IlqSolver::ComputeCosts(const Trajectory& trajectory, VectorRef costs) {
  const double start = Now();
  problem_->Costs(trajectory, costs, workspace_.problem_data);
  results_.phase_times.costs_s += Now() - start;
}

void IlqSolver::BuildLqGame(const Trajectory& trajectory, PhaseTimes& times, bool gradients_only) {
  const double start = Now();
  problem_->Linearize(trajectory, workspace_.lq_game, workspace_.problem_data);
  const double linearized = Now();
  if (gradients_only) {
    problem_->QuadraticizeGradients(trajectory, workspace_.lq_game, workspace_.problem_data);
  } else {
    problem_->Quadraticize(trajectory, workspace_.lq_game, workspace_.problem_data);
  }
  times.linearize_s += linearized - start;
  times.quadraticize_s += Now() - linearized;
}

void IlqSolver::CompleteLqGame(const Trajectory& trajectory, PhaseTimes& times) {
  const double start = Now();
  // The gradients come out the same bits again; the linearization is kept.
  problem_->Quadraticize(trajectory, workspace_.lq_game, workspace_.problem_data);
  times.quadraticize_s += Now() - start;
}

bool IlqSolver::WithinTrustRegion(const Trajectory& trial, const Trajectory& reference) {
  const StateDistance* distance =
      options_.trust_region_in_nonlinear_state ? problem_->state_distance.get() : nullptr;
  if (distance == nullptr) {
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
  const int nx = problem_->dims().nx();
  const bool all_dims = options_.trust_region_dims.empty();
  const int count = all_dims ? nx : static_cast<int>(options_.trust_region_dims.size());
  Vector& difference = workspace_.state_difference;
  for (int k = 0; k <= problem_->horizon; ++k) {
    distance->Difference(trial.states.col(k), reference.states.col(k), difference,
                         *workspace_.distance_data);
    for (int c = 0; c < count; ++c) {
      const int d = all_dims ? c : options_.trust_region_dims[c];
      if (!(std::abs(difference(d)) < options_.trust_region)) return false;
    }
  }
  return true;
}

void IlqSolver::EvaluateStationarity(int p, bool evaluated_in_line_search) {
  IlqWorkspace& ws = workspace_;
  if (evaluated_in_line_search) {  // the same evaluation of the same LQ game and gains
    ws.gradient_history.col(p) = ws.trial_gradients;
    ws.stationarity_history.col(p) = ws.trial_stationarity;
  } else {
    stationarity_.Evaluate(ws.lq_game, ws.strategy.P, ws.cost_history.col(p),
                           ws.gradient_history.col(p), ws.stationarity_history.col(p));
  }
  const double measure = ws.stationarity_history.col(p).maxCoeff();
  results_.log[p].stationarity = measure;
  // Polishing's stall test compares only the undamped iterates with the damped fixed point.
  const bool polishing_starts = ws.polishing && p - 1 == ws.stall_origin;
  const double previous = p > 0 && !polishing_starts ? ws.best_measure(p - 1) : kInfinity;
  ws.best_measure(p) = std::isnan(measure) ? previous : std::min(previous, measure);
}

bool IlqSolver::DampStall(int p) {
  IlqWorkspace& ws = workspace_;
  if (ConvexifiesSteps() && !ws.convexify_stalled) {
    // Convexified steps stall short of saddles (the symmetric circle crossing's): the first
    // stall hands over to plain steps, which reach the saddle and its escape.
    ws.convexify_stalled = true;
    ws.stall_origin = p;
    return true;
  }
  if (ws.stall_level == options_.stall_damping) return false;
  ++ws.stall_level;
  ws.stall_origin = p;
  return true;
}

double IlqSolver::StallDamping() const {
  const IlqWorkspace& ws = workspace_;
  return ws.polishing || ws.stall_level == 0 ? 0.0 : DampingLadder::At(ws.stall_level);
}

void IlqSolver::StartPolishing(int p) {
  IlqWorkspace& ws = workspace_;
  ws.polishing = true;
  ws.damping = 0.0;
  ws.overlong_damping = 0.0;
  ws.stall_origin = p;
}

void IlqSolver::RelaxDamping() {
  IlqWorkspace& ws = workspace_;
  ws.damping /= DampingLadder::kFactor;
  if (ws.damping < DampingLadder::kFirst) ws.damping = 0.0;
}

void IlqSolver::AdaptOverlongDamping(int p) {
  IlqWorkspace& ws = workspace_;
  if (!options_.damp_overlong_steps || p == 0) return;
  const bool progress = ws.best_measure(p) < ws.best_measure(p - 1);
  ws.overlong_damping = OverlongStepDamping::Next(ws.overlong_damping, ws.overlong_trials,
                                                  results_.log[p].backtracks, progress);
}

LqSolveStatus IlqSolver::SolveDamped(double damping) {
  IlqWorkspace& ws = workspace_;
  LqGame& game = ws.lq_game;
  const double floor = ws.polishing ? 0.0 : options_.control_regularization;
  const bool damped = floor > 0.0 || damping > 0.0;
  ws.last_step_damped = damped;
  const GameDims& d = problem_->dims();
  if (damped) {
    for (int k = 0; k < problem_->horizon; ++k) {
      for (int i = 0; i < d.num_players(); ++i) {
        auto diagonal = game.stages[k].costs[i].R[i].diagonal();
        auto saved = ws.own_input_diagonal.col(k).segment(d.input_offset(i), d.input_dim(i));
        saved = diagonal;
        diagonal.array() += floor + damping * saved.array().abs();
      }
    }
  }
  const LqSolveStatus status = lq_solver_.Solve(game, ws.strategy);
  if (damped) {  // the game stays the undamped one that the stationarity tests read
    for (int k = 0; k < problem_->horizon; ++k) {
      for (int i = 0; i < d.num_players(); ++i) {
        game.stages[k].costs[i].R[i].diagonal() =
            ws.own_input_diagonal.col(k).segment(d.input_offset(i), d.input_dim(i));
      }
    }
  }
  return status;
}

bool IlqSolver::Convexifying() const {
  const IlqWorkspace& ws = workspace_;
  return ConvexifiesSteps() && !ws.convexify_stalled && !ws.polishing;
}

bool IlqSolver::RetryDamped(LqSolveStatus status, double damping) const {
  if (damping >= DampingLadder::kLast) return false;
  if (status != LqSolveStatus::kSuccess) return options_.adaptive_damping;
  // A stage problem without a minimum: the player's "response" climbs its cost.
  return Convexifying() && lq_solver_.nonconvex_player() >= 0;
}

IlqSolver::Outcome IlqSolver::SolveLqGame(int p) {
  IlqWorkspace& ws = workspace_;
  const double start = Now();
  double damping = std::max({ws.damping, StallDamping(), ws.overlong_damping});
  LqSolveStatus status = LqSolveStatus::kSingular;
  bool solved_once = false, out_of_time = false;
  double now = start;
  while (!(out_of_time = WouldOverrun(now, longest_.lq_solve_s))) {
    if (solved_once) {
      // A singular or nonconvex step climbs the ladder (RelaxDamping descends it).
      const double raised = std::max(DampingLadder::kFirst, damping * DampingLadder::kFactor);
      damping = ws.damping = std::min(DampingLadder::kLast, raised);
    }
    lq_solver_.check_convexity = Convexifying();
    status = SolveDamped(damping);
    lq_solver_.check_convexity = false;
    solved_once = true;
    const double solved = Now();
    longest_.lq_solve_s = std::max(longest_.lq_solve_s, solved - now);
    now = solved;
    if (!RetryDamped(status, damping)) break;
  }
  results_.log[p].damping = damping;
  results_.phase_times.lq_solve_s += now - start;
  if (status == LqSolveStatus::kSuccess) return {};
  std::ostringstream why;
  if (out_of_time) {
    why << "the time budget max_time_s left no room for an LQ solve of iteration " << p + 1;
    if (solved_once) {
      why << " (the last, at damping " << damping << ", was "
          << (status == LqSolveStatus::kSingular ? "singular" : "not finite") << ")";
    }
    return Outcome::Stop(SolveStatus::kTimeLimit, why.str());
  }
  if (ws.polishing) why << kPolishingFailed;
  why << "the LQ game of iteration " << p + 1 << " is "
      << (status == LqSolveStatus::kSingular ? "singular" : "not finite") << " at step "
      << lq_solver_.failed_stage();
  return Outcome::Stop(SolveStatus::kNumericalFailure, why.str());
}

double IlqSolver::TrialStationarity(bool gradients_only) {
  IlqWorkspace& ws = workspace_;
  ComputeCosts(ws.trial, ws.trial_costs);
  BuildLqGame(ws.trial, results_.phase_times, gradients_only);
  stationarity_.Evaluate(ws.lq_game, ws.strategy.P, ws.trial_costs, ws.trial_gradients,
                         ws.trial_stationarity);
  return ws.trial_stationarity.maxCoeff();
}

IlqSolver::Step IlqSolver::LineSearch(int p, double initial_step) {
  IlqWorkspace& ws = workspace_;
  const double start = Now();
  Step result;
  result.step_size = initial_step;
  bool any_finite = false, last_trial_singular = false, out_of_time = false;
  // Non-monotone (Grippo–Lampariello–Lucidi): the reference is the largest max_i σ_i of the
  // last few iterates, so that a step may raise σ for a while on its way down.
  double reference = 0.0;
  for (int q = std::max(0, p - kNonmonotoneMemory + 1); q <= p; ++q) {
    if (!std::isnan(results_.log[q].stationarity)) {
      reference = std::max(reference, results_.log[q].stationarity);
    }
  }
  int rejections = 0;  // trials inside the trust region that did not lower max_i σ_i
  ws.overlong_trials = 0;
  double now = start;
  for (; result.backtracks <= options_.max_backtracks; ++result.backtracks) {
    // An accepted trial is recorded at once: the check keeps room for that too.
    if ((out_of_time = WouldOverrun(now, longest_.trial_s + longest_.record_s))) break;
    const double trial_start = now;
    const bool finite = Rollout(ws.current, result.step_size, ws.trial);
    any_finite |= finite;
    last_trial_singular = finite && !problem_->Admissible(ws.trial);
    bool accepted = false;
    if (finite && !last_trial_singular && WithinTrustRegion(ws.trial, ws.current)) {
      accepted = options_.stationarity_backtracks == 0;
      if (!accepted) {
        // The trial's LQ game is the next iteration's if the trial is accepted. A first trial
        // mostly is, so it is built in full; after a rejection the Hessians wait for an
        // acceptance (Run completes them), since σ_i reads only A, B, gradients and R_ii.
        const double evaluation_start = Now();
        result.gradients_only = rejections > 0;
        const double trial = TrialStationarity(result.gradients_only);
        results_.phase_times.line_search_s -= Now() - evaluation_start;  // timed as its phases
        result.lq_game_built = true;
        accepted = trial < (1.0 - 1e-4 * result.step_size) * reference ||
                   ++rejections > options_.stationarity_backtracks;
      }
    } else {
      ++ws.overlong_trials;
    }
    now = Now();
    longest_.trial_s = std::max(longest_.trial_s, now - trial_start);
    if (accepted) break;
    result.step_size *= options_.step_decay;
  }
  results_.phase_times.line_search_s += now - start;
  if (!out_of_time && result.backtracks <= options_.max_backtracks) return result;
  result.lq_game_built = false;
  std::ostringstream why;
  if (out_of_time) {
    why << "the time budget max_time_s left no room for trial " << result.backtracks + 1
        << " of the line search of iteration " << p + 1;
    result.outcome = Outcome::Stop(SolveStatus::kTimeLimit, why.str());
  } else if (!any_finite) {
    why << "every trial rollout of iteration " << p + 1 << " was not finite";
    result.outcome = Outcome::Stop(SolveStatus::kNumericalFailure, why.str());
  } else if (last_trial_singular) {
    std::string reason;
    problem_->Admissible(ws.trial, &reason);
    why << "every trial step of iteration " << p + 1 << " crossed a singular state: " << reason;
    result.outcome = Outcome::Stop(SolveStatus::kSingular, why.str());
  } else {
    why << "no step in " << options_.max_backtracks + 1 << " trials of iteration " << p + 1
        << " stayed inside the trust region";
    result.outcome = Outcome::Stop(SolveStatus::kLineSearchFailed, why.str());
  }
  return result;
}

IlqSolver::Outcome IlqSolver::Test(int p) const {
  const IterationRecord& last = results_.log[p];
  // Iterate 0 took no step: under the stationarity test a warm start that is already
  // stationary needs none.
  const bool small_step = p == 0 || last.trajectory_change < options_.convergence_tolerance;
  if (options_.convergence_test == ConvergenceTest::kTrajectoryChange) {
    // A backtracked step is bounded by the trust region, not by the game.
    if (p > 0 && small_step && last.backtracks == 0) {
      return Outcome::Stop(SolveStatus::kConverged,
                           "the trajectory changed by less than the tolerance");
    }
  } else if (small_step && last.stationarity <= options_.stationarity_tolerance) {
    return Outcome::Stop(SolveStatus::kConverged,
                         "every player is stationary to the tolerance and the step is small");
  }
  const int window = options_.stall_window;
  if (window > 0 && p - workspace_.stall_origin >= window &&
      !(workspace_.best_measure(p) <= options_.stall_decrease * workspace_.best_measure(p - window))) {
    std::ostringstream why;
    if (workspace_.polishing) {
      why << kPolishingFailed;
    } else if (workspace_.stall_level > 0) {
      why << "after " << workspace_.stall_level << " raises of the damping, ";
    }
    if (workspace_.best_measure(p) <= options_.stationarity_tolerance) {
      why << "stationary to the tolerance, but no step of the last " << window
          << " iterations changed the trajectory by less than convergence_tolerance";
    } else {
      why << "the stationarity measure fell by less than a factor " << options_.stall_decrease
          << " in " << window << " iterations (best " << workspace_.best_measure(p) << ")";
    }
    return Outcome::Stop(SolveStatus::kStalled, why.str());
  }
  return {};
}

IlqSolver::Outcome IlqSolver::SecondOrderTest(Outcome converged) {
  if (options_.convergence_test != ConvergenceTest::kStationarity) return converged;
  const double start = Now();
  if (WouldOverrun(start, longest_.lq_solve_s)) {
    return Outcome::Stop(SolveStatus::kTimeLimit,
                         "every player is stationary to the tolerance and the step is small, but "
                         "the time budget max_time_s left no room for the second-order test");
  }
  lq_solver_.check_convexity = true;
  const LqSolveStatus status = lq_solver_.Solve(workspace_.lq_game, workspace_.check_strategy);
  lq_solver_.check_convexity = false;
  results_.phase_times.lq_solve_s += Now() - start;
  if (status == LqSolveStatus::kSuccess && lq_solver_.nonconvex_player() < 0) return converged;
  std::ostringstream why;
  if (status != LqSolveStatus::kSuccess) {
    why << "stationary, but the LQ game at the iterate is "
        << (status == LqSolveStatus::kSingular ? "singular" : "not finite") << " at step "
        << lq_solver_.failed_stage();
    return Outcome::Stop(SolveStatus::kNumericalFailure, why.str());
  }
  why << "stationary, but player " << lq_solver_.nonconvex_player()
      << "'s input Hessian is not positive definite at step " << lq_solver_.nonconvex_stage()
      << ": a saddle of its problem, not an equilibrium";
  return Outcome::Stop(SolveStatus::kSaddlePoint, why.str());
}

std::vector<int> IlqSolver::SaddleDeviators(const CertificateResults& certificate, int flagged,
                                            double threshold) {
  std::vector<int> deviators;
  for (int i = 0; i < static_cast<int>(certificate.players.size()); ++i) {
    if (certificate.players[i].relative_nash_gap > threshold) deviators.push_back(i);
  }
  // The player with negative curvature first: its deviation leaves the saddle by its own
  // inputs. The others' gains may come from that player's linear feedback, far from the
  // saddle (docs/algorithm.md, "Escaping a saddle"); they follow by the size of the gain.
  std::stable_sort(deviators.begin(), deviators.end(), [&](int a, int b) {
    if ((a == flagged) != (b == flagged)) return a == flagged;
    return certificate.players[a].relative_nash_gap > certificate.players[b].relative_nash_gap;
  });
  return deviators;
}

bool IlqSolver::AcceptIfCertified(const CertificateResults& certificate) {
  const Vector& sigma = results_.stationarity;
  if (!certificate.certified || !sigma.allFinite() ||
      !(sigma.maxCoeff() <= options_.stationarity_tolerance)) {
    return false;
  }
  std::ostringstream why;
  why << "stationary to the tolerance, and no player's best unilateral deviation gains more "
         "than "
      << certificate.max_relative_gap << " of its cost (the Nash certificate's threshold "
      << certificate.relative_gap_threshold
      << "), though the solve had stopped: " << results_.message;
  results_.status = SolveStatus::kConverged;
  results_.message = why.str();
  return true;
}

void IlqSolver::RestartFrom(const Matrix& saddle_controls, const Matrix& deviation, int deviator) {
  // The deviator's inputs with the others' open-loop ones: far from the saddle the others'
  // linear feedback can drive them anywhere (the deviation may gain by exactly that).
  const GameDims& d = problem_->dims();
  Trajectory& start_inputs = workspace_.trial;
  start_inputs.controls = saddle_controls;
  start_inputs.controls.middleRows(d.input_offset(deviator), d.input_dim(deviator)) =
      deviation.middleRows(d.input_offset(deviator), d.input_dim(deviator));
  for (Matrix& P : workspace_.strategy.P) P.setZero();
  workspace_.strategy.alpha.setZero();
  Rollout(start_inputs, 0.0, workspace_.current);
}

void IlqSolver::RunEscapingSaddles(double start) {
  workspace_.after_saddle = false;
  Run(start);
  PhaseTimes times = results_.phase_times;
  double longest_piece = results_.longest_piece_s;
  int escapes = 0;
  std::unique_ptr<NashCertifier> certifier;  // a saddle is rare: no workspace kept for it
  const CertificateResults* certificate = nullptr;
  Matrix saddle_controls;
  std::vector<int> deviators;
  std::size_t next = 0;
  // A first run that stalls is certified too, at its best iterate: a deviation that gains proves
  // it no equilibrium and starts past the slope the iteration crawls along (docs/algorithm.md).
  // A restart from it counts only if it converges where the certificate passes (else it goes on
  // from there, as from a saddle); if none does, the stall is what the solve returns.
  std::unique_ptr<IlqResults> stall;
  bool certified = false;
  double threshold = 0.0;
  auto certify = [&] {
    CertificateOptions check;
    check.max_time_s = options_.max_time_s - (Now() - start);
    if (!(check.max_time_s > 0.0)) return false;
    certifier = std::make_unique<NashCertifier>(problem_, check);
    certificate = &certifier->Certify(results_);
    threshold = check.relative_gap_threshold;
    return true;
  };
  for (; escapes < options_.saddle_escapes; ++escapes) {
    const bool stalled = certificate == nullptr && results_.status == SolveStatus::kStalled;
    const bool converged_after_stall = stall && results_.status == SolveStatus::kConverged;
    if (results_.status == SolveStatus::kSaddlePoint || stalled || converged_after_stall) {
      // The player the second-order test flags at a saddle; none elsewhere.
      const bool saddle = results_.status == SolveStatus::kSaddlePoint;
      const int flagged = saddle ? lq_solver_.nonconvex_player() : -1;
      if (stalled) stall = std::make_unique<IlqResults>(results_);
      if (!certify()) break;
      if ((certified = converged_after_stall && certificate->certified)) break;
      if ((certified = AcceptIfCertified(*certificate))) break;
      deviators = SaddleDeviators(*certificate, flagged, threshold);
      saddle_controls = results_.trajectory.controls;
      next = 0;
    } else if (certificate == nullptr || results_.status == SolveStatus::kConverged ||
               results_.status == SolveStatus::kTimeLimit) {
      break;
    }
    // Else the last restart ended neither at an equilibrium nor at a saddle: the next
    // deviation from the same saddle starts the next one.
    if (next == 2 * deviators.size()) break;
    const int deviator = deviators[next / 2];
    RestartFrom(saddle_controls, certificate->players[deviator].best_response.controls, deviator);
    // Each deviation first with convexified steps, then plain ones: near the saddle the
    // players' LQ problems are nonconvex and plain steps may return there, yet neither kind
    // reaches an equilibrium from every start (docs/algorithm.md, "Escaping a saddle").
    workspace_.after_saddle = next++ % 2 == 0;
    Run(start);
    times += results_.phase_times;
    longest_piece = std::max(longest_piece, results_.longest_piece_s);
  }
  if (stall) {
    // The budget's last restart converged unchecked.
    if (!certified && results_.status == SolveStatus::kConverged) {
      certified = certify() && certificate->certified;
    }
    if (!certified) results_ = std::move(*stall);
    results_.solve_time_s = Now() - start;
  }
  results_.saddle_escapes = escapes;
  results_.phase_times = times;
  results_.longest_piece_s = longest_piece;
  if (escapes > 0) {
    results_.message += " (after " + std::to_string(escapes) + " restart" +
                        (escapes > 1 ? "s" : "") + (stall ? " from a stall)" : " from a saddle)");
  }
}

void IlqSolver::Run(double start) {
  IlqWorkspace& ws = workspace_;
  PhaseTimes& times = results_.phase_times;
  times = PhaseTimes{};
  results_.log.clear();
  results_.failed_iteration = -1;
  results_.iterations = 0;
  ws.damping = 0.0;
  ws.overlong_damping = 0.0;
  ws.stall_level = 0;
  ws.stall_origin = 0;
  ws.polishing = false;
  ws.convexify_stalled = false;
  ws.last_step_damped = false;
  deadline_s_ = start + options_.max_time_s;
  longest_ = LongestWork{};
  // A solve that runs out (time, iterations, stall, line search) returns its iterate closest
  // to stationarity; the paper's protocol returns its last one, as the reference does.
  const bool keep_best = std::isfinite(options_.max_time_s) ||
                         options_.convergence_test == ConvergenceTest::kStationarity;
  int best_iteration = -1;
  double best_measure = kInfinity;
  auto copy_best = [&] {
    ws.best = ws.current;
    for (int k = 0; k < problem_->horizon; ++k) ws.best_feedback[k] = ws.strategy.P[k];
  };

  auto record = [&](int p, const Step& step, double change) {
    const double record_start = Now();
    // An accepted trial whose LQ game the line search built was costed there.
    if (step.lq_game_built) {
      ws.cost_history.col(p) = ws.trial_costs;
    } else {
      ComputeCosts(ws.current, ws.cost_history.col(p));
    }
    ws.stationarity_history.col(p).setConstant(kNaN);
    ws.gradient_history.col(p).setConstant(kNaN);
    results_.log.push_back({p, step.step_size, step.backtracks, change, Now() - start, kNaN, 0.0});
    if (callback_) callback_(results_.log.back(), ws.current);
    longest_.record_s = std::max(longest_.record_s, Now() - record_start);
  };

  Outcome outcome;
  if (!ws.current.states.allFinite() || !ws.current.controls.allFinite()) {
    outcome = Outcome::Stop(SolveStatus::kNumericalFailure, "the initial rollout is not finite");
  } else {
    record(0, Step{}, 0.0);
    if (!ws.cost_history.col(0).allFinite()) {
      outcome = Outcome::Stop(SolveStatus::kNumericalFailure,
                              "the initial trajectory's cost is not finite");
    }
  }
  if (outcome.done) results_.failed_iteration = 0;
  double step_start = first_step_;
  bool lq_game_built = false;  // the LQ game at the current iterate is already built
  bool gradients_only = false;  // ... with the gradients only
  for (int p = 0; !outcome.done; ++p) {
    const double evaluation_start = Now();
    if (WouldOverrun(evaluation_start, longest_.evaluation_s)) {
      std::ostringstream why;
      why << "the time budget max_time_s left no room for iteration " << p + 1;
      outcome = Outcome::Stop(SolveStatus::kTimeLimit, why.str());
      break;
    }
    NoMallocScope no_malloc;
    if (!lq_game_built) {
      BuildLqGame(ws.current, times);
    } else if (gradients_only) {
      CompleteLqGame(ws.current, times);
    }
    EvaluateStationarity(p, lq_game_built);
    longest_.evaluation_s = std::max(longest_.evaluation_s, Now() - evaluation_start);
    RelaxDamping();
    AdaptOverlongDamping(p);
    // Before the LQ solve below overwrites the feedback the iterate was rolled out with.
    if (keep_best && results_.log[p].stationarity < best_measure) {
      best_measure = results_.log[p].stationarity;
      best_iteration = p;
      copy_best();
    }
    outcome = Test(p);
    if (outcome.status == SolveStatus::kStalled && !ws.polishing && DampStall(p)) outcome = {};
    if (outcome.status == SolveStatus::kConverged && ws.last_step_damped) {
      // A damped LQ step's gains are not the players' equilibrium responses, so its fixed
      // point is not the game's: converge once more with undamped steps (docs/algorithm.md).
      if (!ws.polishing) StartPolishing(p);
      outcome = {};
    }
    if (outcome.done) {
      if (outcome.status == SolveStatus::kConverged) outcome = SecondOrderTest(std::move(outcome));
      break;
    }
    if (p == options_.max_iterations) {
      outcome = Outcome::Stop(SolveStatus::kMaxIterations,
                              "max_iterations reached before convergence");
      break;
    }
    Step step;
    if (!(outcome = SolveLqGame(p)).done) outcome = (step = LineSearch(p, step_start)).outcome;
    if (outcome.done) {
      if (outcome.status != SolveStatus::kTimeLimit) results_.failed_iteration = p + 1;
      break;
    }
    lq_game_built = step.lq_game_built;
    gradients_only = step.gradients_only;
    const double change = (ws.trial.states - ws.current.states).cwiseAbs().maxCoeff();
    std::swap(ws.current, ws.trial);
    results_.iterations = p + 1;
    record(p + 1, step, change);
    if (!ws.cost_history.col(p + 1).allFinite()) {
      outcome = Outcome::Stop(SolveStatus::kNumericalFailure, "a player's cost is not finite");
      results_.failed_iteration = p + 1;
      break;
    }
    if (options_.step_growth > 1.0) {
      step_start = step.backtracks == 0 ? std::min(1.0, step.step_size * options_.step_growth)
                                        : std::max(options_.initial_step, step.step_size);
    }
  }
  results_.status = outcome.status;
  results_.message = std::move(outcome.message);
  const SolveStatus status = results_.status;
  const bool return_best =
      best_iteration >= 0 &&
      (status == SolveStatus::kTimeLimit || status == SolveStatus::kStalled ||
       status == SolveStatus::kMaxIterations || status == SolveStatus::kLineSearchFailed);
  const int returned = return_best ? best_iteration : results_.iterations;
  results_.returned_iteration = returned;
  results_.trajectory = return_best ? ws.best : ws.current;
  results_.feedback = return_best ? ws.best_feedback : ws.strategy.P;
  const int logged = static_cast<int>(results_.log.size());
  results_.cost_log = ws.cost_history.leftCols(logged);
  results_.stationarity_log = ws.stationarity_history.leftCols(logged);
  results_.gradient_norm_log = ws.gradient_history.leftCols(logged);
  if (logged > 0) {
    results_.player_costs = ws.cost_history.col(returned);
    results_.stationarity = ws.stationarity_history.col(returned);
    results_.gradient_norms = ws.gradient_history.col(returned);
  } else {
    results_.player_costs.setConstant(kNaN);
    results_.stationarity.setConstant(kNaN);
    results_.gradient_norms.setConstant(kNaN);
  }
  results_.solve_time_s = Now() - start;
  results_.longest_piece_s =
      std::max({longest_.evaluation_s, longest_.lq_solve_s, longest_.trial_s + longest_.record_s});
}

}  // namespace flinq
