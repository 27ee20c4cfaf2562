// SPDX-License-Identifier: BSD-3-Clause
#include "flinq/costs/polyline.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "flinq/core/check.hpp"
#include "support/expect_invalid.hpp"
#include "support/random.hpp"
namespace flinq {
namespace {

using testing::ExpectInvalid;

constexpr double kTol = 1e-12;

// An L: 2 m east, then 3 m north (a left turn whose outer corner is at the lower right).
Polyline2 MakeL() { return Polyline2({Point2(0, 0), Point2(2, 0), Point2(2, 3)}); }

void ExpectPoint(const Point2& actual, double x, double y) {
  EXPECT_NEAR(actual.x(), x, kTol);
  EXPECT_NEAR(actual.y(), y, kTol);
}

TEST(Polyline2, LengthAndVertices) {
  const Polyline2 line = MakeL();
  EXPECT_EQ(line.num_segments(), 2);
  EXPECT_EQ(line.vertices().size(), 3u);
  EXPECT_NEAR(line.length(), 5.0, kTol);
  EXPECT_NEAR(Polyline2({Point2(1, 1), Point2(4, 5)}).length(), 5.0, kTol);
}

TEST(Polyline2, PointAtInsideAndAtVertices) {
  const Polyline2 line = MakeL();
  ExpectPoint(line.PointAt(0.0), 0, 0);
  ExpectPoint(line.PointAt(1.0), 1, 0);
  ExpectPoint(line.PointAt(2.0), 2, 0);
  ExpectPoint(line.PointAt(3.5), 2, 1.5);
  ExpectPoint(line.PointAt(5.0), 2, 3);
}

TEST(Polyline2, PointAtExtrapolatesAlongEndSegments) {
  const Polyline2 line = MakeL();
  ExpectPoint(line.PointAt(-1.5), -1.5, 0);
  ExpectPoint(line.PointAt(6.0), 2, 4);
  ExpectPoint(line.PointAt(10.0), 2, 8);
}

TEST(Polyline2, TangentAt) {
  const Polyline2 line = MakeL();
  ExpectPoint(line.TangentAt(1.0), 1, 0);
  ExpectPoint(line.TangentAt(3.0), 0, 1);
  // A vertex belongs to the segment that starts there.
  ExpectPoint(line.TangentAt(2.0), 0, 1);
  ExpectPoint(line.TangentAt(-4.0), 1, 0);
  ExpectPoint(line.TangentAt(9.0), 0, 1);
  const Point2 diagonal = Polyline2({Point2(0, 0), Point2(3, 4)}).TangentAt(1.0);
  ExpectPoint(diagonal, 0.6, 0.8);
}

TEST(Polyline2, SignedDistanceIsPositiveRightOfTravel) {
  const Polyline2 segment({Point2(0, 0), Point2(1, 0)});
  const PolylineProjection right = segment.Project(Point2(0.5, -1));
  EXPECT_NEAR(right.signed_distance, 1.0, kTol);
  EXPECT_NEAR(right.distance, 1.0, kTol);
  ExpectPoint(right.closest, 0.5, 0);
  EXPECT_NEAR(right.arc_length, 0.5, kTol);
  EXPECT_FALSE(right.at_vertex);
  EXPECT_EQ(right.segment, 0);
  ExpectPoint(right.tangent, 1, 0);

  const PolylineProjection left = segment.Project(Point2(0.25, 2));
  EXPECT_NEAR(left.signed_distance, -2.0, kTol);
  EXPECT_NEAR(left.distance, 2.0, kTol);
  EXPECT_NEAR(left.arc_length, 0.25, kTol);

  // Travelling north, east is to the right.
  const PolylineProjection east = MakeL().Project(Point2(3, 1));
  EXPECT_EQ(east.segment, 1);
  EXPECT_NEAR(east.signed_distance, 1.0, kTol);
  EXPECT_NEAR(east.arc_length, 3.0, kTol);
  ExpectPoint(east.closest, 2, 1);
  ExpectPoint(east.tangent, 0, 1);
}

TEST(Polyline2, PointOnTheLineHasZeroDistance) {
  const PolylineProjection on = MakeL().Project(Point2(2, 2));
  EXPECT_NEAR(on.distance, 0.0, kTol);
  EXPECT_NEAR(on.signed_distance, 0.0, kTol);
  EXPECT_NEAR(on.arc_length, 4.0, kTol);
}

TEST(Polyline2, OuterCornerProjectsToTheVertex) {
  const PolylineProjection corner = MakeL().Project(Point2(3, -1));
  EXPECT_TRUE(corner.at_vertex);
  ExpectPoint(corner.closest, 2, 0);
  EXPECT_NEAR(corner.distance, std::sqrt(2.0), kTol);
  EXPECT_NEAR(corner.signed_distance, std::sqrt(2.0), kTol);
  EXPECT_NEAR(corner.arc_length, 2.0, kTol);
  // Both segments reach the corner at the same distance; the lower index wins.
  EXPECT_EQ(corner.segment, 0);
}

TEST(Polyline2, EndRegionsProjectToTheEndVertices) {
  const Polyline2 line = MakeL();
  const PolylineProjection before = line.Project(Point2(-1, -1));
  EXPECT_TRUE(before.at_vertex);
  EXPECT_EQ(before.segment, 0);
  ExpectPoint(before.closest, 0, 0);
  EXPECT_NEAR(before.distance, std::sqrt(2.0), kTol);
  EXPECT_NEAR(before.signed_distance, std::sqrt(2.0), kTol);
  EXPECT_NEAR(before.arc_length, 0.0, kTol);

  const PolylineProjection after = line.Project(Point2(1, 4));
  EXPECT_TRUE(after.at_vertex);
  EXPECT_EQ(after.segment, 1);
  ExpectPoint(after.closest, 2, 3);
  EXPECT_NEAR(after.distance, std::sqrt(2.0), kTol);
  EXPECT_NEAR(after.signed_distance, -std::sqrt(2.0), kTol);
  EXPECT_NEAR(after.arc_length, 5.0, kTol);
}

TEST(Polyline2, AtVertexOnlyWhenBeyondTheSegmentEnds) {
  const Polyline2 line = MakeL();
  const PolylineProjection inside = line.Project(Point2(1.999, -0.5));
  EXPECT_FALSE(inside.at_vertex);
  EXPECT_EQ(inside.segment, 0);
  EXPECT_NEAR(inside.distance, 0.5, kTol);
  const PolylineProjection beyond = line.Project(Point2(2.001, -0.5));
  EXPECT_TRUE(beyond.at_vertex);
  EXPECT_EQ(beyond.segment, 0);
  EXPECT_NEAR(beyond.distance, std::hypot(0.001, 0.5), kTol);
}

TEST(Polyline2, TieBetweenInteriorsKeepsTheLowestSegment) {
  // (1, 1) is exactly 1 m from both segments' interiors.
  const PolylineProjection tie = MakeL().Project(Point2(1, 1));
  EXPECT_EQ(tie.segment, 0);
  EXPECT_FALSE(tie.at_vertex);
  ExpectPoint(tie.closest, 1, 0);
  EXPECT_NEAR(tie.distance, 1.0, kTol);
  EXPECT_NEAR(tie.signed_distance, -1.0, kTol);
  EXPECT_NEAR(tie.arc_length, 1.0, kTol);
}

TEST(Polyline2, ArcLengthAcrossManySegments) {
  const Polyline2 zigzag({Point2(0, 0), Point2(1, 1), Point2(2, 0), Point2(3, 1), Point2(4, 0)});
  const double side = std::sqrt(2.0);
  EXPECT_NEAR(zigzag.length(), 4 * side, kTol);
  for (int i = 0; i < 4; ++i) {
    const Point2 mid = 0.5 * (zigzag.vertices()[i] + zigzag.vertices()[i + 1]);
    const PolylineProjection proj = zigzag.Project(mid);
    EXPECT_EQ(proj.segment, i);
    EXPECT_NEAR(proj.arc_length, (i + 0.5) * side, kTol);
    ExpectPoint(zigzag.PointAt((i + 0.5) * side), mid.x(), mid.y());
  }
}

TEST(Polyline2, RejectsInvalidVertices) {
  ExpectInvalid([] { Polyline2({Point2(1, 2)}); }, "at least two vertices");
  ExpectInvalid([] { Polyline2(std::vector<Point2>{}); }, "at least two vertices");
  ExpectInvalid([] { Polyline2({Point2(0, 0), Point2(1, 0), Point2(1, 0)}); }, "segment 1");
  ExpectInvalid([] { Polyline2({Point2(0, 0), Point2(0, 1e-12)}); }, "segment 0");
  const double nan = std::numeric_limits<double>::quiet_NaN();
  ExpectInvalid([nan] { Polyline2({Point2(0, 0), Point2(1, nan)}); }, "vertex 1");
  ExpectInvalid(
      [] {
        Polyline2({Point2(std::numeric_limits<double>::infinity(), 0), Point2(1, 0)});
      },
      "vertex 0");
}

}  // namespace
}  // namespace flinq

namespace flinq {
namespace {

bool SameProjection(const PolylineProjection& a, const PolylineProjection& b) {
  return a.closest == b.closest && a.distance == b.distance &&
         a.signed_distance == b.signed_distance && a.arc_length == b.arc_length &&
         a.segment == b.segment && a.at_vertex == b.at_vertex && a.tangent == b.tangent;
}

// Project keeps a thread's last projections: a repeated query returns what the first one did,
// on the polyline it is asked about, also when polylines of other shapes are queried at the
// same point in between, more queries than the cache holds come between, or a polyline is
// destroyed and another is constructed (possibly at its address).
TEST(Polyline2, RepeatedProjectionsAreThoseOfTheirPolyline) {
  const std::vector<Point2> queries = {Point2(3, 1),    Point2(1, -1), Point2(2.5, 2.5),
                                       Point2(-1, 0.5), Point2(1, 1),  Point2(0, 4)};
  std::vector<std::vector<Point2>> shapes = {
      {Point2(0, 0), Point2(2, 0), Point2(2, 3)},
      {Point2(0, 1), Point2(3, 1)},
      {Point2(-1, -1), Point2(1, 2), Point2(4, 0), Point2(5, 5)}};
  std::vector<std::vector<PolylineProjection>> first(shapes.size());
  for (int round = 0; round < 3; ++round) {
    for (std::size_t s = 0; s < shapes.size(); ++s) {
      // A new polyline of the same vertices each round: never a cached answer of the old one
      // for a different shape, since the shape at each index is the same.
      const auto line = std::make_unique<Polyline2>(shapes[s]);
      for (std::size_t q = 0; q < queries.size(); ++q) {
        const PolylineProjection p = line->Project(queries[q]);
        if (round == 0) {
          first[s].push_back(p);
        } else {
          EXPECT_TRUE(SameProjection(p, first[s][q])) << "shape " << s << ", query " << q;
        }
        EXPECT_TRUE(SameProjection(line->Project(queries[q]), p)) << "repeat, shape " << s;
      }
    }
    std::rotate(shapes.begin(), shapes.begin() + 1, shapes.end());
    std::rotate(first.begin(), first.begin() + 1, first.end());
  }
  // Same point, different polylines, one after the other: each gets its own closest point.
  const Polyline2 a({Point2(0, 0), Point2(1, 0)}), b({Point2(0, 2), Point2(1, 2)});
  EXPECT_EQ(a.Project(Point2(0.5, 1.5)).closest, Point2(0.5, 0));
  EXPECT_EQ(b.Project(Point2(0.5, 1.5)).closest, Point2(0.5, 2));
  EXPECT_EQ(a.Project(Point2(0.5, 1.5)).closest, Point2(0.5, 0));
}

// Project's segments four at a time give what one segment at a time gives, bit for bit:
// the loop below is the scalar projection written out (the library's fallback without AVX2).
PolylineProjection ProjectSegmentBySegment(const std::vector<Point2>& v, const Point2& q) {
  PolylineProjection best;
  best.distance = std::numeric_limits<double>::infinity();
  double arc = 0.0;
  for (std::size_t i = 0; i + 1 < v.size(); ++i) {
    const Point2 delta = v[i + 1] - v[i];
    const double length = delta.norm(), next_arc = arc + length;
    const Point2 d = delta / length;
    const double segment_length = next_arc - arc;
    const Point2 r = q - v[i];
    const double along = r.dot(d);
    Point2 closest;
    if (along <= 0.0) {
      closest = v[i];
    } else if (along >= segment_length) {
      closest = v[i + 1];
    } else {
      closest = v[i] + along * d;
    }
    const double distance = (q - closest).norm();
    if (distance < best.distance) {
      best.closest = closest;
      best.distance = distance;
      const double cross = r.x() * d.y() - d.x() * r.y();
      best.signed_distance = cross >= 0.0 ? distance : -distance;
      best.arc_length = arc + std::clamp(along, 0.0, segment_length);
      best.segment = static_cast<int>(i);
      best.at_vertex = along < 0.0 || along > segment_length;
      best.tangent = d;
    }
    arc = next_arc;
  }
  return best;
}

TEST(Polyline2, FourSegmentsAtATimeAreOneAtATime) {
  std::mt19937 rng(41);
  for (int trial = 0; trial < 60; ++trial) {
    // 1–15 segments (every remainder modulo four), some folding back on themselves so that
    // segments tie; queries near the line, at its vertices and far off.
    std::vector<Point2> v = {Point2(testing::UniformScalar(rng, -5, 5), 0.0)};
    const int segments = 1 + trial % 15;
    for (int i = 0; i < segments; ++i) {
      const Point2 step(testing::UniformScalar(rng, -3, 3), testing::UniformScalar(rng, -3, 3));
      v.push_back(v.back() + (step.norm() < 0.1 ? Point2(1.0, 0.0) : step));
    }
    const Polyline2 line(v);
    for (int k = 0; k < 40; ++k) {
      Point2 q = v[k % v.size()];
      if (k % 3 != 0) {
        const double spread = k % 3 == 1 ? 0.5 : 20.0;
        q += Point2(testing::UniformScalar(rng, -spread, spread),
                    testing::UniformScalar(rng, -spread, spread));
      }
      const PolylineProjection expected = ProjectSegmentBySegment(v, q);
      EXPECT_TRUE(SameProjection(line.Project(q), expected))
          << "trial " << trial << ", query " << k << ": segment " << line.Project(q).segment
          << " vs " << expected.segment;
    }
  }
}

}  // namespace
}  // namespace flinq
