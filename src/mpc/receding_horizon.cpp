// SPDX-License-Identifier: BSD-3-Clause
#include "flinq/mpc/receding_horizon.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <vector>

#include "flinq/core/check.hpp"
#include "flinq/core/thread_clock.hpp"

namespace flinq::mpc {
namespace {

using Clock = std::chrono::steady_clock;

/// The solver's budget when the margin takes the whole replan budget: it then returns the
/// rollout of the shifted plan from the measured state.
constexpr double kMinimumSolveBudgetS = 1e-9;

/// Un-backtracked full steps a solve must end with (all of them, if it took fewer) for the next
/// replan to start with a full step.
constexpr int kFullStepsToCarry = 2;

constexpr std::size_t kMessageCapacity = 512;

/// A cost of the planner's game: evaluated at window_start + t, since the receding game runs
/// on its own grid t = k·dt and the planner moves the window by setting *window_start before
/// each solve; and started at the scenario's start whatever state a replan starts from, since
/// every plan is part of the one game that began there (docs/mpc.md).
class WindowedCost final : public PlayerCostModel {
 public:
  WindowedCost(std::shared_ptr<const PlayerCostModel> inner,
               std::shared_ptr<const double> window_start,
               std::shared_ptr<const Vector> game_start)
      : inner_(std::move(inner)),
        window_start_(std::move(window_start)),
        game_start_(std::move(game_start)) {}

  const GameDims& dims() const override { return inner_->dims(); }
  bool ReadsInput(int j) const override { return inner_->ReadsInput(j); }
  bool ReadsState(int index) const override { return inner_->ReadsState(index); }
  std::unique_ptr<CostData> CreateData() const override { return inner_->CreateData(); }
  void ShareScratch(CostData& data, CostData& other) const override {
    inner_->ShareScratch(data, other);
  }
  void Start(const VectorCRef& /*x0*/, CostData& data) const override {
    inner_->Start(*game_start_, data);
  }
  double StageCost(double t, const VectorCRef& x, const VectorCRef& u,
                   CostData& data) const override {
    return inner_->StageCost(*window_start_ + t, x, u, data);
  }
  double TerminalCost(double t, const VectorCRef& x, CostData& data) const override {
    return inner_->TerminalCost(*window_start_ + t, x, data);
  }
  void QuadraticizeStage(double t, const VectorCRef& x, const VectorCRef& u, StageQuadratic& out,
                         CostData& data) const override {
    inner_->QuadraticizeStage(*window_start_ + t, x, u, out, data);
  }
  void QuadraticizeTerminal(double t, const VectorCRef& x, MatrixRef Q, VectorRef l,
                            CostData& data) const override {
    inner_->QuadraticizeTerminal(*window_start_ + t, x, Q, l, data);
  }
  void QuadraticizeStageGradient(double t, const VectorCRef& x, const VectorCRef& u, int own,
                                 StageQuadratic& out, CostData& data) const override {
    inner_->QuadraticizeStageGradient(*window_start_ + t, x, u, own, out, data);
  }

 private:
  std::shared_ptr<const PlayerCostModel> inner_;
  std::shared_ptr<const double> window_start_;
  std::shared_ptr<const Vector> game_start_;
};

/// A solve's returned iterate can be executed: finite, and its states admissible for the
/// solver's model (a `singular` solve returns its last accepted iterate, whose every state the
/// line search checked, but a solve that stops at iteration 0 returns the unchecked rollout).
bool Usable(const IlqResults& r, const GameProblem& game) {
  if (!r.trajectory.states.allFinite() || !r.trajectory.controls.allFinite()) return false;
  for (const Matrix& P : r.feedback) {
    if (!P.allFinite()) return false;
  }
  for (int k = 0; k < r.trajectory.states.cols(); ++k) {  // a shrinking plan is shorter than K
    if (!game.dynamics->IsAdmissible(r.trajectory.states.col(k))) return false;
  }
  return true;
}

PlanStatus StatusOf(SolveStatus status) {
  switch (status) {
    case SolveStatus::kConverged:
      return PlanStatus::kConverged;
    case SolveStatus::kTimeLimit:
      return PlanStatus::kBestIterate;
    case SolveStatus::kNumericalFailure:
      return PlanStatus::kFallback;
    case SolveStatus::kSingular:  // every trial step crossed a singular state: the last iterate
    case SolveStatus::kMaxIterations:
    case SolveStatus::kLineSearchFailed:
    case SolveStatus::kStalled:
    case SolveStatus::kSaddlePoint:
      break;
  }
  return PlanStatus::kNotConverged;
}

}  // namespace

const char* ToString(PlanStatus status) {
  switch (status) {
    case PlanStatus::kConverged:
      return "converged";
    case PlanStatus::kBestIterate:
      return "best_iterate";
    case PlanStatus::kNotConverged:
      return "not_converged";
    case PlanStatus::kFallback:
      return "fallback";
    case PlanStatus::kFailed:
      break;
  }
  return "failed";
}

const char* ToString(HorizonMode mode) {
  return mode == HorizonMode::kReceding ? "receding" : "shrinking";
}

const char* ToString(TimeReference reference) {
  return reference == TimeReference::kAbsolute ? "absolute" : "horizon";
}

HorizonMode ParseHorizonMode(const std::string& name) {
  if (name == "receding") return HorizonMode::kReceding;
  FLINQ_THROW_UNLESS(name == "shrinking",
                     "horizon must be \"receding\" or \"shrinking\", got \"" << name << "\"");
  return HorizonMode::kShrinking;
}

void PlannerOptions::Validate() const {
  FLINQ_THROW_UNLESS(budget_s > 0.0, "budget_s must be positive, got " << budget_s);
  FLINQ_THROW_UNLESS(first_budget_s > 0.0,
                     "first_budget_s must be positive, got " << first_budget_s);
}

RecedingHorizonPlanner::RecedingHorizonPlanner(const Scenario& scenario, PlannerOptions options,
                                               const IlqOptions& solver_options)
    : scenario_(scenario),
      options_(options),
      warm_options_(solver_options),
      first_options_(solver_options),
      window_start_(std::make_shared<double>(0.0)),
      warm_first_step_(solver_options.initial_step) {
  options_.Validate();
  if (options_.solver == SolverKind::kFlat) {
    FLINQ_THROW_UNLESS(scenario.flat.problem != nullptr,
                       "the flat game is unavailable: " << scenario.flat_unavailable);
    game_ = scenario.flat.problem;
    flat_hold_ = std::make_unique<FlatInputHold>(*scenario.flat.flat);
  } else {
    game_ = scenario.baseline;
  }
  warm_options_.max_time_s = options_.budget_s;
  first_options_.max_time_s = options_.first_budget_s;
  // A budgeted replan does not spend its budget certifying a saddle to escape it (a
  // certificate's steps are not bounded like the solver's pieces): it executes the saddle's
  // iterate as not_converged, and the next replan starts from it.
  if (std::isfinite(options_.budget_s)) warm_options_.saddle_escapes = 0;
  warm_options_.Validate(game_->dims().nx());

  auto receding = std::make_shared<GameProblem>(*game_);
  receding->initial_time = 0.0;
  const auto game_start = std::make_shared<const Vector>(game_->initial_state);
  for (auto& cost : receding->costs) {
    cost = std::make_shared<WindowedCost>(cost, window_start_, game_start);
  }
  receding_problem_ = receding;
  if (options_.horizon_mode == HorizonMode::kReceding) {
    first_solver_ = std::make_unique<IlqSolver>(receding_problem_, first_options_);
    // Without a budget the first solve's clock only times its pieces, for the replans' margin:
    // on the thread's CPU clock, time the thread is descheduled does not inflate them.
    if (!std::isfinite(options_.first_budget_s)) first_solver_->SetClock(ThreadCpuSeconds);
    // Built here, not in the first warm replan, whose budget it would spend (5–10 ms on
    // roundabout).
    warm_solver_ = std::make_unique<IlqSolver>(receding_problem_, warm_options_);
  }
  dynamics_data_ = game_->dynamics->CreateData();
  const GameDims& d = game_->dims();
  const int K = game_->horizon;
  plan_.nominal = warm_.nominal = Trajectory(d.nx(), d.nu(), K);
  plan_.feedback = warm_.feedback = std::vector<Matrix>(K, Matrix::Zero(d.nu(), d.nx()));
  plan_.states = warm_.states = Matrix::Zero(scenario.baseline->dims().nx(), K + 1);
  plan_.stationarity = warm_.stationarity = Vector::Zero(d.num_players());
  // Solver messages are short: the replans' copies of them then reuse this capacity.
  plan_.message.reserve(kMessageCapacity);
  state_ = Vector::Zero(d.nx());
  scratch_ = Vector::Zero(d.nx());
  dz_ = Vector::Zero(d.nu());
}

RecedingHorizonPlanner::~RecedingHorizonPlanner() = default;

void RecedingHorizonPlanner::ToSolverState(const VectorCRef& x, VectorRef state) const {
  if (options_.solver == SolverKind::kFlat) {
    scenario_.flat.flat->ToFlatState(x, state);
  } else {
    state = x;
  }
}

int RecedingHorizonPlanner::StepOf(double t) const {
  const double steps = (t - initial_time_) / game_->dt();
  const double rounded = std::round(steps);
  FLINQ_THROW_UNLESS(std::isfinite(t) && std::abs(steps - rounded) < 1e-6,
                     "t = " << t << " is not on the plan grid t0 + k·dt (t0 = " << initial_time_
                            << ", dt = " << game_->dt() << ")");
  return static_cast<int>(rounded);
}

const Plan& RecedingHorizonPlanner::Replan(double t, const VectorCRef& x_measured) {
  const Clock::time_point start = Clock::now();
  const double cpu_start = ThreadCpuSeconds();
  FLINQ_THROW_UNLESS(
      x_measured.size() == scenario_.baseline->dims().nx() && x_measured.allFinite(),
      "x_measured must be a finite state of size " << scenario_.baseline->dims().nx());
  const bool first = !started_;
  if (first) {
    initial_time_ = t;
    started_ = true;
  }
  const int K = game_->horizon;
  const int step = StepOf(t);
  const int elapsed = step - plan_.start_step;
  FLINQ_THROW_UNLESS(first || (elapsed >= 0 && elapsed < plan_.nominal.horizon()),
                     "t = " << t << " is outside the previous plan, which starts at "
                            << plan_.start_time << " and has " << plan_.nominal.horizon()
                            << " steps");
  const bool shrinking = options_.horizon_mode == HorizonMode::kShrinking;
  const int horizon = shrinking ? K - step : K;
  FLINQ_THROW_UNLESS(horizon >= 1, "t = " << t
                                          << " is at or after the final time of a "
                                             "shrinking horizon");
  if (!first) ShiftPlan(elapsed, horizon);

  ToSolverState(x_measured, state_);
  const bool admissible = state_.allFinite() && game_->dynamics->IsAdmissible(state_);
  const IlqResults* results = nullptr;
  bool cold_start = first;
  std::unique_ptr<IlqSolver> shrinking_solver;
  if (admissible) {
    IlqSolver* solver = first ? first_solver_.get() : warm_solver_.get();
    if (shrinking) {
      // The planner's costs, on the absolute clock: the window stays at 0.
      auto problem = std::make_shared<GameProblem>(*receding_problem_);
      problem->horizon = horizon;
      problem->initial_time = t;
      shrinking_solver =
          std::make_unique<IlqSolver>(std::move(problem), first ? first_options_ : warm_options_);
      solver = shrinking_solver.get();
    } else {
      *window_start_ =
          options_.time_reference == TimeReference::kAbsolute ? t : game_->initial_time;
    }
    if (!first) solver->SetFirstStep(warm_first_step_);
    results =
        first ? &solver->Solve(state_) : &solver->Solve(state_, warm_.nominal, warm_.feedback);
    if (!first && results->iterations == 0 && !Usable(*results, *game_)) {
      if (const IlqResults* cold = ColdRetry(*solver, start)) {
        results = cold;
        cold_start = true;
      }
    }
    warm_first_step_ = NextWarmFirstStep(*results);
  }
  if (first && results != nullptr) ReserveBudgetMargin(*results);
  Accept(results, first, cold_start);
  plan_.start_step = step;
  plan_.start_time = t;
  plan_.latency_s = std::chrono::duration<double>(Clock::now() - start).count();
  plan_.cpu_time_s = ThreadCpuSeconds() - cpu_start;
  const double budget = first ? options_.first_budget_s : options_.budget_s;
  plan_.deadline_met = plan_.latency_s <= budget;
  plan_.cpu_deadline_met = plan_.cpu_time_s <= budget;
  return plan_;
}

const IlqResults* RecedingHorizonPlanner::ColdRetry(IlqSolver& solver, Clock::time_point start) {
  // The warm start's rollout from the measured state left the solver's domain, so no step from
  // it was admissible and the solve stopped at iteration 0. This happens to a flat plan that
  // rides the singular speed (a player slowed or stopped by the game): its states are within
  // ~1e-7 of min_speed, and the gains' correction of a measured state a few µm off the
  // prediction crosses it (docs/mpc.md, "The warm start"). A cold solve from zero inputs
  // starts inside the domain wherever the measured state is.
  const double left =
      warm_options_.max_time_s - std::chrono::duration<double>(Clock::now() - start).count();
  if (!(left > 0.0)) return nullptr;
  solver.SetMaxTime(left);
  solver.SetFirstStep(warm_options_.initial_step);
  const IlqResults& cold = solver.Solve(state_);
  solver.SetMaxTime(warm_options_.max_time_s);
  return &cold;
}

void RecedingHorizonPlanner::ReserveBudgetMargin(const IlqResults& cold) {
  // The solver starts no piece of work (an LQ solve, a line-search trial, an iterate's
  // evaluation) that, as long as the longest of its kind so far, would end past its budget, so
  // it overruns by at most what one piece takes beyond that. The replans keep the cold solve's
  // longest piece free (at most half the budget; on the CPU clock when the cold solve has no
  // budget): room for a piece that takes twice the longest of its kind, and for the replan's
  // work outside the solve, tens of µs (docs/mpc.md, "The budget").
  budget_margin_s_ = std::min(cold.longest_piece_s, 0.5 * options_.budget_s);
  warm_options_.max_time_s =
      std::max(options_.budget_s - budget_margin_s_, kMinimumSolveBudgetS);
  if (warm_solver_ != nullptr) warm_solver_->SetMaxTime(warm_options_.max_time_s);
}

double RecedingHorizonPlanner::NextWarmFirstStep(const IlqResults& results) const {
  // A solve that converged with full un-backtracked steps ended where the full step converges
  // (Newton-like); the next replan's game is this one moved by a step, its warm start this
  // solution shifted, so it starts with the full step too. After anything else: η0.
  const double eta0 = warm_options_.initial_step;
  if (!results.converged()) return eta0;
  if (results.iterations == 0) return warm_first_step_;  // no step: nothing learned
  const int steps = std::min(kFullStepsToCarry, results.iterations);
  for (int p = results.iterations - steps + 1; p <= results.iterations; ++p) {
    if (results.log[p].step_size != 1.0 || results.log[p].backtracks > 0) return eta0;
  }
  return 1.0;
}

void RecedingHorizonPlanner::ShiftPlan(int elapsed, int horizon) {
  const int previous = plan_.nominal.horizon();
  const GameDims& d = game_->dims();
  if (warm_.nominal.horizon() != horizon) {  // only a shrinking horizon changes length
    warm_.nominal = Trajectory(d.nx(), d.nu(), horizon);
    warm_.feedback.assign(horizon, Matrix::Zero(d.nu(), d.nx()));
    warm_.states.resize(plan_.states.rows(), horizon + 1);
  }
  Trajectory& w = warm_.nominal;
  const Trajectory& p = plan_.nominal;
  w.states.col(0) = p.states.col(elapsed);
  for (int k = 0; k < horizon; ++k) {
    const int source = k + elapsed;
    // The extension holds the last input and gain and rolls the game's dynamics forward.
    const int held = std::min(source, previous - 1);
    w.controls.col(k) = p.controls.col(held);
    warm_.feedback[k] = plan_.feedback[held];
    if (source + 1 <= previous) {
      w.states.col(k + 1) = p.states.col(source + 1);
    } else {
      game_->dynamics->Step(w.states.col(k), w.controls.col(k), w.states.col(k + 1),
                            *dynamics_data_);
    }
  }
  warm_.status = PlanStatus::kFallback;
  warm_.solve_status = plan_.solve_status;
  warm_.iterations = 0;
  warm_.stationarity.setConstant(std::numeric_limits<double>::quiet_NaN());
  MapStates(warm_);
}

void RecedingHorizonPlanner::Accept(const IlqResults* results, bool first, bool cold_start) {
  // A replan's cold solve cut short by the budget is a few iterations from zero inputs,
  // farther from an equilibrium than the previous plan (docs/mpc.md, "Statuses and the
  // fallback").
  const bool failed = results == nullptr || !Usable(*results, *game_) ||
                      StatusOf(results->status) == PlanStatus::kFallback ||
                      (!first && cold_start && results->status == SolveStatus::kTimeLimit);
  plan_.cold_start = cold_start;
  if (results != nullptr) {
    plan_.message = results->message;
    plan_.longest_piece_s = results->longest_piece_s;
  } else {
    plan_.message = "the measured state is not admissible for the solver's model";
    plan_.longest_piece_s = 0.0;
  }
  if (failed && !first) {
    const int start_step = plan_.start_step;
    plan_.nominal = warm_.nominal;
    plan_.feedback = warm_.feedback;
    plan_.states = warm_.states;
    plan_.start_step = start_step;
    plan_.status = PlanStatus::kFallback;
    plan_.solve_status = results ? results->status : SolveStatus::kSingular;
    plan_.iterations = results ? results->iterations : 0;
    plan_.stationarity.setConstant(std::numeric_limits<double>::quiet_NaN());
    return;
  }
  if (results == nullptr) {  // the first measured state is singular for the flat model
    plan_.status = PlanStatus::kFailed;
    plan_.solve_status = SolveStatus::kSingular;
    plan_.iterations = 0;
    plan_.stationarity.setConstant(std::numeric_limits<double>::quiet_NaN());
    return;
  }
  plan_.nominal = results->trajectory;
  plan_.feedback = results->feedback;
  if (plan_.states.cols() != plan_.nominal.states.cols()) {
    plan_.states.resize(plan_.states.rows(), plan_.nominal.states.cols());
  }
  plan_.status = failed ? PlanStatus::kFailed : StatusOf(results->status);
  plan_.solve_status = results->status;
  plan_.iterations = results->iterations;
  plan_.stationarity = results->stationarity;
  MapStates(plan_);
}

void RecedingHorizonPlanner::MapStates(Plan& plan) {
  if (options_.solver != SolverKind::kFlat) {
    plan.states = plan.nominal.states;
    return;
  }
  for (int k = 0; k < plan.nominal.states.cols(); ++k) {
    scenario_.flat.flat->FromFlatState(plan.nominal.states.col(k), plan.states.col(k));
  }
}

void RecedingHorizonPlanner::Control(double t, const VectorCRef& x, VectorRef u) {
  const int k = StepOf(t) - plan_.start_step;
  FLINQ_THROW_UNLESS(started_ && k >= 0 && k < plan_.nominal.horizon(),
                     "t = " << t << " is outside the current plan");
  ToSolverState(x, state_);
  scratch_ = state_ - plan_.nominal.states.col(k);
  dz_ = plan_.nominal.controls.col(k);
  dz_.noalias() -= plan_.feedback[k] * scratch_;
  if (options_.solver == SolverKind::kFlat) {
    flat_hold_->Input(state_, dz_, u);
  } else {
    u = dz_;
  }
}

}  // namespace flinq::mpc
