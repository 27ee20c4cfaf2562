// SPDX-License-Identifier: BSD-3-Clause
// Planar polyline (lane centre or route) with arc-length lookup and signed distance.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace flinq {

using Point2 = Eigen::Vector2d;

/// Closest point of a polyline to a query point q.
struct PolylineProjection {
  Point2 closest;        ///< closest point on the polyline
  double distance{0.0};  ///< ‖q − closest‖
  /// Distance signed positive when q lies to the right of the direction of travel.
  double signed_distance{0.0};
  double arc_length{0.0};  ///< arc length of `closest` from the first vertex
  int segment{0};          ///< index of the segment that attains the minimum
  /// True when `closest` is a vertex (q lies beyond the segment's ends), where the distance
  /// is ‖q − vertex‖ and its Hessian is that of a point distance.
  bool at_vertex{false};
  Point2 tangent;  ///< unit direction of `segment`
};

/// Open polyline through at least two vertices with no zero-length segment.
class Polyline2 {
 public:
  /// Throws InvalidArgument on fewer than two vertices, non-finite coordinates, or a
  /// segment shorter than 1e-9.
  explicit Polyline2(std::vector<Point2> vertices);

  const std::vector<Point2>& vertices() const { return vertices_; }
  int num_segments() const { return static_cast<int>(vertices_.size()) - 1; }
  double length() const { return cumulative_.back(); }

  /// Point at arc length s; beyond either end it extrapolates along the end segment.
  Point2 PointAt(double s) const;
  /// Unit tangent at arc length s (of the end segments beyond the ends).
  Point2 TangentAt(double s) const;
  /// Closest point to q; on a tie the lowest segment index wins. The last few projections
  /// are kept per thread, so that the several lane terms of one player at one state project
  /// once.
  PolylineProjection Project(const Point2& q) const;

 private:
  int SegmentAt(double s) const;
  PolylineProjection ProjectAllSegments(const Point2& q) const;
  /// Segment i's distance to q and, when it is below `best.distance`, all of best.
  void ProjectOnSegment(int i, const Point2& q, PolylineProjection& best) const;
  std::vector<Point2> vertices_;
  std::vector<Point2> directions_;
  std::vector<double> cumulative_;  // arc length at each vertex
  // The segments four at a time for ProjectAllSegments's distances, per group of four: start
  // x, y, direction x, y, length, end x, y (each four lanes; NaN beyond the last segment).
  std::vector<double> lanes_;
  std::uint64_t id_;  // unique per constructed polyline (copies share it): the cache's key
};

}  // namespace flinq
