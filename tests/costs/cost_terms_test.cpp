// SPDX-License-Identifier: BSD-3-Clause
// Every cost term against central finite differences, at random points and next to its kinks,
// and its declared reads (CostTerm::Reads) against the entries its derivatives leave untouched.
// Over 600 lines on purpose: one file holds every term kind, so that a new kind is checked the
// same way as its neighbours.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <memory>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "flinq/core/check.hpp"
#include "flinq/costs/basic_terms.hpp"
#include "flinq/costs/geometric_terms.hpp"
#include "support/expect_invalid.hpp"
#include "support/finite_difference.hpp"
#include "support/random.hpp"

namespace flinq {
namespace {

using testing::ExpectInvalid;

using testing::CentralDifferences;
using testing::EntryBlocks;
using testing::MatchesPerBlock;
using testing::RelativeError;
using testing::UniformVector;

constexpr int kDim = 8;                 // size of the vector the terms read from
constexpr double kKinkRadius = 1e-3;    // random points this close to a kink are not compared
constexpr double kNearKink = 2e-3;      // explicit points just beyond the skip radius
constexpr double kVeryNearKink = 1e-4;  // still several FD steps away from the kink
constexpr unsigned kSeed = 20240611;
const double kNan = std::numeric_limits<double>::quiet_NaN();

struct Derivatives {
  Vector grad;
  Matrix hess;
};

Derivatives DerivativesOf(const CostTerm& term, double t, const Vector& v) {
  Derivatives d{Vector::Zero(v.size()), Matrix::Zero(v.size(), v.size())};
  term.AddDerivatives(t, v, d.grad, d.hess);
  return d;
}

// The gradient-only path (the line search's trials) adds AddDerivatives's gradient, bit for
// bit, onto what the gradient held.
void ExpectGradientOnlyMatches(const CostTerm& term, double t, const Vector& v) {
  const Vector base = Vector::LinSpaced(v.size(), -0.7, 1.3);
  Vector full = base, only = base;
  Matrix hess = Matrix::Zero(v.size(), v.size());
  term.AddDerivatives(t, v, full, hess);
  term.AddGradient(t, v, only);
  EXPECT_TRUE(only == full) << "AddGradient " << only.transpose() << "\nAddDerivatives "
                            << full.transpose();
}

bool Contains(const std::vector<int>& dims, int d) {
  for (int x : dims)
    if (x == d) return true;
  return false;
}

// Gradient vs FD of Evaluate, Hessian vs FD of the gradient, symmetry, and untouched entries,
// which must be those the term declares it does not read (CostTerm::Reads).
void ExpectDerivativesMatch(const CostTerm& term, double t, const Vector& v,
                            const std::vector<int>& reads) {
  std::ostringstream where;
  where << term.name() << " at t = " << t << ", v = [" << v.transpose() << "]";
  SCOPED_TRACE(where.str());
  const Derivatives d = DerivativesOf(term, t, v);
  ExpectGradientOnlyMatches(term, t, v);
  const int n = static_cast<int>(v.size());
  const auto fd_grad = CentralDifferences([&](const Vector& x) { return term.Evaluate(t, x); }, v);
  const auto fd_hess = CentralDifferences(
      [&](const Vector& x) { return Vector(DerivativesOf(term, t, x).grad); }, v);
  EXPECT_TRUE(MatchesPerBlock(d.grad, fd_grad, EntryBlocks(n), {1})) << "grad";
  EXPECT_TRUE(MatchesPerBlock(d.hess, fd_hess, EntryBlocks(n), EntryBlocks(n))) << "hess";
  EXPECT_LT(RelativeError(d.hess, d.hess.transpose()), 1e-14);
  for (int i = 0; i < v.size(); ++i) {
    EXPECT_EQ(term.Reads(i), Contains(reads, i)) << "declared read of entry " << i;
    if (!Contains(reads, i)) {
      EXPECT_EQ(d.grad(i), 0.0) << "grad entry " << i;
    }
    for (int j = 0; j < v.size(); ++j) {
      if (!Contains(reads, i) || !Contains(reads, j)) {
        EXPECT_EQ(d.hess(i, j), 0.0) << "hess entry " << i << ", " << j;
      }
    }
  }
}

void ExpectInactive(const CostTerm& term, double t, const Vector& v) {
  EXPECT_EQ(term.Evaluate(t, v), 0.0);
  ExpectGradientOnlyMatches(term, t, v);
  const Derivatives d = DerivativesOf(term, t, v);
  EXPECT_TRUE(d.grad.isZero(0.0)) << d.grad.transpose();
  EXPECT_TRUE(d.hess.isZero(0.0)) << d.hess;
}

struct RandomStats {
  int compared{0};
  int active{0};
};

// Compares derivatives at `samples` seeded random points away from kinks; counts how many
// were compared and how many had a positive value, and shows each compared point to `visit`.
RandomStats CheckRandomPoints(const CostTerm& term, double t, const std::vector<int>& reads,
                              const std::function<Vector(std::mt19937&)>& sample,
                              const std::function<bool(const Vector&)>& near_kink, int samples = 60,
                              const std::function<void(const Vector&)>& visit = nullptr) {
  std::mt19937 rng(kSeed);
  RandomStats stats;
  for (int i = 0; i < samples; ++i) {
    const Vector v = sample(rng);
    if (near_kink(v)) continue;
    ExpectDerivativesMatch(term, t, v, reads);
    if (visit) visit(v);
    ++stats.compared;
    if (term.Evaluate(t, v) > 0.0) ++stats.active;
  }
  EXPECT_GE(stats.compared, 20) << term.name();
  return stats;
}

Vector Uniform(std::mt19937& rng) { return UniformVector(rng, kDim, -3.0, 3.0); }

bool Never(const Vector&) { return false; }

Vector WithPlanar(Vector v, int a, int b, double va, double vb) {
  v(a) = va;
  v(b) = vb;
  return v;
}

// ----------------------------------------------------------------------------- basic terms

TEST(QuadraticCost, MatchesFiniteDifferences) {
  const QuadraticCost term("track", 1.7, {1, 4, 6}, {0.5, -1.0, 2.0});
  EXPECT_EQ(term.required_dim(), 7);
  const RandomStats stats = CheckRandomPoints(term, 0.0, {1, 4, 6}, Uniform, Never);
  EXPECT_EQ(stats.compared, 60);
}

TEST(QuadraticCost, ValueAndSharedNominal) {
  const QuadraticCost term("goal", 2.0, {0, 2}, 1.0);
  Vector v = Vector::Zero(3);
  v << 3.0, 100.0, -1.0;
  EXPECT_DOUBLE_EQ(term.Evaluate(0.0, v), 0.5 * 2.0 * (4.0 + 4.0));
  EXPECT_DOUBLE_EQ(QuadraticCost("zero", 1.0, {1}).Evaluate(0.0, v), 0.5 * 100.0 * 100.0);
}

TEST(QuadraticCost, AddsToExistingDerivatives) {
  const QuadraticCost term("goal", 2.0, {0}, 1.0);
  Vector grad = Vector::Constant(2, 5.0);
  Matrix hess = Matrix::Constant(2, 2, 3.0);
  term.AddDerivatives(0.0, Vector::Constant(2, 4.0), grad, hess);
  EXPECT_DOUBLE_EQ(grad(0), 5.0 + 2.0 * 3.0);
  EXPECT_DOUBLE_EQ(grad(1), 5.0);
  EXPECT_DOUBLE_EQ(hess(0, 0), 3.0 + 2.0);
  EXPECT_DOUBLE_EQ(hess(0, 1), 3.0);
  EXPECT_DOUBLE_EQ(hess(1, 1), 3.0);
}

TEST(SemiquadraticCost, MatchesFiniteDifferencesOnBothSides) {
  for (const Side side : {Side::kAbove, Side::kBelow}) {
    const SemiquadraticCost term("bound", 3.0, 5, 0.4, side);
    EXPECT_EQ(term.required_dim(), 6);
    const RandomStats stats = CheckRandomPoints(term, 0.0, {5}, Uniform, [](const Vector& v) {
      return std::abs(v(5) - 0.4) < kKinkRadius;
    });
    EXPECT_GE(stats.active, 5);
    EXPECT_LE(stats.active, stats.compared - 5);
  }
}

TEST(SemiquadraticCost, NearTheThreshold) {
  std::mt19937 rng(7);
  const double tau = 0.4;
  const SemiquadraticCost above("above", 3.0, 5, tau, Side::kAbove);
  const SemiquadraticCost below("below", 3.0, 5, tau, Side::kBelow);
  for (const double eps : {kNearKink, kVeryNearKink}) {
    Vector beyond = Uniform(rng), short_of = Uniform(rng);
    beyond(5) = tau + eps;
    short_of(5) = tau - eps;
    EXPECT_GT(above.Evaluate(0.0, beyond), 0.0);
    EXPECT_NEAR(above.Evaluate(0.0, beyond), 0.5 * 3.0 * eps * eps, 1e-15);
    ExpectDerivativesMatch(above, 0.0, beyond, {5});
    ExpectInactive(above, 0.0, short_of);
    EXPECT_GT(below.Evaluate(0.0, short_of), 0.0);
    ExpectDerivativesMatch(below, 0.0, short_of, {5});
    ExpectInactive(below, 0.0, beyond);
  }
  Vector at = Uniform(rng);
  at(5) = tau;
  ExpectInactive(above, 0.0, at);
  ExpectInactive(below, 0.0, at);
}

TEST(QuadraticNormCost, MatchesFiniteDifferences) {
  const QuadraticNormCost term("speed", 1.3, 2, 6, 1.5);
  EXPECT_EQ(term.required_dim(), 7);
  CheckRandomPoints(term, 0.0, {2, 6}, Uniform,
                    [](const Vector& v) { return std::hypot(v(2), v(6)) < kKinkRadius; });
}

TEST(QuadraticNormCost, ValueAndDegenerateNorm) {
  const QuadraticNormCost term("speed", 2.0, 0, 1, 1.5);
  const Vector v = (Vector(3) << 3.0, 4.0, 9.0).finished();
  EXPECT_DOUBLE_EQ(term.Evaluate(0.0, v), 0.5 * 2.0 * 3.5 * 3.5);
  const Vector origin = Vector::Zero(3);
  EXPECT_DOUBLE_EQ(term.Evaluate(0.0, origin), 0.5 * 2.0 * 1.5 * 1.5);
  const Derivatives d = DerivativesOf(term, 0.0, origin);
  EXPECT_TRUE(d.grad.isZero(0.0));
  Matrix expected = Matrix::Zero(3, 3);
  expected.topLeftCorner(2, 2) = 2.0 * Eigen::Matrix2d::Identity();
  EXPECT_TRUE(d.hess == expected) << d.hess;
  // Small but resolvable norms use the exact formulas.
  ExpectDerivativesMatch(term, 0.0, (Vector(3) << 0.01, -0.02, 0.0).finished(), {0, 1});
}

TEST(SemiquadraticNormCost, MatchesFiniteDifferencesOnBothSides) {
  for (const Side side : {Side::kAbove, Side::kBelow}) {
    const SemiquadraticNormCost term("speed limit", 0.8, 3, 1, 2.0, side);
    EXPECT_EQ(term.required_dim(), 4);
    const RandomStats stats = CheckRandomPoints(term, 0.0, {1, 3}, Uniform, [](const Vector& v) {
      const double rho = std::hypot(v(3), v(1));
      return rho < kKinkRadius || std::abs(rho - 2.0) < kKinkRadius;
    });
    EXPECT_GE(stats.active, 5);
    EXPECT_LE(stats.active, stats.compared - 5);
  }
}

TEST(SemiquadraticNormCost, NearTheThreshold) {
  std::mt19937 rng(11);
  const double tau = 2.0;
  const SemiquadraticNormCost above("max speed", 0.8, 3, 1, tau, Side::kAbove);
  const SemiquadraticNormCost below("min speed", 0.8, 3, 1, tau, Side::kBelow);
  const double angle = 0.7;
  for (const double eps : {kNearKink, kVeryNearKink}) {
    const Vector beyond = WithPlanar(Uniform(rng), 3, 1, (tau + eps) * std::cos(angle),
                                     (tau + eps) * std::sin(angle));
    const Vector short_of = WithPlanar(Uniform(rng), 3, 1, (tau - eps) * std::cos(angle),
                                       (tau - eps) * std::sin(angle));
    EXPECT_GT(above.Evaluate(0.0, beyond), 0.0);
    EXPECT_NEAR(above.Evaluate(0.0, beyond), 0.5 * 0.8 * eps * eps, 1e-14);
    ExpectDerivativesMatch(above, 0.0, beyond, {1, 3});
    ExpectInactive(above, 0.0, short_of);
    EXPECT_GT(below.Evaluate(0.0, short_of), 0.0);
    ExpectDerivativesMatch(below, 0.0, short_of, {1, 3});
    ExpectInactive(below, 0.0, beyond);
  }
  // At a standstill a minimum-speed term is active with the degenerate-norm convention.
  const Vector stopped = WithPlanar(Uniform(rng), 3, 1, 0.0, 0.0);
  EXPECT_DOUBLE_EQ(below.Evaluate(0.0, stopped), 0.5 * 0.8 * tau * tau);
  const Derivatives d = DerivativesOf(below, 0.0, stopped);
  EXPECT_TRUE(d.grad.isZero(0.0));
  EXPECT_DOUBLE_EQ(d.hess(1, 1), 0.8);
  EXPECT_DOUBLE_EQ(d.hess(3, 3), 0.8);
  EXPECT_DOUBLE_EQ(d.hess(1, 3), 0.0);
}

// ------------------------------------------------------------------------- geometric terms

constexpr PositionDims kPos{3, 6};
const std::vector<int> kPosReads{3, 6};

// Two left turns: east, north-east, north. Outer corners lie to the right of travel.
std::shared_ptr<const Polyline2> MakeLane() {
  return std::make_shared<const Polyline2>(
      std::vector<Point2>{Point2(0, 0), Point2(4, 0), Point2(7, 3), Point2(7, 8)});
}

Vector SampleAroundLane(std::mt19937& rng) {
  Vector v = Uniform(rng);
  std::uniform_real_distribution<double> x(-3.0, 10.0), y(-4.0, 11.0);
  v(kPos.x) = x(rng);
  v(kPos.y) = y(rng);
  return v;
}

Vector AtPosition(std::mt19937& rng, double px, double py) {
  return WithPlanar(Uniform(rng), kPos.x, kPos.y, px, py);
}

// True when the projection's branch (segment, vertex or not, side) changes within the kink
// radius: region boundaries here are lines and gentle curves, so a ring of probes finds them.
bool NearProjectionKink(const Polyline2& lane, const Point2& q) {
  const PolylineProjection center = lane.Project(q);
  for (int k = 0; k < 16; ++k) {
    const double angle = 2.0 * kPi * k / 16.0;
    const PolylineProjection probe =
        lane.Project(q + kKinkRadius * Point2(std::cos(angle), std::sin(angle)));
    if (probe.segment != center.segment || probe.at_vertex != center.at_vertex ||
        (probe.signed_distance >= 0.0) != (center.signed_distance >= 0.0)) {
      return true;
    }
  }
  return false;
}

Point2 PositionOf(const Vector& v) { return Point2(v(kPos.x), v(kPos.y)); }

TEST(LaneCenterCost, MatchesFiniteDifferences) {
  const auto lane = MakeLane();
  const LaneCenterCost term("lane centre", 2.5, lane, kPos);
  EXPECT_EQ(term.required_dim(), 7);
  int vertex_points = 0, interior_points = 0;
  CheckRandomPoints(
      term, 0.0, kPosReads, SampleAroundLane,
      [&](const Vector& v) { return NearProjectionKink(*lane, PositionOf(v)); }, 200,
      [&](const Vector& v) {
        (lane->Project(PositionOf(v)).at_vertex ? vertex_points : interior_points)++;
      });
  EXPECT_GE(vertex_points, 10);
  EXPECT_GE(interior_points, 10);
}

TEST(LaneCenterCost, ValueGradientAndHessianConventions) {
  const auto lane = MakeLane();
  const LaneCenterCost term("lane centre", 2.0, lane, PositionDims{0, 1});
  const Vector interior = (Vector(2) << 2.0, -1.5).finished();
  EXPECT_DOUBLE_EQ(term.Evaluate(0.0, interior), 0.5 * 2.0 * 1.5 * 1.5);
  Derivatives d = DerivativesOf(term, 0.0, interior);
  EXPECT_NEAR(d.grad(0), 0.0, 1e-14);
  EXPECT_NEAR(d.grad(1), 2.0 * -1.5, 1e-14);
  EXPECT_NEAR(d.hess(0, 0), 0.0, 1e-14);
  EXPECT_NEAR(d.hess(1, 1), 2.0, 1e-14);
  // Before the start the closest point is the first vertex: a point distance.
  const Vector before = (Vector(2) << -1.0, -1.0).finished();
  d = DerivativesOf(term, 0.0, before);
  EXPECT_NEAR(d.grad(0), -2.0, 1e-14);
  EXPECT_NEAR(d.grad(1), -2.0, 1e-14);
  EXPECT_TRUE(d.hess == 2.0 * Matrix::Identity(2, 2)) << d.hess;
}

TEST(LaneCenterCost, NearVerticesOnBothSides) {
  const auto lane = MakeLane();
  const LaneCenterCost term("lane centre", 2.5, lane, kPos);
  std::mt19937 rng(5);
  for (const double eps : {kNearKink, kVeryNearKink}) {
    // The start vertex, and the outer side of the first corner, across the normal through it.
    const Vector start_vertex = AtPosition(rng, -eps, -2.0);
    const Vector start_segment = AtPosition(rng, eps, -2.0);
    const Vector corner_segment = AtPosition(rng, 4.0 - eps, -2.0);
    const Vector corner_vertex = AtPosition(rng, 4.0 + eps, -2.0);
    EXPECT_TRUE(lane->Project(PositionOf(start_vertex)).at_vertex);
    EXPECT_FALSE(lane->Project(PositionOf(start_segment)).at_vertex);
    EXPECT_FALSE(lane->Project(PositionOf(corner_segment)).at_vertex);
    EXPECT_TRUE(lane->Project(PositionOf(corner_vertex)).at_vertex);
    for (const Vector& v : {start_vertex, start_segment, corner_segment, corner_vertex}) {
      EXPECT_GT(term.Evaluate(0.0, v), 0.0);
      ExpectDerivativesMatch(term, 0.0, v, kPosReads);
    }
  }
}

TEST(LaneBoundaryCost, MatchesFiniteDifferences) {
  const auto lane = MakeLane();
  const LaneBoundaryCost right("right boundary", 4.0, lane, kPos, 1.5, Side::kAbove);
  const LaneBoundaryCost left("left boundary", 4.0, lane, kPos, -1.5, Side::kBelow);
  EXPECT_EQ(right.required_dim(), 7);
  for (const LaneBoundaryCost* term : {&right, &left}) {
    const double offset = term == &right ? 1.5 : -1.5;
    // Where the signed distance is a point distance (outer corners, end regions) its
    // Hessian is nonzero: make sure compared points reach it with the term active.
    int active_at_vertex = 0;
    const RandomStats stats = CheckRandomPoints(
        *term, 0.0, kPosReads, SampleAroundLane,
        [&](const Vector& v) {
          const Point2 q = PositionOf(v);
          return NearProjectionKink(*lane, q) ||
                 std::abs(lane->Project(q).signed_distance - offset) < kKinkRadius;
        },
        200,
        [&](const Vector& v) {
          if (lane->Project(PositionOf(v)).at_vertex && term->Evaluate(0.0, v) > 0.0) {
            ++active_at_vertex;
          }
        });
    EXPECT_GE(stats.active, 10) << term->name();
    EXPECT_LE(stats.active, stats.compared - 10) << term->name();
    EXPECT_GE(active_at_vertex, 5) << term->name();
  }
}

TEST(LaneBoundaryCost, JustBeyondTheOffset) {
  const auto lane = MakeLane();
  const LaneBoundaryCost right("right boundary", 4.0, lane, kPos, 1.5, Side::kAbove);
  const LaneBoundaryCost left("left boundary", 4.0, lane, kPos, -1.5, Side::kBelow);
  std::mt19937 rng(13);
  for (const double eps : {kNearKink, kVeryNearKink}) {
    // Against the first segment's interior, travelling east: right is −y.
    const Vector right_out = AtPosition(rng, 2.0, -(1.5 + eps));
    const Vector right_in = AtPosition(rng, 2.0, -(1.5 - eps));
    EXPECT_GT(right.Evaluate(0.0, right_out), 0.0);
    EXPECT_NEAR(right.Evaluate(0.0, right_out), 0.5 * 4.0 * eps * eps, 1e-13);
    ExpectDerivativesMatch(right, 0.0, right_out, kPosReads);
    ExpectInactive(right, 0.0, right_in);
    ExpectInactive(left, 0.0, right_out);

    const Vector left_out = AtPosition(rng, 2.0, 1.5 + eps);
    const Vector left_in = AtPosition(rng, 2.0, 1.5 - eps);
    EXPECT_GT(left.Evaluate(0.0, left_out), 0.0);
    ExpectDerivativesMatch(left, 0.0, left_out, kPosReads);
    ExpectInactive(left, 0.0, left_in);
    ExpectInactive(right, 0.0, left_out);

    // Beyond the right boundary on both sides of the normal through the first corner.
    const Vector corner_segment = AtPosition(rng, 4.0 - eps, -2.0);
    const Vector corner_vertex = AtPosition(rng, 4.0 + eps, -2.0);
    ASSERT_TRUE(lane->Project(PositionOf(corner_vertex)).at_vertex);
    ASSERT_FALSE(lane->Project(PositionOf(corner_segment)).at_vertex);
    for (const Vector& v : {corner_segment, corner_vertex}) {
      EXPECT_GT(right.Evaluate(0.0, v), 0.0);
      ExpectDerivativesMatch(right, 0.0, v, kPosReads);
    }
    // Beyond the left boundary next to the end vertex (travelling north, left is −x).
    const Vector end_segment = AtPosition(rng, 5.0, 8.0 - eps);
    const Vector end_vertex = AtPosition(rng, 5.0, 8.0 + eps);
    ASSERT_TRUE(lane->Project(PositionOf(end_vertex)).at_vertex);
    ASSERT_FALSE(lane->Project(PositionOf(end_segment)).at_vertex);
    for (const Vector& v : {end_segment, end_vertex}) {
      EXPECT_GT(left.Evaluate(0.0, v), 0.0);
      ExpectDerivativesMatch(left, 0.0, v, kPosReads);
    }
  }
}

TEST(LaneBoundaryCost, GradientPointsAwayFromTheLane) {
  const auto lane = MakeLane();
  const LaneBoundaryCost right("right boundary", 1.0, lane, PositionDims{0, 1}, 1.0, Side::kAbove);
  const Derivatives d = DerivativesOf(right, 0.0, (Vector(2) << 2.0, -3.0).finished());
  EXPECT_NEAR(d.grad(0), 0.0, 1e-14);
  EXPECT_NEAR(d.grad(1), -2.0, 1e-14);  // s grows towards −y; s − τ = 2
  EXPECT_NEAR(d.hess(1, 1), 1.0, 1e-14);
  EXPECT_NEAR(d.hess(0, 0), 0.0, 1e-14);
}

TEST(RouteProgressCost, MatchesFiniteDifferences) {
  const RouteProgressCost term("progress", 0.6, MakeLane(), kPos, 2.0, 1.0, 0.5);
  EXPECT_EQ(term.required_dim(), 7);
  for (const double t : {0.0, 1.2, 3.0, 9.0}) {
    CheckRandomPoints(term, t, kPosReads, SampleAroundLane, Never);
  }
}

TEST(RouteProgressCost, TargetMovesAtTheNominalSpeed) {
  const auto route = std::make_shared<const Polyline2>(
      std::vector<Point2>{Point2(0, 0), Point2(4, 0), Point2(4, 4)});
  const double speed = 2.0, s0 = 1.0, t0 = 0.5;
  const RouteProgressCost term("progress", 3.0, route, PositionDims{0, 1}, speed, s0, t0);
  EXPECT_NEAR((term.TargetAt(s0, 0.5) - Point2(1, 0)).norm(), 0.0, 1e-14);
  EXPECT_NEAR((term.TargetAt(s0, 1.5) - Point2(3, 0)).norm(), 0.0, 1e-14);
  EXPECT_NEAR((term.TargetAt(s0, 2.5) - Point2(4, 1)).norm(), 0.0, 1e-14);
  EXPECT_NEAR((term.TargetAt(s0, 5.0) - Point2(4, 6)).norm(), 0.0, 1e-14);  // extrapolated
  for (double t = 0.0; t < 4.0; t += 0.25) {
    const double arc = route->Project(term.TargetAt(s0, t)).arc_length;
    EXPECT_NEAR(arc, s0 + speed * (t - t0), 1e-12) << "t = " << t;
  }
  // Within one segment the target covers speed·Δt.
  EXPECT_NEAR((term.TargetAt(s0, 1.4) - term.TargetAt(s0, 1.1)).norm(), speed * 0.3, 1e-12);
  const Vector p = (Vector(2) << 2.0, 1.0).finished();
  EXPECT_NEAR(term.Evaluate(1.5, p), 0.5 * 3.0 * (1.0 + 1.0), 1e-14);
  const Derivatives d = DerivativesOf(term, 1.5, p);
  EXPECT_NEAR(d.grad(0), 3.0 * -1.0, 1e-14);
  EXPECT_NEAR(d.grad(1), 3.0 * 1.0, 1e-14);
  EXPECT_TRUE(d.hess == 3.0 * Matrix::Identity(2, 2)) << d.hess;
}

// Without an initial arc length the term starts at the projection of the game's start: at a
// start parameter it is the term given that arc length, and it has none of its own.
TEST(RouteProgressCost, WithoutAnInitialArcLengthStartsAtTheStartsProjection) {
  const auto route = std::make_shared<const Polyline2>(
      std::vector<Point2>{Point2(0, 0), Point2(4, 0), Point2(4, 4)});
  const RouteProgressCost from_start("progress", 3.0, route, PositionDims{0, 1}, 2.0, std::nullopt,
                                     0.5);
  const FinalTimeCost late(std::make_shared<RouteProgressCost>(from_start), 1.0);
  const Vector x0 = (Vector(2) << 4.5, 2.0).finished();  // projects to s0 = 6
  ASSERT_TRUE(from_start.depends_on_start());
  ASSERT_TRUE(late.depends_on_start());
  const double s0 = from_start.StartParameter(x0);
  EXPECT_NEAR(s0, 6.0, 1e-14);
  EXPECT_EQ(late.StartParameter(x0), s0);
  const RouteProgressCost given("progress", 3.0, route, PositionDims{0, 1}, 2.0, s0, 0.5);
  EXPECT_FALSE(given.depends_on_start());
  const Vector p = (Vector(2) << 2.0, 1.0).finished();
  for (const double t : {0.0, 1.5, 3.0}) {
    EXPECT_EQ(from_start.EvaluateAtStart(s0, t, p), given.Evaluate(t, p)) << "t = " << t;
    EXPECT_EQ(late.EvaluateAtStart(s0, t, p), t >= 1.0 ? given.Evaluate(t, p) : 0.0);
    Vector grad = Vector::Zero(2), expected_grad = Vector::Zero(2);
    Matrix hess = Matrix::Zero(2, 2), expected_hess = Matrix::Zero(2, 2);
    from_start.AddDerivativesAtStart(s0, t, p, grad, hess);
    given.AddDerivatives(t, p, expected_grad, expected_hess);
    EXPECT_EQ(grad, expected_grad);
    EXPECT_EQ(hess, expected_hess);
    for (const CostTerm* term :
         {static_cast<const CostTerm*>(&from_start), static_cast<const CostTerm*>(&late)}) {
      Vector only = Vector::Zero(2), full = Vector::Zero(2);
      term->AddGradientAtStart(s0, t, p, only);
      term->AddDerivativesAtStart(s0, t, p, full, hess);
      EXPECT_EQ(only, full) << term->name() << " at t = " << t;
    }
    // A given arc length ignores the start.
    EXPECT_EQ(given.EvaluateAtStart(s0 + 1.0, t, p), given.Evaluate(t, p));
    EXPECT_TRUE(std::isnan(from_start.Evaluate(t, p)));
  }
}

constexpr PositionDims kOther{0, 5};

Vector SampleNearPair(std::mt19937& rng) {
  // q uniform near p so that about half the samples fall inside the proximity radius.
  Vector v = Uniform(rng);
  std::uniform_real_distribution<double> offset(-2.5, 2.5);
  v(kOther.x) = v(kPos.x) + offset(rng);
  v(kOther.y) = v(kPos.y) + offset(rng);
  return v;
}

double PairDistance(const Vector& v) {
  return std::hypot(v(kPos.x) - v(kOther.x), v(kPos.y) - v(kOther.y));
}

TEST(ProximityCost, MatchesFiniteDifferences) {
  const double d0 = 2.0;
  const ProximityCost term("collision", 5.0, kPos, kOther, d0);
  EXPECT_EQ(term.required_dim(), 7);
  const RandomStats stats =
      CheckRandomPoints(term, 0.0, {0, 3, 5, 6}, SampleNearPair, [&](const Vector& v) {
        const double delta = PairDistance(v);
        return delta < kKinkRadius || std::abs(delta - d0) < kKinkRadius;
      });
  EXPECT_GE(stats.active, 10);
  EXPECT_LE(stats.active, stats.compared - 10);
}

TEST(ProximityCost, JustInsideAndOutsideTheRadius) {
  const double d0 = 2.0;
  const ProximityCost term("collision", 5.0, kPos, kOther, d0);
  std::mt19937 rng(17);
  const Point2 dir = Point2(3.0, -4.0) / 5.0;
  for (const double eps : {kNearKink, kVeryNearKink}) {
    Vector inside = Uniform(rng), outside = Uniform(rng);
    inside(kOther.x) = inside(kPos.x) + (d0 - eps) * dir.x();
    inside(kOther.y) = inside(kPos.y) + (d0 - eps) * dir.y();
    outside(kOther.x) = outside(kPos.x) + (d0 + eps) * dir.x();
    outside(kOther.y) = outside(kPos.y) + (d0 + eps) * dir.y();
    EXPECT_GT(term.Evaluate(0.0, inside), 0.0);
    EXPECT_NEAR(term.Evaluate(0.0, inside), 0.5 * 5.0 * eps * eps, 1e-13);
    ExpectDerivativesMatch(term, 0.0, inside, {0, 3, 5, 6});
    ExpectInactive(term, 0.0, outside);
  }
}

TEST(ProximityCost, GradientReachesBothPlayers) {
  const ProximityCost term("collision", 5.0, kPos, kOther, 2.0);
  Vector v = Vector::Zero(kDim);
  v(kPos.x) = 1.0;
  v(kPos.y) = 1.0;
  v(kOther.x) = 1.6;
  v(kOther.y) = 1.8;  // δ = 1
  const Derivatives d = DerivativesOf(term, 0.0, v);
  // p is pushed away from q: the gradient points from p towards q (descent moves p away).
  EXPECT_NEAR(d.grad(kPos.x), 5.0 * 1.0 * 0.6, 1e-14);
  EXPECT_NEAR(d.grad(kPos.y), 5.0 * 1.0 * 0.8, 1e-14);
  EXPECT_NEAR(d.grad(kOther.x), -5.0 * 1.0 * 0.6, 1e-14);
  EXPECT_NEAR(d.grad(kOther.y), -5.0 * 1.0 * 0.8, 1e-14);
  EXPECT_NEAR(d.hess(kPos.x, kOther.x), -d.hess(kPos.x, kPos.x), 1e-14);
  EXPECT_NEAR(d.hess(kOther.y, kOther.y), d.hess(kPos.y, kPos.y), 1e-14);
}

TEST(ProximityCost, CoincidentPositions) {
  const ProximityCost term("collision", 5.0, kPos, kOther, 2.0);
  Vector v = Vector::Zero(kDim);
  v(kPos.x) = v(kOther.x) = 1.0;
  v(kPos.y) = v(kOther.y) = -2.0;
  EXPECT_DOUBLE_EQ(term.Evaluate(0.0, v), 0.5 * 5.0 * 4.0);
  const Derivatives d = DerivativesOf(term, 0.0, v);
  EXPECT_TRUE(d.grad.isZero(0.0));
  EXPECT_TRUE(d.hess.isZero(0.0));
}

TEST(FinalTimeCost, AppliesFromTheStartTime) {
  const auto inner =
      std::make_shared<const SemiquadraticNormCost>("goal speed", 1.2, 2, 4, 0.5, Side::kAbove);
  const FinalTimeCost term(inner, 9.5);
  EXPECT_EQ(term.name(), "goal speed");
  EXPECT_EQ(term.weight(), 1.2);
  EXPECT_EQ(term.required_dim(), 5);
  std::mt19937 rng(19);
  double accumulated = 0.0;
  for (int k = 0; k < 95; ++k) accumulated += 0.1;  // t_95 with rounding from repeated sums
  for (int i = 0; i < 5; ++i) {
    const Vector v = WithPlanar(Uniform(rng), 2, 4, 1.0 + i, -0.5);
    ASSERT_GT(inner->Evaluate(0.0, v), 0.0);
    ExpectInactive(term, 94 * 0.1, v);
    ExpectInactive(term, 9.5 - 1e-6, v);
    for (const double t : {95 * 0.1, accumulated, 9.5, 12.0}) {
      EXPECT_EQ(term.Evaluate(t, v), inner->Evaluate(t, v)) << "t = " << t;
      const Derivatives a = DerivativesOf(term, t, v), b = DerivativesOf(*inner, t, v);
      EXPECT_TRUE(a.grad == b.grad);
      EXPECT_TRUE(a.hess == b.hess);
    }
  }
  CheckRandomPoints(term, 10.0, {2, 4}, Uniform, [](const Vector& v) {
    const double rho = std::hypot(v(2), v(4));
    return rho < kKinkRadius || std::abs(rho - 0.5) < kKinkRadius;
  });
}

// ------------------------------------------------------------------------------ validation

TEST(CostTermValidation, Weight) {
  ExpectInvalid([] { QuadraticCost("effort", -1.0, {0}); }, "'effort': weight");
  ExpectInvalid([] { QuadraticCost("effort", kNan, {0}); }, "'effort': weight");
  ExpectInvalid([] { QuadraticCost("effort", std::numeric_limits<double>::infinity(), {0}); },
                "weight must be non-negative and finite");
  ExpectInvalid([] { LaneCenterCost("lane", -0.5, MakeLane(), PositionDims{0, 1}); }, "'lane'");
  EXPECT_NO_THROW(QuadraticCost("free", 0.0, {0}));
}

TEST(CostTermValidation, Name) {
  ExpectInvalid([] { QuadraticCost("", 1.0, {0}); }, "name");
  ExpectInvalid(
      [] {
        ProximityCost("", 1.0, PositionDims{0, 1}, PositionDims{2, 3}, 1.0);
      },
      "name");
}

TEST(CostTermValidation, BasicTerms) {
  ExpectInvalid([] { QuadraticCost("goal", 1.0, {0, 1}, {0.0, kNan}); }, "'goal': nominal");
  ExpectInvalid([] { QuadraticCost("goal", 1.0, {0}, kNan); }, "'goal': nominal");
  ExpectInvalid(
      [] {
        QuadraticCost("goal", 1.0, {0, 1}, std::vector<double>{0.0});
      },
      "'goal': 2 dims but 1 nominal");
  ExpectInvalid([] { QuadraticCost("goal", 1.0, std::vector<int>{}); }, "'goal': dims");
  ExpectInvalid([] { QuadraticCost("goal", 1.0, {0, -1}); }, "'goal': dim");
  ExpectInvalid([] { SemiquadraticCost("bound", 1.0, -2, 0.0, Side::kAbove); }, "'bound': dim");
  ExpectInvalid([] { SemiquadraticCost("bound", 1.0, 0, kNan, Side::kAbove); },
                "'bound': threshold");
  ExpectInvalid([] { QuadraticNormCost("speed", 1.0, 2, 2, 1.0); }, "'speed': dim_a and dim_b");
  ExpectInvalid([] { QuadraticNormCost("speed", 1.0, 0, 1, kNan); }, "'speed': nominal");
  ExpectInvalid([] { QuadraticNormCost("speed", 1.0, -1, 1, 1.0); }, "'speed': dim_a");
  ExpectInvalid([] { SemiquadraticNormCost("limit", 1.0, 1, 1, 1.0, Side::kAbove); },
                "'limit': dim_a and dim_b");
  ExpectInvalid([] { SemiquadraticNormCost("limit", 1.0, 0, 1, kNan, Side::kAbove); },
                "'limit': threshold");
}

TEST(CostTermValidation, GeometricTerms) {
  ExpectInvalid([] { LaneCenterCost("lane", 1.0, nullptr, PositionDims{0, 1}); }, "'lane': lane");
  ExpectInvalid(
      [] {
        LaneBoundaryCost("edge", 1.0, nullptr, PositionDims{0, 1}, 1.0, Side::kAbove);
      },
      "'edge': lane");
  ExpectInvalid(
      [] {
        LaneBoundaryCost("edge", 1.0, MakeLane(), PositionDims{0, 1}, kNan, Side::kAbove);
      },
      "'edge': offset");
  ExpectInvalid(
      [] {
        LaneCenterCost("lane", 1.0, MakeLane(), PositionDims{1, 1});
      },
      "'lane': position");
  ExpectInvalid(
      [] {
        LaneCenterCost("lane", 1.0, MakeLane(), PositionDims{-1, 1});
      },
      "'lane': position");
  ExpectInvalid(
      [] {
        RouteProgressCost("route", 1.0, nullptr, PositionDims{0, 1}, 1.0);
      },
      "'route': route");
  ExpectInvalid(
      [] {
        RouteProgressCost("route", 1.0, MakeLane(), PositionDims{0, 1}, kNan);
      },
      "'route': speed");
  ExpectInvalid(
      [] {
        RouteProgressCost("route", 1.0, MakeLane(), PositionDims{0, 1}, 1.0, kNan);
      },
      "'route': initial_arc_length");
  ExpectInvalid(
      [] {
        RouteProgressCost("route", 1.0, MakeLane(), PositionDims{0, 1}, 1.0, 0.0, kNan);
      },
      "'route': initial_time");
  for (const double bad : {0.0, -1.0, kNan, std::numeric_limits<double>::infinity()}) {
    ExpectInvalid(
        [bad] {
          ProximityCost("near", 1.0, PositionDims{0, 1}, PositionDims{2, 3}, bad);
        },
        "'near': threshold");
  }
  ExpectInvalid(
      [] {
        ProximityCost("near", 1.0, PositionDims{0, 1}, PositionDims{1, 2}, 1.0);
      },
      "'near': positions");
  ExpectInvalid(
      [] {
        ProximityCost("near", 1.0, PositionDims{0, 1}, PositionDims{3, 3}, 1.0);
      },
      "'near': q");
  ExpectInvalid([] { FinalTimeCost(nullptr, 1.0); }, "FinalTimeCost");
  ExpectInvalid(
      [] {
        FinalTimeCost(std::make_shared<QuadraticCost>("goal", 1.0, std::vector<int>{0}), kNan);
      },
      "'goal': start_time");
}

}  // namespace
}  // namespace flinq
