// SPDX-License-Identifier: BSD-3-Clause
// Algorithm 1 end to end: flat games are built and validated, the flat solver's result is a
// true trajectory of the nonlinear model, it agrees with the baseline on the same game as
// dt shrinks, and the line search never accepts a singular trial.
#include "flinq/flat/flat_game.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "flinq/core/check.hpp"
#include "flinq/costs/basic_terms.hpp"
#include "flinq/costs/geometric_terms.hpp"
#include "flinq/costs/player_cost.hpp"
#include "flinq/flat/flat_car_6d.hpp"
#include "flinq/flat/flat_models.hpp"
#include "flinq/models/joint_dynamics.hpp"
#include "flinq/models/linear_dynamics.hpp"
#include "flinq/models/unicycle_4d.hpp"
#include "flinq/scenarios/two_unicycles.hpp"
#include "support/expect_invalid.hpp"
namespace flinq {
namespace {

using testing::ThrownMessage;

TEST(FlatGame, RejectsSingularInitialStatesAndNonFlatModels) {
  auto problem = MakeTwoUnicycles();
  auto standing = std::make_shared<GameProblem>(*problem);
  standing->initial_state(7) = 0.0;  // player 1 at rest: λ and M⁻¹ are undefined
  const std::string singular = ThrownMessage([&] { MakeTransformedFlatGame(*standing, false); });
  EXPECT_NE(singular.find("singular"), std::string::npos) << singular;
  EXPECT_NE(singular.find("player 1"), std::string::npos) << singular;

  auto linear = std::make_shared<LinearDynamics>(
      LinearDynamics::Continuous(Matrix::Zero(2, 2), Matrix::Identity(2, 2)));
  auto not_flat = std::make_shared<GameProblem>();
  not_flat->dynamics = std::make_shared<JointDynamics>(
      std::vector<std::shared_ptr<const ControlAffineDynamics>>{linear}, Discretization{});
  not_flat->costs = {std::make_shared<PlayerCost>(not_flat->dynamics->dims())};
  not_flat->initial_state = Vector::Ones(2);
  not_flat->horizon = 10;
  const std::string message = ThrownMessage([&] { MakeTransformedFlatGame(*not_flat, false); });
  EXPECT_NE(message.find("player 0"), std::string::npos) << message;
  EXPECT_NE(message.find("Linear"), std::string::npos) << message;
}

/// A unicycle that declares `counterpart` as its feedback linearization.
class DeclaringUnicycle final : public ControlAffineDynamics {
 public:
  explicit DeclaringUnicycle(FlatCounterpart counterpart)
      : ControlAffineDynamics(4, 2), counterpart_(std::move(counterpart)) {}
  std::string name() const override { return "DeclaringUnicycle"; }
  std::vector<std::string> state_names() const override { return unicycle_.state_names(); }
  std::vector<std::string> input_names() const override { return unicycle_.input_names(); }
  std::optional<FlatCounterpart> flat_counterpart() const override { return counterpart_; }
  void Drift(const VectorCRef& x, VectorRef f) const override { unicycle_.Drift(x, f); }
  void InputMatrix(const VectorCRef& x, MatrixRef g) const override { unicycle_.InputMatrix(x, g); }
  void Evaluate(const VectorCRef& x, const VectorCRef& u, VectorRef xdot) const override {
    unicycle_.Evaluate(x, u, xdot);
  }
  void Linearize(const VectorCRef& x, const VectorCRef& u, MatrixRef fx,
                 MatrixRef fu) const override {
    unicycle_.Linearize(x, u, fx, fu);
  }

 private:
  Unicycle4D unicycle_;
  FlatCounterpart counterpart_;
};

TEST(MakeFlatModel, BuildsTheCounterpartTheModelDeclares) {
  const auto car = std::dynamic_pointer_cast<const FlatCar6D>(MakeFlatModel(Car6D(2.5), 0));
  ASSERT_NE(car, nullptr);
  EXPECT_EQ(car->inter_axle_length(), 2.5);
  EXPECT_EQ(MakeFlatModel(Unicycle4D(), 0)->name(), "FlatUnicycle4D");
  // Any model may name a flat model; the flat layer does not ask what type it is.
  EXPECT_EQ(MakeFlatModel(DeclaringUnicycle({"FlatUnicycle4D", {}}), 0)->name(), "FlatUnicycle4D");
  EXPECT_EQ(MakeFlatModel(DeclaringUnicycle({"FlatCar6D", {{"inter_axle_length", 3.0}}}), 0)
                ->dynamics()
                .name(),
            "Car6D");

  const std::string none = ThrownMessage([] {
    MakeFlatModel(LinearDynamics::Continuous(Matrix::Identity(2, 2), Matrix::Identity(2, 2)), 3);
  });
  EXPECT_NE(none.find("player 3: model Linear has no feedback linearization"), std::string::npos)
      << none;
  const std::string unknown = ThrownMessage([] {
    MakeFlatModel(DeclaringUnicycle({"FlatBoat", {}}), 1);
  });
  EXPECT_NE(unknown.find("player 1: model DeclaringUnicycle names the flat model FlatBoat, which "
                         "flinq does not have"),
            std::string::npos)
      << unknown;
  const std::string missing = ThrownMessage([] {
    MakeFlatModel(DeclaringUnicycle({"FlatCar6D", {}}), 2);
  });
  EXPECT_NE(missing.find("player 2: FlatCar6D needs the parameter inter_axle_length"),
            std::string::npos)
      << missing;
}

/// Max over players and steps of the distance between two position trajectories.
double PositionGap(const Matrix& a, const Matrix& b, const GameDims& dims) {
  double gap = 0.0;
  for (int i = 0; i < dims.num_players(); ++i) {
    const int o = dims.state_offset(i);
    for (int k = 0; k < a.cols(); ++k) {
      gap = std::max(gap, std::hypot(a(o, k) - b(o, k), a(o + 1, k) - b(o + 1, k)));
    }
  }
  return gap;
}

// Fixed points to 1e-6 in the trajectory: the paper's fixed-η iteration contracts to them.
IlqOptions TightOptions() {
  IlqOptions options = IlqOptions::Paper();
  options.initial_step = 0.5;
  options.convergence_tolerance = 1e-6;
  options.max_iterations = 1000;
  return options;
}

TEST(FlatIlqSolver, ResultIsATrajectoryOfTheNonlinearModel) {
  const auto problem = MakeTwoUnicycles();
  FlatIlqSolver solver(MakeTransformedFlatGame(*problem, false), TightOptions());
  const FlatResults& r = solver.Solve();
  ASSERT_EQ(r.flat.status, SolveStatus::kConverged) << r.flat.message;

  // Within a step z is held, so u = u(x(t), z_k) varies; integrating the nonlinear model that
  // way from x_k must land on x_{k+1} = λ(ξ_{k+1}).
  const FlatJointDynamics& flat = *solver.game().flat;
  const GameDims& d = flat.dims();
  const double dt = problem->dt();
  for (int k = 0; k < problem->horizon; k += 7) {
    for (int i = 0; i < 2; ++i) {
      const FlatModel& model = flat.player(i);
      Vector x = r.nonlinear.states.col(k).segment(d.state_offset(i), 4);
      const Vector z = r.flat.trajectory.controls.col(k).segment(d.input_offset(i), 2);
      Vector u(2), xdot(4);
      const int substeps = 2000;
      for (int s = 0; s < substeps; ++s) {  // midpoint rule, plenty accurate here
        model.LinearizingControl(x, z, u);
        model.dynamics().Evaluate(x, u, xdot);
        Vector mid = x + 0.5 * dt / substeps * xdot;
        model.LinearizingControl(mid, z, u);
        model.dynamics().Evaluate(mid, u, xdot);
        x += dt / substeps * xdot;
      }
      const Vector expected = r.nonlinear.states.col(k + 1).segment(d.state_offset(i), 4);
      EXPECT_LT((x - expected).head(2).cwiseAbs().maxCoeff(), 1e-6) << "k " << k << " i " << i;
    }
  }
  // The recovered inputs are those of the nonlinear model at the step's start.
  Vector z(4);
  flat.FlatInputs(r.nonlinear.states.col(3), r.nonlinear.controls.col(3), z);
  EXPECT_LT((z - r.flat.trajectory.controls.col(3)).cwiseAbs().maxCoeff(), 1e-9);
}

/// Position gap between the baseline's and the flat solver's equilibria of the two-unicycle
/// game at time step dt (horizon 5 s).
double BaselineFlatGap(double dt, double safety_distance) {
  TwoUnicyclesConfig config;
  config.dt = dt;
  config.horizon = static_cast<int>(std::lround(5.0 / dt));
  config.safety_distance = safety_distance;
  const auto problem = MakeTwoUnicycles(config);
  IlqSolver baseline(problem, TightOptions());
  const IlqResults& b = baseline.Solve();
  EXPECT_EQ(b.status, SolveStatus::kConverged) << "dt " << dt << ": " << b.message;
  FlatIlqSolver flat(MakeTransformedFlatGame(*problem, false), TightOptions());
  const FlatResults& f = flat.Solve();
  EXPECT_EQ(f.flat.status, SolveStatus::kConverged) << "dt " << dt << ": " << f.flat.message;
  return PositionGap(b.trajectory.states, f.nonlinear.states, problem->dims());
}

TEST(FlatIlqSolver, AgreesWithTheBaselineAsDtShrinks) {
  // Without interaction each player solves its own optimal-control problem, and the two
  // discrete games differ only in what a step holds constant (u for the baseline, z for the
  // flat solver): an O(dt) difference, so halving dt about halves the gap.
  std::vector<double> gaps;
  for (double dt : {0.1, 0.05, 0.025}) gaps.push_back(BaselineFlatGap(dt, /*d0=*/0.01));
  EXPECT_LT(gaps[0], 0.05);
  EXPECT_LT(gaps[1], 0.65 * gaps[0]);
  EXPECT_LT(gaps[2], 0.65 * gaps[1]);
}

// λ gives headings in [−π, π]; the result's headings continue from x0's instead, so that they
// match the baseline's (which integrates θ) on a game whose unicycles start heading 2π + 0.3
// and π (the second one's heading crosses ±π as it steers).
TEST(FlatIlqSolver, ResultHeadingsAreContinuousFromTheStart) {
  auto problem = std::make_shared<GameProblem>(*MakeTwoUnicycles());
  const GameDims& d = problem->dims();
  const int theta = 2;  // Unicycle4D: px, py, θ, v
  problem->initial_state(d.state_offset(0) + theta) += 2.0 * kPi;
  IlqSolver baseline(problem, TightOptions());
  const IlqResults& b = baseline.Solve();
  ASSERT_EQ(b.status, SolveStatus::kConverged) << b.message;
  FlatIlqSolver flat(MakeTransformedFlatGame(*problem, false), TightOptions());
  const FlatResults& f = flat.Solve();
  ASSERT_EQ(f.flat.status, SolveStatus::kConverged) << f.flat.message;
  for (int i = 0; i < 2; ++i) {
    const int h = d.state_offset(i) + theta;
    EXPECT_NEAR(f.nonlinear.states(h, 0), problem->initial_state(h), 1e-12) << "player " << i;
    const double gap =
        (f.nonlinear.states.row(h) - b.trajectory.states.row(h)).cwiseAbs().maxCoeff();
    EXPECT_LT(gap, 0.05) << "player " << i;
  }
}

TEST(FlatIlqSolver, AgreesWithTheBaselineOnAnInteractiveGame) {
  // With the proximity cost active the equilibria also depend on each player's feedback gain
  // P_j, which the baseline takes from an LQ model without the dynamics' curvature while the
  // flat solver's transformed costs carry it: the fixed points differ by a small amount that
  // does not vanish with dt (measured: 1.3, 0.85, 0.75 mm). Both must still be the same
  // equilibrium to within 1 cm while the players pass 1.5 m apart.
  for (double dt : {0.1, 0.05, 0.025}) EXPECT_LT(BaselineFlatGap(dt, 2.0), 0.01) << "dt " << dt;
}

TEST(FlatIlqSolver, LineSearchNeverAcceptsASingularTrial) {
  // Player 0 is asked to stop: the flat speed cost drives it toward the singularity v = 0.
  auto problem = std::make_shared<GameProblem>(*MakeTwoUnicycles());
  auto brake = std::make_shared<PlayerCost>(problem->dims());
  brake->AddStateTerm(std::make_shared<QuadraticCost>("stop", 50.0, std::vector<int>{3}, 0.0));
  brake->AddControlTerm(0, std::make_shared<QuadraticCost>("u", 0.1, std::vector<int>{0, 1}));
  problem->costs[0] = brake;
  IlqOptions options;
  options.initial_step = 1.0;
  options.trust_region = 1e3;
  FlatIlqSolver solver(MakeTransformedFlatGame(*problem, false), options);
  const FlatJointDynamics& flat = *solver.game().flat;
  int iterates = 0;
  solver.solver().SetIterationCallback([&](const IterationRecord&, const Trajectory& current) {
    for (int k = 0; k < current.states.cols(); ++k) {
      EXPECT_TRUE(flat.IsAdmissible(current.states.col(k))) << "k " << k;
    }
    ++iterates;
  });
  const FlatResults& r = solver.Solve();
  EXPECT_GT(iterates, 1);
  EXPECT_NE(r.flat.status, SolveStatus::kNumericalFailure) << r.flat.message;
  EXPECT_TRUE(r.flat.trajectory.states.allFinite());
  EXPECT_TRUE(r.nonlinear.states.allFinite());
}

TEST(FlatIlqSolver, TrustRegionCanBeMeasuredInTheNonlinearState) {
  IlqOptions options = TightOptions();
  options.trust_region = 0.3;
  options.trust_region_in_nonlinear_state = true;
  FlatIlqSolver solver(MakeTransformedFlatGame(*MakeTwoUnicycles(), false), options);
  const FlatJointDynamics& flat = *solver.game().flat;
  Matrix previous;
  int backtracks = 0;
  solver.solver().SetIterationCallback([&](const IterationRecord& record, const Trajectory& t) {
    Matrix x(t.states.rows(), t.states.cols());
    for (int k = 0; k < t.states.cols(); ++k) flat.FromFlatState(t.states.col(k), x.col(k));
    if (record.iteration > 0) {
      for (int k = 0; k < x.cols(); ++k) {
        for (int d = 0; d < x.rows(); ++d) {
          double gap = x(d, k) - previous(d, k);
          if (d == 2 || d == 6) gap = std::remainder(gap, 2.0 * kPi);  // the headings
          EXPECT_LT(std::abs(gap), 0.3) << "iteration " << record.iteration;
        }
      }
    }
    backtracks += record.backtracks;
    previous = x;
  });
  const FlatResults& r = solver.Solve();
  EXPECT_EQ(r.flat.status, SolveStatus::kConverged) << r.flat.message;
  EXPECT_GT(backtracks, 0);
}

// The flat game's trust region distance is λ(a) − λ(b), its headings (entries 2 and 6 of two
// unicycles) modulo 2π: headings 2π − 0.1 apart are 0.1 apart.
TEST(FlatStateDistance, MeasuresInXWithHeadingsModulo2Pi) {
  const FlatGame game = MakeTransformedFlatGame(*MakeTwoUnicycles(), false);
  ASSERT_NE(game.problem->state_distance, nullptr);
  const StateDistance& distance = *game.problem->state_distance;
  auto data = distance.CreateData();
  Vector xa(8), xb(8);
  xa << 1.0, 2.0, kPi - 0.05, 3.0, -1.0, 0.5, 0.3, 2.0;
  xb << 0.5, 2.5, -kPi + 0.05, 2.0, -1.5, 0.0, 0.1, 1.0;
  Vector a(8), b(8), difference(8);
  game.flat->ToFlatState(xa, a);
  game.flat->ToFlatState(xb, b);
  distance.Difference(a, b, difference, *data);
  Vector expected = xa - xb;
  expected(2) = -0.1;
  EXPECT_TRUE(difference.isApprox(expected, 1e-12)) << difference.transpose();
  EXPECT_NEAR(difference(6), 0.2, 1e-12);   // an unwrapped heading gap stays as it is
  EXPECT_GT((difference - (a - b)).norm(), 0.5);  // not ξ's difference
  distance.Difference(b, a, difference, *data);
  EXPECT_NEAR(difference(2), 0.1, 1e-12);
}

TEST(FlatIlqSolver, SolvesCostsWrittenDirectlyOnXiAndZ) {
  // The paper's §VI-C design: route progress on positions, a speed bound on ‖(v_x, v_y)‖ and
  // quadratic penalties on z, all plain terms of the cost library applied to (ξ, z).
  auto flat = std::make_shared<FlatJointDynamics>(
      std::vector<std::shared_ptr<const FlatModel>>{std::make_shared<FlatCar6D>(),
                                                    std::make_shared<FlatCar6D>()},
      0.1);
  const GameDims& d = flat->dims();
  const std::shared_ptr<const Polyline2> lanes[2] = {
      std::make_shared<Polyline2>(std::vector<Point2>{{0.0, -100.0}, {0.0, 400.0}}),
      std::make_shared<Polyline2>(std::vector<Point2>{{3.5, -100.0}, {3.5, 400.0}})};
  std::vector<std::shared_ptr<const PlayerCostModel>> costs;
  for (int i = 0; i < 2; ++i) {
    const int o = d.state_offset(i);
    auto cost = std::make_shared<PlayerCost>(d);
    // Each route starts at y = −100, so the start's arc length is 100 + y0.
    cost->AddStateTerm(std::make_shared<RouteProgressCost>(
        "progress", 10.0, lanes[i], PositionDims{o, o + 1}, 8.0 + 2 * i, 100.0 - 10.0 * i));
    cost->AddStateTerm(
        std::make_shared<LaneCenterCost>("lane", 5.0, lanes[i], PositionDims{o, o + 1}));
    cost->AddStateTerm(std::make_shared<SemiquadraticNormCost>("min_speed", 100.0, o + 2, o + 3,
                                                               1.0, Side::kBelow));
    const int other = d.state_offset(1 - i);
    cost->AddStateTerm(std::make_shared<ProximityCost>("proximity", 100.0, PositionDims{o, o + 1},
                                                       PositionDims{other, other + 1}, 5.0));
    cost->AddControlTerm(i, std::make_shared<QuadraticCost>("z", 5.0, std::vector<int>{0, 1}));
    costs.push_back(cost);
  }
  Vector x0(12);
  x0 << 0.0, 0.0, kPi / 2, 0.0, 8.0, 0.0, 3.5, -10.0, kPi / 2, 0.0, 10.0, 0.0;
  FlatIlqSolver solver(MakeFlatGame(flat, costs, x0, 100), IlqOptions{});
  const FlatResults& r = solver.Solve();
  ASSERT_EQ(r.flat.status, SolveStatus::kConverged) << r.flat.message;
  // Player 1 starts behind in the next lane and targets a faster pace: it overtakes.
  const Matrix& x = r.nonlinear.states;
  EXPECT_GT(x(7, 100), x(1, 100));
  for (int k = 0; k <= 100; ++k) {
    EXPECT_GT(std::hypot(x(0, k) - x(6, k), x(1, k) - x(7, k)), 3.0) << "k " << k;
  }
}

}  // namespace
}  // namespace flinq
