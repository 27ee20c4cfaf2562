// SPDX-License-Identifier: BSD-3-Clause
// Costs on (x, u) transformed into (ξ, z): exact gradients and Hessians by finite differences,
// including coupled terms whose derivatives reach another player's ξ; the Gauss–Newton Hessian
// against Jᵀ ∇²ℓ J with J by finite differences; the block-sparse fast path against a dense
// chain rule through the maps' analytic derivatives, to 1e-9; the drop option; and costs that
// share one point's maps (GameProblem::CreateData) against private ones, bit for bit.
#include "flinq/flat/transformed_cost.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "flinq/core/check.hpp"
#include "flinq/costs/basic_terms.hpp"
#include "flinq/costs/geometric_terms.hpp"
#include "flinq/costs/player_cost.hpp"
#include "flinq/flat/flat_car_6d.hpp"
#include "flinq/flat/flat_unicycle_4d.hpp"
#include "flinq/solver/game_problem.hpp"
#include "support/alloc_counter.hpp"
#include "support/finite_difference.hpp"
#include "support/random.hpp"

namespace flinq {
namespace {

using testing::CentralDifferences;
using testing::EntryBlocks;
using testing::MatchesPerBlock;
using testing::NumericalGradient;
using testing::NumericalJacobian;
using testing::RelativeError;
using testing::UniformMatrix;
using testing::UniformVector;

struct Fixture {
  std::shared_ptr<FlatJointDynamics> flat;
  std::shared_ptr<PlayerCost> cost;  // player 0's cost in x, reading players 0, 1 and 2
};

/// Two cars and a pedestrian; player 0's cost uses every kind of x-space term.
Fixture MakeFixture() {
  Fixture f;
  f.flat = std::make_shared<FlatJointDynamics>(
      std::vector<std::shared_ptr<const FlatModel>>{std::make_shared<FlatCar6D>(4.0),
                                                    std::make_shared<FlatCar6D>(3.0),
                                                    std::make_shared<FlatUnicycle4D>()},
      0.1);
  const GameDims& d = f.flat->dims();
  auto lane = std::make_shared<Polyline2>(
      std::vector<Point2>{{-10.0, -20.0}, {0.0, 0.0}, {5.0, 12.0}, {40.0, 12.0}});
  f.cost = std::make_shared<PlayerCost>(d);
  f.cost->AddStateTerm(std::make_shared<LaneCenterCost>("lane", 2.0, lane, PositionDims{0, 1}));
  f.cost->AddStateTerm(std::make_shared<LaneBoundaryCost>("right", 5.0, lane, PositionDims{0, 1},
                                                          0.5, Side::kAbove));
  f.cost->AddStateTerm(
      std::make_shared<QuadraticCost>("speed", 3.0, std::vector<int>{4}, std::vector<double>{8}));
  f.cost->AddStateTerm(std::make_shared<QuadraticCost>("heading", 1.5, std::vector<int>{2}, 0.3));
  f.cost->AddStateTerm(std::make_shared<QuadraticCost>("steer", 2.5, std::vector<int>{3}, 0.0));
  f.cost->AddStateTerm(std::make_shared<SemiquadraticCost>("max_a", 4.0, 5, 0.5, Side::kAbove));
  // Proximity to both other players (always active here): derivatives reach their ξ too.
  f.cost->AddStateTerm(std::make_shared<ProximityCost>("near_car", 7.0, PositionDims{0, 1},
                                                       PositionDims{6, 7}, 100.0));
  f.cost->AddStateTerm(std::make_shared<ProximityCost>("near_ped", 3.0, PositionDims{0, 1},
                                                       PositionDims{12, 13}, 100.0));
  f.cost->AddStateTerm(
      std::make_shared<QuadraticCost>("ped_heading", 0.7, std::vector<int>{14}, 1.0));
  f.cost->AddControlTerm(0, std::make_shared<QuadraticCost>("omega", 5.0, std::vector<int>{0}));
  f.cost->AddControlTerm(0, std::make_shared<QuadraticCost>("jerk", 1.0, std::vector<int>{1}, 0.2));
  f.cost->AddControlTerm(2, std::make_shared<QuadraticCost>("ped_u", 0.5, std::vector<int>{0, 1}));
  return f;
}

/// A random flat state with speeds in [2, 10] and moderate accelerations.
Vector RandomFlatState(std::mt19937& rng, const FlatJointDynamics& flat) {
  const GameDims& d = flat.dims();
  Vector xi(d.nx());
  std::uniform_real_distribution<double> angle(-kPi, kPi), speed(2.0, 10.0), pos(-15.0, 15.0);
  for (int i = 0; i < d.num_players(); ++i) {
    const int o = d.state_offset(i);
    const double th = angle(rng), v = speed(rng);
    xi.segment(o, d.state_dim(i)) = UniformVector(rng, d.state_dim(i), -1.5, 1.5);
    xi(o) = pos(rng);
    xi(o + 1) = pos(rng);
    xi(o + 2) = v * std::cos(th);
    xi(o + 3) = v * std::sin(th);
  }
  return xi;
}

/// Full gradient [∂ℓ̃/∂ξ; ∂ℓ̃/∂z] from QuadraticizeStage.
Vector AnalyticGradient(const TransformedCost& cost, const Vector& xi, const Vector& z,
                        CostData& data) {
  const GameDims& d = cost.dims();
  StageQuadratic q(d);
  cost.QuadraticizeStage(0.3, xi, z, q, data);
  Vector g(d.nx() + d.nu());
  g.head(d.nx()) = q.l;
  for (int j = 0; j < d.num_players(); ++j) {
    g.segment(d.nx() + d.input_offset(j), d.input_dim(j)) = q.r[j];
  }
  return g;
}

/// The stage quadratic as one symmetric matrix over (ξ, z) (or (x, u)): [Q Hᵀ; H R].
Matrix Assemble(const GameDims& d, const StageQuadratic& q) {
  Matrix K = Matrix::Zero(d.nx() + d.nu(), d.nx() + d.nu());
  K.topLeftCorner(d.nx(), d.nx()) = q.Q;
  for (int j = 0; j < d.num_players(); ++j) {
    const int row = d.nx() + d.input_offset(j), k = d.input_dim(j);
    K.block(row, 0, k, d.nx()) = q.H[j];
    K.block(0, row, d.nx(), k) = q.H[j].transpose();
    K.block(row, row, k, k) = q.R[j];
  }
  return K;
}

TEST(TransformedCost, ExactGradientAndHessianMatchFiniteDifferences) {
  const Fixture f = MakeFixture();
  const TransformedCost cost(f.cost, f.flat, /*drop_control_state_terms=*/false,
                             TransformCurvature::kExact);
  auto data = cost.CreateData();
  const GameDims& d = cost.dims();
  std::mt19937 rng(17);
  for (int sample = 0; sample < 20; ++sample) {
    const Vector xi = RandomFlatState(rng, *f.flat);
    const Vector z = UniformVector(rng, d.nu(), -2.0, 2.0);
    const int nw = d.nx() + d.nu();
    Vector w(nw);
    w << xi, z;
    auto value = [&](const Vector& v) {
      return cost.StageCost(0.3, v.head(d.nx()), v.tail(d.nu()), *data);
    };
    auto gradient = [&](const Vector& v) {
      return AnalyticGradient(cost, v.head(d.nx()), v.tail(d.nu()), *data);
    };
    // Every entry against its own differencing error: the players' blocks differ in scale.
    EXPECT_TRUE(MatchesPerBlock(gradient(w), CentralDifferences(value, w), EntryBlocks(nw), {1}))
        << "sample " << sample;

    // Hessian blocks: Q̃ = ∂l̃/∂ξ, H̃_j = ∂r̃_j/∂ξ, R̃_j = ∂r̃_j/∂z_j, as [Q̃ H̃ᵀ; H̃ R̃]. The
    // z_j–z_l blocks of other players are zero in both.
    StageQuadratic q(d);
    cost.QuadraticizeStage(0.3, xi, z, q, *data);
    EXPECT_TRUE(MatchesPerBlock(Assemble(d, q), CentralDifferences(gradient, w), EntryBlocks(nw),
                                EntryBlocks(nw)))
        << "sample " << sample;
    // The coupling really reaches the other players' blocks.
    EXPECT_GT(q.l.segment(6, 2).norm(), 0.0);
    EXPECT_GT(q.Q.block(0, 12, 2, 2).norm(), 0.0);
  }
}

TEST(TransformedCost, GaussNewtonHessianIsTheMapsJacobianAroundTheXSpaceHessian) {
  const Fixture f = MakeFixture();
  const TransformedCost cost(f.cost, f.flat, false, TransformCurvature::kGaussNewton);
  const TransformedCost exact(f.cost, f.flat, false, TransformCurvature::kExact);
  auto data = cost.CreateData(), exact_data = exact.CreateData(), inner = f.cost->CreateData();
  const GameDims& d = cost.dims();
  const int nw = d.nx() + d.nu();
  std::mt19937 rng(19);
  double largest_exact_gap = 0.0;
  for (int sample = 0; sample < 20; ++sample) {
    const Vector xi = RandomFlatState(rng, *f.flat);
    const Vector z = UniformVector(rng, d.nu(), -2.0, 2.0);
    Vector w(nw);
    w << xi, z;
    // The gradient stays exact.
    auto value = [&](const Vector& v) {
      return cost.StageCost(0.3, v.head(d.nx()), v.tail(d.nu()), *data);
    };
    EXPECT_LT(RelativeError(AnalyticGradient(cost, xi, z, *data), NumericalGradient(value, w)),
              1e-6)
        << "sample " << sample;

    // J = ∂(x, u)/∂(ξ, z) by finite differences, ∇²ℓ from the x-space cost at (x, u).
    auto map = [&](const Vector& v) {
      Vector xu(nw);
      f.flat->FromFlatState(v.head(d.nx()), xu.head(d.nx()));
      f.flat->LinearizingControls(v.head(d.nx()), v.tail(d.nu()), xu.tail(d.nu()));
      return xu;
    };
    const Matrix J = NumericalJacobian(map, w);
    const Vector xu = map(w);
    StageQuadratic qx(d), q(d), qe(d);
    f.cost->QuadraticizeStage(0.3, xu.head(d.nx()), xu.tail(d.nu()), qx, *inner);
    const Matrix expected = J.transpose() * Assemble(d, qx) * J;
    cost.QuadraticizeStage(0.3, xi, z, q, *data);
    EXPECT_LT(RelativeError(Assemble(d, q), expected), 1e-5) << "sample " << sample;
    exact.QuadraticizeStage(0.3, xi, z, qe, *exact_data);
    largest_exact_gap = std::max(largest_exact_gap, RelativeError(Assemble(d, qe), Assemble(d, q)));
  }
  // The dropped second-order map terms are not negligible (else this test could not fail).
  EXPECT_GT(largest_exact_gap, 1e-2);
}

TEST(TransformedCost, GaussNewtonKeepsAConvexCostConvex) {
  // Speed below nominal and a turning car: (∇ℓ)·∇²λ and r·∇²u make the exact Hessian
  // indefinite, the Gauss–Newton one is positive semidefinite as ∇²ℓ is.
  auto flat = std::make_shared<FlatJointDynamics>(
      std::vector<std::shared_ptr<const FlatModel>>{std::make_shared<FlatCar6D>(4.0)}, 0.1);
  const GameDims& d = flat->dims();
  auto x_cost = std::make_shared<PlayerCost>(d);
  x_cost->AddStateTerm(
      std::make_shared<QuadraticCost>("speed", 10.0, std::vector<int>{4}, std::vector<double>{8}));
  x_cost->AddControlTerm(0, std::make_shared<QuadraticCost>("omega", 50.0, std::vector<int>{0}));
  x_cost->AddControlTerm(0, std::make_shared<QuadraticCost>("jerk", 50.0, std::vector<int>{1}));
  const TransformedCost gauss_newton(x_cost, flat, false, TransformCurvature::kGaussNewton);
  const TransformedCost exact(x_cost, flat, false, TransformCurvature::kExact);
  auto dg = gauss_newton.CreateData(), de = exact.CreateData();
  Vector x(6), u(2), xi(6), z(2);
  x << 0.0, 0.0, 0.7, 0.2, 3.0, -0.5;  // 3 m/s, steering, braking
  u << 0.3, 1.0;
  flat->player(0).ToFlatState(x, xi);
  flat->player(0).FlatInput(x, u, z);
  StageQuadratic qg(d), qe(d);
  gauss_newton.QuadraticizeStage(0.0, xi, z, qg, *dg);
  exact.QuadraticizeStage(0.0, xi, z, qe, *de);
  const auto smallest = [&](const StageQuadratic& q) {
    return Eigen::SelfAdjointEigenSolver<Matrix>(Assemble(d, q)).eigenvalues().minCoeff();
  };
  EXPECT_LT(smallest(qe), -1.0);
  EXPECT_GT(smallest(qg), -1e-9 * Assemble(d, qg).norm());
}

TEST(TransformedCost, TerminalDerivativesMatchFiniteDifferences) {
  const Fixture f = MakeFixture();
  const TransformedCost cost(f.cost, f.flat, false, TransformCurvature::kExact);
  auto data = cost.CreateData();
  const GameDims& d = cost.dims();
  std::mt19937 rng(23);
  for (int sample = 0; sample < 10; ++sample) {
    const Vector xi = RandomFlatState(rng, *f.flat);
    auto gradient = [&](const Vector& v) {
      Matrix Q(d.nx(), d.nx());
      Vector l(d.nx());
      cost.QuadraticizeTerminal(1.0, v, Q, l, *data);
      return l;
    };
    Matrix Q(d.nx(), d.nx());
    Vector l(d.nx());
    cost.QuadraticizeTerminal(1.0, xi, Q, l, *data);
    auto value = [&](const Vector& v) { return cost.TerminalCost(1.0, v, *data); };
    EXPECT_TRUE(MatchesPerBlock(l, CentralDifferences(value, xi), EntryBlocks(d.nx()), {1}));
    EXPECT_TRUE(MatchesPerBlock(Q, CentralDifferences(gradient, xi), EntryBlocks(d.nx()),
                                EntryBlocks(d.nx())));
    // Gauss–Newton: the same gradient, Jᵀ Q_x J with J = ∂λ/∂ξ by finite differences.
    const TransformedCost gauss_newton(f.cost, f.flat, false, TransformCurvature::kGaussNewton);
    auto gn_data = gauss_newton.CreateData();
    Matrix Q_gn(d.nx(), d.nx());
    Vector l_gn(d.nx());
    gauss_newton.QuadraticizeTerminal(1.0, xi, Q_gn, l_gn, *gn_data);
    EXPECT_LT(RelativeError(l_gn, l), 1e-12);
    auto lambda = [&](const Vector& v) {
      Vector x(d.nx());
      f.flat->FromFlatState(v, x);
      return x;
    };
    const Matrix J = NumericalJacobian(lambda, xi);
    Matrix Q_x(d.nx(), d.nx());
    Vector l_x(d.nx());
    auto inner = f.cost->CreateData();
    f.cost->QuadraticizeTerminal(1.0, lambda(xi), Q_x, l_x, *inner);
    EXPECT_LT(RelativeError(Q_gn, J.transpose() * Q_x * J), 1e-5);
  }
}

TEST(TransformedCost, DropOptionKeepsOnlyTheDecouplingMatrixOnControls) {
  const Fixture f = MakeFixture();
  const TransformedCost exact(f.cost, f.flat, false), dropped(f.cost, f.flat, true);
  auto de = exact.CreateData(), dd = dropped.CreateData();
  const GameDims& d = exact.dims();
  std::mt19937 rng(29);
  const Vector xi = RandomFlatState(rng, *f.flat);
  const Vector z = UniformVector(rng, d.nu(), -2.0, 2.0);
  EXPECT_EQ(exact.StageCost(0.0, xi, z, *de), dropped.StageCost(0.0, xi, z, *dd));

  StageQuadratic qe(d), qd(d);
  exact.QuadraticizeStage(0.0, xi, z, qe, *de);
  dropped.QuadraticizeStage(0.0, xi, z, qd, *dd);
  // In z the two agree: R̃ = M⁻ᵀRM⁻¹ and r̃ = M⁻ᵀr whichever way.
  for (int j = 0; j < d.num_players(); ++j) {
    EXPECT_LT(RelativeError(qd.R[j], qe.R[j]), 1e-12);
    EXPECT_LT(RelativeError(qd.r[j], qe.r[j]), 1e-12);
  }
  // Dropped: no ξ–z cross term, and the state terms alone in Q̃ and l̃.
  for (int j = 0; j < d.num_players(); ++j) EXPECT_TRUE(qd.H[j].isZero(0.0));
  EXPECT_GT((qe.l - qd.l).norm(), 1e-6);  // the exact version adds Gᵀr
  auto x_only = std::make_shared<PlayerCost>(d);
  for (const auto& entry : f.cost->state_terms()) x_only->AddStateTerm(entry.term);
  const TransformedCost states(x_only, f.flat, false);
  auto ds = states.CreateData();
  StageQuadratic qs(d);
  states.QuadraticizeStage(0.0, xi, z, qs, *ds);
  EXPECT_LT(RelativeError(qd.Q, qs.Q), 1e-12);
  EXPECT_LT(RelativeError(qd.l, qs.l), 1e-12);
}

/// ½ wᵀKw + gᵀw in w = (x, u) with a dense symmetric K: every block of Q, H and R nonzero, so
/// every player's maps reach the transformed derivatives (the fixture's are sparse).
class DenseQuadraticCost final : public PlayerCostModel {
 public:
  DenseQuadraticCost(GameDims dims, std::mt19937& rng) : dims_(std::move(dims)) {
    const int nw = dims_.nx() + dims_.nu();
    const Matrix A = UniformMatrix(rng, nw, nw, -1.0, 1.0);
    K_ = A + A.transpose();
    g_ = UniformVector(rng, nw, -1.0, 1.0);
  }
  const GameDims& dims() const override { return dims_; }
  bool ReadsInput(int) const override { return true; }
  double StageCost(double, const VectorCRef& x, const VectorCRef& u, CostData&) const override {
    Vector w(x.size() + u.size());
    w << x, u;
    return 0.5 * w.dot(K_ * w) + g_.dot(w);
  }
  double TerminalCost(double, const VectorCRef& x, CostData&) const override {
    const int n = dims_.nx();
    return 0.5 * x.dot(K_.topLeftCorner(n, n) * x) + g_.head(n).dot(x);
  }
  void QuadraticizeStage(double, const VectorCRef& x, const VectorCRef& u, StageQuadratic& out,
                         CostData&) const override {
    Vector w(x.size() + u.size());
    w << x, u;
    const Vector grad = K_ * w + g_;
    const int n = dims_.nx();
    out.Q = K_.topLeftCorner(n, n);
    out.l = grad.head(n);
    for (int j = 0; j < dims_.num_players(); ++j) {
      const int row = n + dims_.input_offset(j), k = dims_.input_dim(j);
      out.R[j] = K_.block(row, row, k, k);
      out.r[j] = grad.segment(row, k);
      out.H[j] = K_.block(row, 0, k, n);
    }
  }
  void QuadraticizeTerminal(double, const VectorCRef& x, MatrixRef Q, VectorRef l,
                            CostData&) const override {
    const int n = dims_.nx();
    Q = K_.topLeftCorner(n, n);
    l = K_.topLeftCorner(n, n) * x + g_.head(n);
  }

 private:
  GameDims dims_;
  Matrix K_;
  Vector g_;
};

/// The transformed gradient and Hessian over (ξ, z), by the chain rule in dense matrices:
/// J = ∂(x, u)/∂(ξ, z) from every player's analytic map derivatives, then Jᵀ∇²ℓJ plus, for
/// kExact, the maps' curvature weighted by ∇ℓ. `drop` ignores u's dependence on ξ. Terminal
/// (no inputs) when z is empty.
struct DenseTransform {
  Vector gradient;
  Matrix hessian;
};
DenseTransform DenseChainRule(const PlayerCostModel& x_cost, const FlatJointDynamics& flat,
                              const Vector& xi, const Vector& z, bool drop, bool exact) {
  const GameDims& d = flat.dims();
  const bool terminal = z.size() == 0;
  const int nx = d.nx(), nw = nx + (terminal ? 0 : d.nu());
  const Vector zz = terminal ? Vector::Zero(d.nu()) : z;
  Matrix J = Matrix::Zero(nw, nw);
  Vector x(nx), u(d.nu());
  std::vector<FlatMapDerivatives> maps;
  for (int j = 0; j < d.num_players(); ++j) {
    const int o = d.state_offset(j), n = d.state_dim(j), c = d.input_offset(j), k = d.input_dim(j);
    maps.push_back(flat.player(j).CreateMapDerivatives());
    flat.player(j).MapDerivatives(xi.segment(o, n), zz.segment(c, k), maps[j]);
    x.segment(o, n) = maps[j].x;
    u.segment(c, k) = maps[j].u;
    J.block(o, o, n, n) = maps[j].dx_dxi;
    if (terminal) continue;
    if (!drop) J.block(nx + c, o, k, n) = maps[j].du_dxi;
    J.block(nx + c, nx + c, k, k) = maps[j].du_dz;
  }
  StageQuadratic q(d);
  auto data = x_cost.CreateData();
  Vector g(nw);
  if (terminal) {
    x_cost.QuadraticizeTerminal(0.3, x, q.Q, q.l, *data);
  } else {
    x_cost.QuadraticizeStage(0.3, x, u, q, *data);
  }
  g.head(nx) = q.l;
  for (int j = 0; !terminal && j < d.num_players(); ++j) {
    g.segment(nx + d.input_offset(j), d.input_dim(j)) = q.r[j];
  }
  const Matrix K = terminal ? q.Q : Assemble(d, q);
  DenseTransform out{J.transpose() * g, J.transpose() * K * J};
  for (int j = 0; exact && j < d.num_players(); ++j) {
    const int o = d.state_offset(j), n = d.state_dim(j), c = d.input_offset(j), k = d.input_dim(j);
    for (int p = 0; p < n; ++p) out.hessian.block(o, o, n, n) += g(o + p) * maps[j].d2x_dxi2[p];
    for (int r = 0; !terminal && !drop && r < k; ++r) {
      const double weight = g(nx + c + r);
      out.hessian.block(o, o, n, n) += weight * maps[j].d2u_dxi2[r];
      out.hessian.block(nx + c, o, k, n) += weight * maps[j].d2u_dzdxi[r];
      out.hessian.block(o, nx + c, n, k) += weight * maps[j].d2u_dzdxi[r].transpose();
    }
  }
  return out;
}

/// Largest entry error relative to the largest entry of the reference.
double ScaledError(const Matrix& a, const Matrix& reference) {
  return (a - reference).cwiseAbs().maxCoeff() / reference.cwiseAbs().maxCoeff();
}

TEST(TransformedCost, FastPathMatchesTheDenseChainRule) {
  const Fixture f = MakeFixture();
  const GameDims& d = f.flat->dims();
  std::mt19937 rng(31);
  const std::vector<std::shared_ptr<const PlayerCostModel>> x_costs = {
      f.cost, std::make_shared<DenseQuadraticCost>(d, rng)};
  for (const auto& x_cost : x_costs) {
    for (const bool drop : {false, true}) {
      for (const auto curvature : {TransformCurvature::kGaussNewton, TransformCurvature::kExact}) {
        const bool exact = curvature == TransformCurvature::kExact;
        const TransformedCost cost(x_cost, f.flat, drop, curvature);
        auto data = cost.CreateData();
        for (int sample = 0; sample < 10; ++sample) {
          const Vector xi = RandomFlatState(rng, *f.flat);
          const Vector z = UniformVector(rng, d.nu(), -2.0, 2.0);
          const DenseTransform stage = DenseChainRule(*x_cost, *f.flat, xi, z, drop, exact);
          StageQuadratic q(d);
          cost.QuadraticizeStage(0.3, xi, z, q, *data);
          Vector gradient(d.nx() + d.nu());
          gradient.head(d.nx()) = q.l;
          for (int j = 0; j < d.num_players(); ++j) {
            gradient.segment(d.nx() + d.input_offset(j), d.input_dim(j)) = q.r[j];
          }
          const std::string where = "drop " + std::to_string(drop) + " exact " +
                                    std::to_string(exact) + " sample " + std::to_string(sample);
          EXPECT_LT(ScaledError(gradient, stage.gradient), 1e-9) << where;
          EXPECT_LT(ScaledError(Assemble(d, q), stage.hessian), 1e-9) << where;

          const DenseTransform terminal =
              DenseChainRule(*x_cost, *f.flat, xi, Vector(), drop, exact);
          Matrix Q(d.nx(), d.nx());
          Vector l(d.nx());
          cost.QuadraticizeTerminal(0.3, xi, Q, l, *data);
          EXPECT_LT(ScaledError(l, terminal.gradient), 1e-9) << where;
          EXPECT_LT(ScaledError(Q, terminal.hessian), 1e-9) << where;
        }
      }
    }
  }
}

/// Bit for bit the same stage quadratic.
void ExpectIdentical(const StageQuadratic& a, const StageQuadratic& b, const std::string& where) {
  EXPECT_TRUE(a.Q == b.Q && a.l == b.l) << where;
  for (std::size_t j = 0; j < a.R.size(); ++j) {
    EXPECT_TRUE(a.R[j] == b.R[j] && a.r[j] == b.r[j] && a.H[j] == b.H[j]) << where << " input " << j;
  }
}

TEST(TransformedCost, CostsSharingTheMapsOfAPointGiveTheirOwnQuadratics) {
  // A game's costs share map evaluations through GameProblem::CreateData; every cost must
  // still see the maps of the point it is called at: here points that differ in ξ or in z
  // only, a point visited again, terminal calls (z = 0) in between, a cost that maps only
  // some players (f.cost: its own, the pedestrian's) after one that maps all (the dense
  // cost), and one whose curvature differs (not shared).
  const Fixture f = MakeFixture();
  const GameDims& d = f.flat->dims();
  std::mt19937 rng(41);
  GameProblem problem;
  problem.dynamics = f.flat;
  problem.costs = {
      std::make_shared<TransformedCost>(std::make_shared<DenseQuadraticCost>(d, rng), f.flat, true),
      std::make_shared<TransformedCost>(f.cost, f.flat, false),
      std::make_shared<TransformedCost>(f.cost, f.flat, false, TransformCurvature::kExact)};
  problem.initial_state = RandomFlatState(rng, *f.flat);
  problem.horizon = 1;
  GameData shared = problem.CreateData();
  const Vector xi1 = RandomFlatState(rng, *f.flat), xi2 = RandomFlatState(rng, *f.flat);
  const Vector z1 = UniformVector(rng, d.nu(), -2.0, 2.0), z2 = UniformVector(rng, d.nu(), -2.0, 2.0);
  const std::vector<std::pair<const Vector*, const Vector*>> points = {
      {&xi1, &z1}, {&xi1, &z2}, {&xi2, &z2}, {&xi1, &z1}};
  StageQuadratic q(d), reference(d);
  Matrix Q(d.nx(), d.nx()), Q_reference(d.nx(), d.nx());
  Vector l(d.nx()), l_reference(d.nx());
  for (std::size_t p = 0; p < points.size(); ++p) {
    for (int i = 0; i < d.num_players(); ++i) {
      const PlayerCostModel& cost = *problem.costs[i];
      const std::string where = "point " + std::to_string(p) + " cost " + std::to_string(i);
      auto own = cost.CreateData();
      cost.QuadraticizeStage(0.3, *points[p].first, *points[p].second, q, *shared.costs[i]);
      cost.QuadraticizeStage(0.3, *points[p].first, *points[p].second, reference, *own);
      ExpectIdentical(q, reference, where);
      if (i == 1) {
        cost.QuadraticizeTerminal(0.3, *points[p].first, Q, l, *shared.costs[i]);
        cost.QuadraticizeTerminal(0.3, *points[p].first, Q_reference, l_reference, *own);
        EXPECT_TRUE(Q == Q_reference && l == l_reference) << where << " terminal";
      }
    }
  }
}

TEST(TransformedCost, QuadraticizingAllocatesNothing) {
  if (!testing::AllocationCountingEnabled()) GTEST_SKIP() << "allocation counting unavailable";
  const Fixture f = MakeFixture();  // a car's and a unicycle's fixed-size kernels, one not mapped
  const GameDims& d = f.flat->dims();
  std::mt19937 rng(37);
  const Vector xi = RandomFlatState(rng, *f.flat);
  const Vector z = UniformVector(rng, d.nu(), -2.0, 2.0);
  StageQuadratic q(d);
  Matrix Q(d.nx(), d.nx());
  Vector l(d.nx());
  for (const bool drop : {false, true}) {
    for (const auto curvature : {TransformCurvature::kGaussNewton, TransformCurvature::kExact}) {
      const TransformedCost cost(f.cost, f.flat, drop, curvature);
      auto data = cost.CreateData();
      const std::size_t before = testing::AllocationCount();
      cost.QuadraticizeStage(0.3, xi, z, q, *data);
      cost.QuadraticizeTerminal(0.3, xi, Q, l, *data);
      EXPECT_EQ(testing::AllocationCount(), before) << "drop " << drop;
    }
  }
}

TEST(TransformedCost, RejectsMismatchedDims) {
  const Fixture f = MakeFixture();
  auto other = std::make_shared<PlayerCost>(GameDims({4}, {2}));
  EXPECT_THROW(TransformedCost(other, f.flat, false), InvalidArgument);
  EXPECT_THROW(TransformedCost(nullptr, f.flat, false), InvalidArgument);
}

}  // namespace
}  // namespace flinq
