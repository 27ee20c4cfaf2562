// SPDX-License-Identifier: BSD-3-Clause
// The receding-horizon planner: time consistency of the closed loop, warm starts from the
// exact prediction, fallback, budget, and no allocation per replan beyond the solver's own.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <vector>

#include "flinq/mpc/closed_loop.hpp"
#include "flinq/scenarios/bundled.hpp"
#include "support/alloc_counter.hpp"

namespace flinq::mpc {
namespace {

const SolverKind kSolvers[] = {SolverKind::kBaseline, SolverKind::kFlat};

IlqOptions Options(const Scenario& scenario, SolverKind kind) {
  return ResolveOptions(scenario, kind, OptionOverrides{});
}

std::vector<std::string> BundledNames() {
  std::vector<std::string> names;
  for (const BundledScenario& b : BundledScenarios()) names.emplace_back(b.name);
  return names;
}

// Feedback Nash strategies are time consistent: re-solving the tail game from the state the
// equilibrium predicts gives the tail of the same strategies, so with no noise the closed loop
// of shrinking-horizon replans follows the open-loop equilibrium. The baseline's closed loop
// runs on the very dynamics it plans with, so only replan error separates the two.
TEST(ShrinkingHorizon, ClosedLoopReproducesTheOpenLoopEquilibriumWithin10cm) {
  for (const std::string& name : BundledNames()) {
    const Scenario scenario = LoadScenario(name);
    PlannerOptions planner;
    planner.solver = SolverKind::kBaseline;
    planner.horizon_mode = HorizonMode::kShrinking;
    const ClosedLoopRun run = RunClosedLoop(scenario, planner, Options(scenario, planner.solver),
                                            ClosedLoopOptions{}, scenario.baseline->initial_state);
    ASSERT_FALSE(run.aborted) << name << ": " << run.abort_reason;
    ASSERT_EQ(run.realized.horizon(), scenario.baseline->horizon) << name;
    EXPECT_EQ(run.replans.front().status, PlanStatus::kConverged) << name;
    EXPECT_LT(run.open_loop_deviation, 0.1) << name;
    // Not vacuous: the open-loop path itself moves by far more than the tolerance.
    const Matrix& open = run.open_loop_states;
    EXPECT_GT((open.col(open.cols() - 1) - open.col(0)).head(2).norm(), 1.0) << name;
  }
}

// From the exact predicted state a replan needs at most 2 iterations, on every bundled game
// with both solvers: the warm start is already an equilibrium of the tail game (the solver
// accepts a stationary warm start without a step).
TEST(ShrinkingHorizon, ReplanFromThePredictedStateConvergesInAtMostTwoIterations) {
  for (const std::string& name : BundledNames()) {
    const Scenario scenario = LoadScenario(name);
    for (SolverKind kind : kSolvers) {
      PlannerOptions planner;
      planner.solver = kind;
      planner.horizon_mode = HorizonMode::kShrinking;
      RecedingHorizonPlanner rh(scenario, planner, Options(scenario, kind));
      const double t0 = scenario.baseline->initial_time, dt = scenario.baseline->dt();
      ASSERT_EQ(rh.Replan(t0, scenario.baseline->initial_state).status, PlanStatus::kConverged);
      for (int s : {1, 3, 10}) {
        const Vector predicted = rh.plan().states.col(s - rh.plan().start_step);
        const Plan& plan = rh.Replan(t0 + s * dt, predicted);
        EXPECT_EQ(plan.status, PlanStatus::kConverged) << name << " " << ToString(kind);
        EXPECT_LE(plan.iterations, 2) << name << " " << ToString(kind) << " at step " << s;
        EXPECT_EQ(plan.nominal.horizon(), scenario.baseline->horizon - s);
      }
    }
  }
}

// A solve that converged with full steps hands the next replan a full first step: the flat
// intersection (η0 = 0.25) then replans from the prediction in at most 2 iterations, where
// η0, 2η0, 4η0 took 3 or 4 (docs/mpc.md, "The warm start").
// A receding planner of the scenario by `kind` (whose η0 is below 1), its first plan made.
std::unique_ptr<RecedingHorizonPlanner> PlannerAfterAConvergedFirstPlan(const Scenario& scenario,
                                                                        SolverKind kind,
                                                                        const IlqOptions& options) {
  PlannerOptions planner;
  planner.solver = kind;
  EXPECT_LT(options.initial_step, 1.0);
  auto rh = std::make_unique<RecedingHorizonPlanner>(scenario, planner, options);
  const GameProblem& game = *scenario.baseline;
  EXPECT_EQ(rh->Replan(game.time(0), game.initial_state).status, PlanStatus::kConverged);
  return rh;
}

TEST(RecedingHorizon, ConvergingWithFullStepsStartsTheNextReplanWithOne) {
  const Scenario scenario = LoadScenario("intersection");
  const auto planner = PlannerAfterAConvergedFirstPlan(scenario, SolverKind::kFlat,
                                                       Options(scenario, SolverKind::kFlat));
  RecedingHorizonPlanner& rh = *planner;
  const GameProblem& game = *scenario.baseline;
  EXPECT_EQ(rh.warm_first_step(), 1.0);
  for (int s = 1; s <= 10; ++s) {
    const Plan& plan = rh.Replan(game.time(s), rh.plan().states.col(1));
    ASSERT_EQ(plan.status, PlanStatus::kConverged) << "step " << s;
    EXPECT_LE(plan.iterations, 2) << "step " << s;
    EXPECT_EQ(rh.warm_first_step(), 1.0) << "step " << s;
  }
}

// Where the solves end with a partial step (here every step is η0: step_growth 1), every
// replan starts at the game's η0.
TEST(RecedingHorizon, OtherwiseTheNextReplanStartsAtEta0) {
  const Scenario scenario = LoadScenario("two_unicycles");
  IlqOptions options = Options(scenario, SolverKind::kBaseline);
  options.step_growth = 1.0;
  const auto planner = PlannerAfterAConvergedFirstPlan(scenario, SolverKind::kBaseline, options);
  RecedingHorizonPlanner& rh = *planner;
  const GameProblem& game = *scenario.baseline;
  for (int s = 1; s <= 10; ++s) {
    EXPECT_EQ(rh.warm_first_step(), rh.warm_options().initial_step) << "step " << s;
    EXPECT_EQ(rh.Replan(game.time(s), rh.plan().states.col(1)).status, PlanStatus::kConverged)
        << "step " << s;
  }
}

// The warm start is the previous plan shifted by the elapsed steps; its extension holds the
// last input and gain and steps the game's own dynamics.
TEST(RecedingHorizon, WarmStartIsThePreviousPlanShiftedAndExtended) {
  const Scenario scenario = LoadScenario("two_unicycles");
  PlannerOptions planner;
  planner.solver = SolverKind::kBaseline;
  RecedingHorizonPlanner rh(scenario, planner, Options(scenario, planner.solver));
  const GameProblem& game = *scenario.baseline;
  rh.Replan(0.0, game.initial_state);
  const Trajectory previous = rh.plan().nominal;
  const std::vector<Matrix> previous_feedback = rh.plan().feedback;
  const int K = game.horizon, e = 3;
  rh.Replan(e * game.dt(), previous.states.col(e));
  const Trajectory& warm = rh.warm_start();
  ASSERT_EQ(warm.horizon(), K);
  for (int k = 0; k + e <= K; ++k) EXPECT_EQ(warm.states.col(k), previous.states.col(k + e));
  for (int k = 0; k + e < K; ++k) {
    EXPECT_EQ(warm.controls.col(k), previous.controls.col(k + e));
    EXPECT_EQ(rh.warm_feedback()[k], previous_feedback[k + e]);
  }
  const auto data = game.dynamics->CreateData();
  Vector next(game.dims().nx());
  for (int k = K - e; k < K; ++k) {
    EXPECT_EQ(warm.controls.col(k), previous.controls.col(K - 1));
    EXPECT_EQ(rh.warm_feedback()[k], previous_feedback[K - 1]);
    game.dynamics->Step(warm.states.col(k), warm.controls.col(k), next, *data);
    EXPECT_LT((warm.states.col(k + 1) - next).lpNorm<Eigen::Infinity>(), 1e-12);
  }
}

// Time-varying terms (intersection's goals count from t = 9.5 s) see absolute time by
// default, and the time since the plan's start with TimeReference::kHorizon.
TEST(RecedingHorizon, TimeVaryingTermsFollowTheChosenTimeReference) {
  const Scenario scenario = LoadScenario("intersection");
  const GameProblem& game = *scenario.baseline;
  for (TimeReference reference : {TimeReference::kAbsolute, TimeReference::kHorizon}) {
    PlannerOptions planner;
    planner.solver = SolverKind::kBaseline;
    planner.time_reference = reference;
    RecedingHorizonPlanner rh(scenario, planner, Options(scenario, planner.solver));
    rh.Replan(0.0, game.initial_state);
    const int s = 30;  // the plan then starts at 3 s; its step 66 is 9.6 s absolute
    rh.Replan(s * game.dt(), rh.plan().states.col(s));
    const GameProblem& receding = *rh.receding_problem();
    const Vector x = rh.plan().states.col(66);
    const Vector u = rh.plan().nominal.controls.col(66);
    const double plan_time = receding.time(66);
    const double absolute =
        reference == TimeReference::kAbsolute ? plan_time + s * game.dt() : plan_time;
    for (int i = 0; i < game.dims().num_players(); ++i) {
      const auto a = receding.costs[i]->CreateData();
      const auto b = game.costs[i]->CreateData();
      EXPECT_EQ(receding.costs[i]->StageCost(plan_time, x, u, *a),
                game.costs[i]->StageCost(absolute, x, u, *b));
    }
    // The goal term makes the distinction real: 9.6 s and 6.6 s cost differently.
    const auto b = game.costs[0]->CreateData();
    EXPECT_NE(game.costs[0]->StageCost(plan_time + s * game.dt(), x, u, *b),
              game.costs[0]->StageCost(plan_time, x, u, *b));
  }
}

// A measured state where the flat model is singular (a car at rest) cannot be solved; the
// plan is then the shifted previous one, and the players keep a finite strategy.
TEST(RecedingHorizon, AFailedReplanFallsBackToTheShiftedPreviousPlan) {
  const Scenario scenario = LoadScenario("intersection");
  PlannerOptions planner;
  planner.solver = SolverKind::kFlat;
  RecedingHorizonPlanner rh(scenario, planner, Options(scenario, planner.solver));
  const double dt = scenario.baseline->dt();
  rh.Replan(0.0, scenario.baseline->initial_state);
  const Matrix previous = rh.plan().nominal.states;
  Vector x = rh.plan().states.col(2);
  x(4) = 0.0;  // car1 (px, py, θ, φ, v, a) at rest: its flat map is singular at v = 0
  const Plan& plan = rh.Replan(2 * dt, x);
  EXPECT_EQ(plan.status, PlanStatus::kFallback);
  EXPECT_EQ(plan.start_step, 2);
  EXPECT_EQ(plan.nominal.states.col(0), previous.col(2));
  EXPECT_EQ(plan.nominal.states.col(10), previous.col(12));
  Vector u(scenario.baseline->dims().nu());
  rh.Control(3 * dt, rh.plan().states.col(1), u);
  EXPECT_TRUE(u.allFinite());
}

// A solve whose every trial step crossed a singular state (`singular`) returns its last
// accepted iterate, which is finite and admissible: a first plan uses it, not_converged,
// instead of aborting the run. The start is run 94 of `flinq mpc intersection --runs 100
// --perturb 0.5 --seed 1`, whose cold flat solve ends so after 22 iterations.
TEST(RecedingHorizon, ASingularFirstSolveIsUsedAsNotConverged) {
  const ScenarioSource source = LoadScenarioSource("intersection");
  const Vector x0 = SampleInitialStates(source, 0.5, 95, 1).back();
  PlannerOptions planner;
  planner.solver = SolverKind::kFlat;
  RecedingHorizonPlanner rh(source.nominal, planner, Options(source.nominal, planner.solver));
  const Plan& plan = rh.Replan(0.0, x0);
  ASSERT_EQ(plan.solve_status, SolveStatus::kSingular);
  EXPECT_EQ(plan.status, PlanStatus::kNotConverged);
  EXPECT_TRUE(plan.states.allFinite());
  Vector u(source.nominal.baseline->dims().nu());
  rh.Control(0.0, x0, u);
  EXPECT_TRUE(u.allFinite());
}

// A flat plan that slows a player to the model's min_speed rides it (its states within ~1e-7
// of the singular speed), and the rollout of its shifted strategies from a measured state a
// few µm off the prediction crosses it: every step from that warm start is singular. Such a
// replan solves cold from the measured state instead of falling back. Runs 25 and 94 of
// `flinq mpc intersection --runs 100 --perturb 0.5 --seed 1` fell back 45 and 84 times so.
// Whether a run meets such a replan depends on round-off along the loop (run 25 no longer
// does after session 11's solver changes), so only over both runs.
TEST(RecedingHorizon, AReplanWhoseWarmStartIsSingularSolvesCold) {
  const ScenarioSource source = LoadScenarioSource("intersection");
  const std::vector<Vector> starts = SampleInitialStates(source, 0.5, 95, 1);
  const PlannerOptions planner;  // flat, no budget
  int cold_starts = 0;
  for (int index : {25, 94}) {
    const ClosedLoopRun run =
        RunClosedLoop(source.nominal, planner, Options(source.nominal, planner.solver),
                      ClosedLoopOptions{}, starts[index], index);
    ASSERT_FALSE(run.aborted) << run.abort_reason;
    for (std::size_t r = 1; r < run.replans.size(); ++r) {
      const ReplanRecord& replan = run.replans[r];
      EXPECT_NE(replan.status, PlanStatus::kFallback)
          << "run " << index << " t = " << replan.time_s;
      cold_starts += replan.cold_start;
    }
    EXPECT_TRUE(run.replans[0].cold_start);
  }
  EXPECT_GE(cold_starts, 1);
}

// corridor_pedestrians' receding plans reach past the game's end, where the goals stop the
// pedestrians (v → 0, singular for a flat unicycle): from t = 4.4 s every plan ends
// `singular` at min_speed, and the next warm start crosses it as above. Each such replan now
// solves cold and executes its unconverged iterate; the last 5 replans used to fall back.
TEST(RecedingHorizon, PlansThatStopAFlatUnicycleAreReplannedCold) {
  const ScenarioSource source = LoadScenarioSource(std::string(FLINQ_SOURCE_DIR) +
                                                   "/scenarios/untuned/corridor_pedestrians.json");
  const PlannerOptions planner;
  const ClosedLoopRun run =
      RunClosedLoop(source.nominal, planner, Options(source.nominal, planner.solver),
                    ClosedLoopOptions{}, source.nominal.baseline->initial_state);
  ASSERT_FALSE(run.aborted) << run.abort_reason;
  int cold_starts = 0;
  for (std::size_t r = 1; r < run.replans.size(); ++r) {
    const ReplanRecord& replan = run.replans[r];
    EXPECT_NE(replan.status, PlanStatus::kFallback) << "t = " << replan.time_s;
    if (replan.cold_start) {
      ++cold_starts;
      EXPECT_EQ(replan.status, PlanStatus::kNotConverged) << "t = " << replan.time_s;
    }
  }
  EXPECT_GE(cold_starts, 5);
}

// A budget far below one iteration ends the replan with the best iterate, saying so, and
// records the missed deadline.
TEST(RecedingHorizon, ABudgetTooShortReturnsTheBestIterate) {
  const Scenario scenario = LoadScenario("overtaking");
  PlannerOptions planner;
  planner.solver = SolverKind::kBaseline;
  planner.budget_s = 1e-7;
  RecedingHorizonPlanner rh(scenario, planner, Options(scenario, planner.solver));
  rh.Replan(0.0, scenario.baseline->initial_state);
  Vector x = rh.plan().states.col(1);
  x(0) += 1.0;  // 1 m off the prediction, so that the replan has work to do
  const Plan& plan = rh.Replan(scenario.baseline->dt(), x);
  EXPECT_EQ(plan.status, PlanStatus::kBestIterate);
  EXPECT_EQ(plan.solve_status, SolveStatus::kTimeLimit);
  EXPECT_FALSE(plan.deadline_met);
  EXPECT_TRUE(plan.nominal.states.allFinite());
  // The message names the piece that had no room: here the first iteration, since the
  // solve's budget (1e-7 s less its margin) ran out in the initial rollout.
  EXPECT_EQ(plan.message, "the time budget max_time_s left no room for iteration 1");
  EXPECT_GT(plan.longest_piece_s, 0.0);  // recording the initial iterate
}

// What a missed deadline needs to be traced: the record of every replan carries the solver's
// message and its longest piece of work, the run the margin its replans kept free.
TEST(ClosedLoop, AReplanRecordSaysWhatTheBudgetLeftNoRoomFor) {
  const Scenario scenario = LoadScenario("two_unicycles");
  PlannerOptions planner;
  planner.solver = SolverKind::kBaseline;
  planner.budget_s = 1e-7;
  ClosedLoopOptions loop;
  loop.duration_s = 3 * scenario.baseline->dt();
  const ClosedLoopRun run = RunClosedLoop(scenario, planner, Options(scenario, planner.solver),
                                          loop, scenario.baseline->initial_state);
  ASSERT_EQ(run.replans.size(), 3u);
  EXPECT_EQ(run.replans[0].message,
            "every player is stationary to the tolerance and the step is small");
  EXPECT_GT(run.replans[0].longest_piece_s, 0.0);
  for (std::size_t r = 1; r < run.replans.size(); ++r) {
    EXPECT_EQ(run.replans[r].solve_status, SolveStatus::kTimeLimit);
    EXPECT_EQ(run.replans[r].message, "the time budget max_time_s left no room for iteration 1");
  }
  EXPECT_DOUBLE_EQ(run.budget_margin_s, 0.5 * planner.budget_s);  // capped at half the budget
}

// A budgeted replan does not certify a saddle to escape it (the certificate is not bounded
// like the solver's pieces: on intersection/baseline it made 61 of 83 missed deadlines in the
// closed-loop study); without a budget the game's saddle_escapes hold.
TEST(RecedingHorizon, OnlyUnbudgetedReplansEscapeSaddles) {
  const Scenario scenario = LoadScenario("overtaking");
  PlannerOptions planner;
  planner.solver = SolverKind::kBaseline;
  const IlqOptions options = Options(scenario, planner.solver);
  ASSERT_GT(options.saddle_escapes, 0);
  EXPECT_EQ(RecedingHorizonPlanner(scenario, planner, options).warm_options().saddle_escapes,
            options.saddle_escapes);
  planner.budget_s = 0.02;
  EXPECT_EQ(RecedingHorizonPlanner(scenario, planner, options).warm_options().saddle_escapes, 0);
}

TEST(RecedingHorizon, InvalidTimesAndOptionsAreRejected) {
  const Scenario scenario = LoadScenario("two_unicycles");
  PlannerOptions planner;
  planner.solver = SolverKind::kBaseline;
  planner.budget_s = 0.0;
  EXPECT_THROW(RecedingHorizonPlanner(scenario, planner, IlqOptions{}), InvalidArgument);
  planner.budget_s = 1.0;
  RecedingHorizonPlanner rh(scenario, planner, Options(scenario, planner.solver));
  const Vector& x0 = scenario.baseline->initial_state;
  rh.Replan(0.0, x0);
  EXPECT_THROW(rh.Replan(0.05 * scenario.baseline->dt(), x0), InvalidArgument);  // off grid
  EXPECT_THROW(rh.Replan(1e6, x0), InvalidArgument);  // past the previous plan
  EXPECT_THROW(rh.Replan(scenario.baseline->dt(), Vector::Zero(2)), InvalidArgument);
  ClosedLoopOptions loop;
  loop.replan_every = scenario.baseline->horizon;
  EXPECT_THROW(loop.Validate(scenario.baseline->horizon), InvalidArgument);
}

// Each replan allocates exactly what a bare IlqSolver allocates for the same warm-started
// solve (its messages and log copies, 5–11 here): the shift, the extension, the coordinate
// maps and the copy into the plan allocate nothing. A mirror solver repeats every solve of
// the planner's, so both have the same history of log lengths.
TEST(RecedingHorizon, AReplanAllocatesNothingBeyondItsSolve) {
  if (!testing::AllocationCountingEnabled()) GTEST_SKIP() << "allocation counting unavailable";
  for (SolverKind kind : kSolvers) {
    const Scenario scenario = LoadScenario("intersection");
    PlannerOptions planner;
    planner.solver = kind;
    RecedingHorizonPlanner rh(scenario, planner, Options(scenario, kind));
    std::unique_ptr<IlqSolver> mirror;
    const GameProblem& game = *scenario.baseline;
    Vector x = game.initial_state, u(game.dims().nu()), state(rh.plan().nominal.states.rows());
    const auto data = game.dynamics->CreateData();
    for (int k = 0; k < 8; ++k) {
      const double first_step = rh.warm_first_step();
      const std::size_t before = testing::AllocationCount();
      rh.Replan(game.time(k), x);
      const std::size_t planner_allocations = testing::AllocationCount() - before;
      if (k == 0) mirror = std::make_unique<IlqSolver>(rh.receding_problem(), rh.warm_options());
      if (k > 0) {
        rh.ToSolverState(x, state);
        mirror->SetFirstStep(first_step);
        const std::size_t mirror_before = testing::AllocationCount();
        const IlqResults& r = mirror->Solve(state, rh.warm_start(), rh.warm_feedback());
        const std::size_t mirror_allocations = testing::AllocationCount() - mirror_before;
        EXPECT_EQ(r.iterations, rh.plan().iterations);
        // The first warm replan too: its solver is built with the planner, not in its budget.
        EXPECT_EQ(planner_allocations, mirror_allocations) << ToString(kind) << " replan " << k;
      }
      rh.Control(game.time(k), x, u);
      Vector next(x.size());
      game.dynamics->Step(x, u, next, *data);
      x = next;
    }
  }
}

// A miss is the machine's when the thread waited for its core (preempted) or when a piece of
// work took more than twice the margin, which is room for a piece twice the cold solve's
// longest (stalled: on this VM the host's steals run the thread's CPU clock). The cold plan
// has its own budget and is not counted.
TEST(ClosedLoop, TheSummarySaysWhichMissesWereTheMachines) {
  MpcStudy study;
  study.runs.resize(1);
  ClosedLoopRun& run = study.runs[0];
  run.budget_margin_s = 1e-3;
  run.realized_costs = Vector::Zero(2);
  const auto replan = [&](bool met, bool cpu_met, double longest_piece_s) {
    ReplanRecord r;
    r.deadline_met = met;
    r.cpu_deadline_met = cpu_met;
    r.longest_piece_s = longest_piece_s;
    run.replans.push_back(r);
  };
  replan(false, false, 5e-3);  // the cold plan
  replan(true, true, 5e-3);
  replan(false, true, 1e-3);     // preempted
  replan(false, false, 2.5e-3);  // stalled
  replan(false, false, 1.5e-3);  // within twice the margin: the planner's
  const MpcSummary s = Summarize(study);
  EXPECT_EQ(s.replans, 4);
  EXPECT_EQ(s.deadline_misses, 3);
  EXPECT_EQ(s.preempted_misses, 1);
  EXPECT_EQ(s.held_up_misses, 1);
}

TEST(ClosedLoop, SeededNoiseIsReproducibleAndChangesTheRun) {
  const Scenario scenario = LoadScenario("two_unicycles");
  PlannerOptions planner;
  planner.solver = SolverKind::kBaseline;
  ClosedLoopOptions loop;
  loop.replan_every = 5;
  loop.disturbance_sigma = 0.2;
  loop.seed = 7;
  const IlqOptions options = Options(scenario, planner.solver);
  const Vector& x0 = scenario.baseline->initial_state;
  const ClosedLoopRun a = RunClosedLoop(scenario, planner, options, loop, x0);
  const ClosedLoopRun b = RunClosedLoop(scenario, planner, options, loop, x0);
  loop.disturbance_sigma = 0.0;
  const ClosedLoopRun quiet = RunClosedLoop(scenario, planner, options, loop, x0);
  EXPECT_EQ(a.realized.states, b.realized.states);
  EXPECT_GT((a.realized.states - quiet.realized.states).cwiseAbs().maxCoeff(), 1e-3);
  EXPECT_EQ(static_cast<int>(a.replans.size()), (scenario.baseline->horizon + 4) / 5);
}

// The true dynamics hold u over a step where the flat model holds z: the mean of the
// linearizing input at the step's start and predicted end keeps the closed loop of a single
// flat plan within 2 cm of it on intersection (the start's input alone: 0.164 m).
TEST(ClosedLoop, TheFlatInputHoldFollowsTheFlatPlan) {
  const Scenario scenario = LoadScenario("intersection");
  PlannerOptions planner;
  planner.horizon_mode = HorizonMode::kShrinking;
  ClosedLoopOptions loop;
  loop.replan_every = scenario.baseline->horizon - 1;
  const ClosedLoopRun run = RunClosedLoop(scenario, planner, Options(scenario, planner.solver),
                                          loop, scenario.baseline->initial_state);
  ASSERT_FALSE(run.aborted) << run.abort_reason;
  EXPECT_LT(run.open_loop_deviation, 0.02);
}

// Run 45 of `flinq mpc roundabout --solver flat --runs 100 --perturb 0.5 --seed 1` starts car2
// slow; holding the start's linearizing input over its first step took its steering past
// −π/2 and the run diverged. With the mean input it ends.
TEST(ClosedLoop, AFlatRunStartedSlowDoesNotDiverge) {
  const ScenarioSource source = LoadScenarioSource("roundabout");
  const Vector x0 = SampleInitialStates(source, 0.5, 46, 1).back();
  const PlannerOptions planner;
  const ClosedLoopRun run = RunClosedLoop(
      source.nominal, planner, Options(source.nominal, planner.solver), ClosedLoopOptions{}, x0);
  EXPECT_FALSE(run.aborted) << run.abort_reason;
}

// two_unicycles is a two-lane road whose goal is to be past the other's start (docs/mpc.md):
// runs 14 and 57 of `flinq mpc two_unicycles --runs 100 --perturb 0.5 --seed 1` start with
// the lateral gap nearly closed and met head-on when both lanes were on p_y = 0; and a goal
// held at a point stopped the flat unicycles, where the flat model is singular, so that the
// flat replans fell back.
TEST(ClosedLoop, TwoUnicyclesKeepTheirLanesAndNeverStop) {
  const ScenarioSource source = LoadScenarioSource("two_unicycles");
  const std::vector<Vector> starts = SampleInitialStates(source, 0.5, 58, 1);
  for (SolverKind kind : kSolvers) {
    PlannerOptions planner;
    planner.solver = kind;
    for (int index : {14, 57}) {
      const ClosedLoopRun run =
          RunClosedLoop(source.nominal, planner, Options(source.nominal, kind), ClosedLoopOptions{},
                        starts[index], index);
      ASSERT_FALSE(run.aborted) << run.abort_reason;
      EXPECT_GT(run.minimum_distance, 1.0) << ToString(kind) << " run " << index;
      for (const ReplanRecord& replan : run.replans) {
        EXPECT_NE(replan.status, PlanStatus::kFallback)
            << ToString(kind) << " run " << index << " at t = " << replan.time_s;
      }
    }
  }
}

}  // namespace
}  // namespace flinq::mpc
