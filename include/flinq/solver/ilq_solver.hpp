// SPDX-License-Identifier: BSD-3-Clause
// Iterative LQ games: the baseline of Fridovich-Keil et al. (ICRA 2020, arXiv 1909.04694).
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "flinq/lq/lq_game_solver.hpp"
#include "flinq/solver/game_problem.hpp"
#include "flinq/solver/ilq_options.hpp"
#include "flinq/solver/ilq_results.hpp"
#include "flinq/solver/stationarity.hpp"

namespace flinq {

struct CertificateResults;

/// Preallocated buffers of one solve; sized once per problem.
struct IlqWorkspace {
  explicit IlqWorkspace(const GameProblem& problem, int max_log);

  GameData problem_data;  // the problem's scratch (rollout, costs, LQ game)
  LqGame lq_game;
  FeedbackStrategy strategy;
  FeedbackStrategy check_strategy;  // the second-order test's LQ solve, kept apart from P
  Trajectory current, trial;    // double buffer of the line search
  Trajectory best;              // the iterate a time-limited solve returns
  std::vector<Matrix> best_feedback;
  Vector x0;                    // the initial state of the current solve
  // A trust region in the problem's distance: its scratch (null without one) and a ⊖ b.
  std::unique_ptr<StateDistanceData> distance_data;
  Vector state_difference;
  Matrix cost_history;          // N × (max_log): J_i after each iteration
  Matrix stationarity_history;  // N × (max_log): σ_i of each iterate
  Matrix gradient_history;      // N × (max_log): ‖∇_{u_i} J_i‖₂ of each iterate
  Vector best_measure;          // running minimum of max_i σ_i, for the stall test
  Vector trial_costs, trial_gradients, trial_stationarity;  // a trial's J_i, ‖g_i‖, σ_i
  Matrix own_input_diagonal;    // nu × K: diag R_ii of the LQ game, restored after a damped solve
  double damping{0.0};          // the current relative damping d of a singular step
  double overlong_damping{0.0};  // the relative damping d of overlong steps
  int overlong_trials{0};        // trials of the last line search that left the trust region
  int stall_level{0};           // stalls met by raising the persistent damping a rung
  int stall_origin{0};          // the iterate the current stall window starts from
  bool last_step_damped{false};  // the LQ step to the current iterate was damped
  bool convexify_stalled{false};  // a stall under convexify_steps ended its convexification
  bool after_saddle{false};       // this run restarted from a saddle: its steps are convexified
  bool polishing{false};  // converged damped once: steps are undamped, a stall ends the solve
};

/// Solves a GameProblem by iterating: build the LQ game at the current iterate (linearize the
/// dynamics, quadraticize every player's cost), measure how far each player is from
/// stationarity, stop if converged, else solve the LQ game and take the step
/// u_k = û_k − P_k (x_k − x̂_k) − η α_k with η the first of η_start, η_start/2, … whose rollout
/// stays in the trust region max_k ‖x_k − x̂_k‖∞ < ε on the chosen dims (and is admissible).
/// The same machinery runs the feedback-linearized solver, whose dynamics are linear.
class IlqSolver {
 public:
  /// Validates problem and options (throws InvalidArgument).
  IlqSolver(std::shared_ptr<const GameProblem> problem, IlqOptions options);

  /// Starts from zero inputs at x0 (the problem's initial_state when omitted). One solver
  /// serves any number of initial states; after the first solve none allocates. Every solve,
  /// cold or warm, poses the game from its x0: the costs that depend on the start are started
  /// there (GameProblem::Start). A caller whose game has another reference start (a replan
  /// of a game that began elsewhere) says so in its costs, as mpc::RecedingHorizonPlanner does.
  const IlqResults& Solve();
  const IlqResults& Solve(const VectorCRef& x0);
  /// Starts at x0 from the rollout of u_k = û_k − P_k (x_k − x̂_k) about a given trajectory
  /// (a warm start); `feedback` may be empty (open loop). Throws InvalidArgument on wrong
  /// shapes or a non-finite x0.
  const IlqResults& Solve(const Trajectory& initial, const std::vector<Matrix>& feedback = {});
  const IlqResults& Solve(const VectorCRef& x0, const Trajectory& initial,
                          const std::vector<Matrix>& feedback = {});

  /// Called after the initial rollout and after each iteration with that iteration's record
  /// and trajectory; it must not allocate if the caller wants an allocation-free loop.
  using IterationCallback = std::function<void(const IterationRecord&, const Trajectory&)>;
  void SetIterationCallback(IterationCallback callback) { callback_ = std::move(callback); }

  /// Seconds on a clock that never goes back, from any origin. The solver reads its budget,
  /// its log's times and its phase times from it.
  using Clock = std::function<double()>;
  /// Replaces std::chrono::steady_clock (an empty clock restores it): a test's clock makes the
  /// budget's checks deterministic. It must not allocate if the caller wants an
  /// allocation-free loop.
  void SetClock(Clock clock);

  const GameProblem& problem() const { return *problem_; }
  const IlqOptions& options() const { return options_; }
  /// The step size η ∈ (0, 1] the first line search of the following solves starts at (until
  /// set: initial_step, η0). Later steps follow step_growth from there; η0 stays the floor
  /// after a backtrack.
  void SetFirstStep(double step);
  /// Replaces the budget max_time_s of the following solves (positive; infinity: none).
  void SetMaxTime(double max_time_s);

 private:
  /// Why an iteration ended the solve, if it did.
  struct Outcome {
    bool done{false};
    SolveStatus status{SolveStatus::kMaxIterations};
    std::string message;
    static Outcome Stop(SolveStatus status, std::string message) {
      return {true, status, std::move(message)};
    }
  };
  struct Step {
    double step_size{0.0};
    int backtracks{0};
    bool lq_game_built{false};  ///< the workspace's LQ game is the accepted trial's
    /// ... with the gradients only (GameProblem::QuadraticizeGradients) until CompleteLqGame.
    bool gradients_only{false};
    Outcome outcome;            ///< done when no trial was accepted
  };

  /// The longest piece of each kind of work of the current solve so far (s): the budget's
  /// checks start no piece that, as long as the longest of its kind, would end past max_time_s.
  struct LongestWork {
    double evaluation_s{0.0};  ///< the LQ game and σ_i at an iterate (the LQ game if not built)
    double lq_solve_s{0.0};    ///< one LQ solve (a rung of the damping ladder)
    double trial_s{0.0};       ///< one line-search trial (its rollout and, if tested, its σ_i)
    double record_s{0.0};      ///< recording an accepted iterate: its costs and the callback
  };

  double Now() const { return clock_(); }
  /// Whether work started at `now` and lasting `duration_s` would end past the budget.
  bool WouldOverrun(double now, double duration_s) const { return now + duration_s > deadline_s_; }
  /// The iteration, timed from `start` (Now()), when the solve began (before its initial rollout).
  void Run(double start);
  /// Run, then, while it stops at a saddle (or its first run stalls) or a restart fails and
  /// saddle_escapes allow, again from the next unilateral deviation the certificate found at
  /// the last saddle (or the stall's best iterate); a stall no restart resolves is returned.
  void RunEscapingSaddles(double start);
  /// The players whose deviation at a saddle gains more than `threshold` of their cost, in the
  /// order the restarts try them: `flagged` (the second-order test's, −1 for none) first.
  static std::vector<int> SaddleDeviators(const CertificateResults& certificate, int flagged,
                                          double threshold);
  /// Whether the returned iterate, stopped short of kConverged, is stationary to the tolerance
  /// and `certificate` certifies it: then it is an equilibrium to both tolerances, and the
  /// solve says so (kConverged, the stop's reason kept in the message).
  bool AcceptIfCertified(const CertificateResults& certificate);
  /// The current iterate: the saddle's inputs with the deviator's from `deviation`, open loop.
  void RestartFrom(const Matrix& saddle_controls, const Matrix& deviation, int deviator);
  void SetInitialState(const VectorCRef& x0);
  /// Rolls out u = û − P(x − x̂) − η α about `reference` into `out`; false if not finite.
  bool Rollout(const Trajectory& reference, double step, Trajectory& out);
  /// Every J_i of the trajectory, timed as the costs phase.
  void ComputeCosts(const Trajectory& trajectory, VectorRef costs);
  /// Linearizes and quadraticizes at the trajectory; with `gradients_only`, only what the
  /// stationarity measure reads of the costs (a line search's trial).
  void BuildLqGame(const Trajectory& trajectory, PhaseTimes& times, bool gradients_only = false);
  /// The Hessians of the game BuildLqGame built with `gradients_only` at the trajectory.
  void CompleteLqGame(const Trajectory& trajectory, PhaseTimes& times);
  /// σ_i and ‖∇_{u_i} J_i‖ of iterate p from the LQ game just built at it, or copied from
  /// the line search's evaluation of the accepted trial.
  void EvaluateStationarity(int p, bool evaluated_in_line_search);
  /// A stall at iterate p raises the persistent damping a rung of DampingLadder and restarts
  /// the stall window, unless stall_damping stalls were already met so; false then.
  bool DampStall(int p);
  /// The persistent damping of every LQ step: the stall_level'th rung, 0 while polishing.
  double StallDamping() const;
  /// After a damped convergence at iterate p: no more persistent damping, a new stall window.
  void StartPolishing(int p);
  /// Lowers the damping of singular steps tenfold, to 0 below its smallest value.
  void RelaxDamping();
  /// Updates the damping of overlong steps (OverlongStepDamping) at iterate p > 0 from the
  /// step to it, under damp_overlong_steps.
  void AdaptOverlongDamping(int p);
  /// Solves the LQ game built at iterate p, damped; a singular, non-finite or nonconvex
  /// solve may be retried with more damping (RetryDamped). kTimeLimit if the budget has no room for
  /// another solve.
  Outcome SolveLqGame(int p);
  /// Whether nonconvex LQ steps are retried damped now: under convexify_steps, not polishing.
  bool Convexifying() const;
  /// convexify_steps, or a restart from a saddle: near it the players' LQ problems are
  /// nonconvex and their plain steps return there (docs/algorithm.md, "Escaping a saddle").
  bool ConvexifiesSteps() const { return options_.convexify_steps || workspace_.after_saddle; }
  /// Whether the LQ step just solved at `damping` is retried one rung higher: a singular or
  /// non-finite one under adaptive_damping, a nonconvex one while Convexifying().
  bool RetryDamped(LqSolveStatus status, double damping) const;
  LqSolveStatus SolveDamped(double damping);
  /// Backtracks from `initial_step` until a trial is finite, admissible and in the trust
  /// region, and (stationarity_backtracks > 0) lowers max_i σ_i below the current's.
  /// kTimeLimit if the budget has no room for another trial.
  Step LineSearch(int p, double initial_step);
  /// max_i σ_i of the trial, from the LQ game built at it (BuildLqGame).
  double TrialStationarity(bool gradients_only);
  /// The convergence and stall tests of iterate p against the step that produced it.
  Outcome Test(int p) const;
  /// Under kStationarity, a converged outcome is kept only if every player's own input
  /// Hessian is positive definite in the LQ game at the iterate (else kSaddlePoint).
  Outcome SecondOrderTest(Outcome converged);
  bool WithinTrustRegion(const Trajectory& trial, const Trajectory& reference);

  std::shared_ptr<const GameProblem> problem_;
  IlqOptions options_;
  double first_step_;
  IlqWorkspace workspace_;
  LqGameSolver lq_solver_;
  StationarityEvaluator stationarity_;
  IlqResults results_;
  IterationCallback callback_;
  Clock clock_;
  double deadline_s_{0.0};  ///< the current solve's start plus max_time_s, on clock_
  LongestWork longest_;
};

}  // namespace flinq
