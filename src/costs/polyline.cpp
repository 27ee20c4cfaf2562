// SPDX-License-Identifier: BSD-3-Clause
#include "flinq/costs/polyline.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>
#include <limits>
#include <utility>

#include "flinq/core/check.hpp"

namespace flinq {

namespace {
constexpr double kMinSegmentLength = 1e-9;

std::atomic<std::uint64_t> next_polyline_id{1};

// A thread's last projections. A hit needs the same polyline and the same query bits, so it
// returns exactly what projecting again would.
struct ProjectionCache {
  static constexpr int kEntries = 4;
  std::uint64_t id[kEntries] = {};
  double query[kEntries][2] = {};
  PolylineProjection result[kEntries];
  int next = 0;
};
thread_local ProjectionCache projection_cache;

bool SameBits(const double* a, const Point2& q) { return std::memcmp(a, q.data(), 16) == 0; }
}  // namespace

Polyline2::Polyline2(std::vector<Point2> vertices)
    : vertices_(std::move(vertices)), id_(next_polyline_id.fetch_add(1)) {
  FLINQ_THROW_UNLESS(vertices_.size() >= 2,
                     "polyline needs at least two vertices, got " << vertices_.size());
  for (std::size_t i = 0; i < vertices_.size(); ++i) {
    FLINQ_THROW_UNLESS(vertices_[i].allFinite(), "polyline vertex " << i << " is not finite: ("
                                                                    << vertices_[i].x() << ", "
                                                                    << vertices_[i].y() << ")");
  }
  directions_.reserve(vertices_.size() - 1);
  cumulative_.reserve(vertices_.size());
  cumulative_.push_back(0.0);
  for (std::size_t i = 0; i + 1 < vertices_.size(); ++i) {
    const Point2 delta = vertices_[i + 1] - vertices_[i];
    const double length = delta.norm();
    FLINQ_THROW_UNLESS(length >= kMinSegmentLength, "polyline segment "
                                                        << i << " (vertex " << i << " to " << i + 1
                                                        << ") has length " << length
                                                        << ", shorter than " << kMinSegmentLength);
    directions_.push_back(delta / length);
    cumulative_.push_back(cumulative_.back() + length);
  }
}

int Polyline2::SegmentAt(double s) const {
  const int last = num_segments() - 1;
  if (!(s > 0.0)) return 0;
  if (s >= length()) return last;
  // First vertex strictly beyond s; the segment starts at the vertex before it, so an exact
  // vertex arc length selects the segment that starts there.
  const auto it = std::upper_bound(cumulative_.begin(), cumulative_.end(), s);
  const int index = static_cast<int>(it - cumulative_.begin()) - 1;
  return std::clamp(index, 0, last);
}

Point2 Polyline2::PointAt(double s) const {
  const int i = SegmentAt(s);
  return vertices_[i] + (s - cumulative_[i]) * directions_[i];
}

Point2 Polyline2::TangentAt(double s) const { return directions_[SegmentAt(s)]; }

PolylineProjection Polyline2::Project(const Point2& q) const {
  ProjectionCache& cache = projection_cache;
  for (int e = 0; e < ProjectionCache::kEntries; ++e) {
    if (cache.id[e] == id_ && SameBits(cache.query[e], q)) return cache.result[e];
  }
  const int e = cache.next;
  cache.next = (e + 1) % ProjectionCache::kEntries;
  cache.id[e] = id_;
  std::memcpy(cache.query[e], q.data(), 16);
  cache.result[e] = ProjectAllSegments(q);
  return cache.result[e];
}

PolylineProjection Polyline2::ProjectAllSegments(const Point2& q) const {
  PolylineProjection best;
  best.distance = std::numeric_limits<double>::infinity();
  for (int i = 0; i < num_segments(); ++i) {
    const Point2& start = vertices_[i];
    const Point2& d = directions_[i];
    const double segment_length = cumulative_[i + 1] - cumulative_[i];
    const Point2 r = q - start;
    const double along = r.dot(d);
    const double clamped = std::clamp(along, 0.0, segment_length);
    // Use the stored vertex when clamped, so that neighbouring segments produce bit-identical
    // distances to their shared vertex and the tie goes to the lower index.
    Point2 closest;
    if (along <= 0.0) {
      closest = start;
    } else if (along >= segment_length) {
      closest = vertices_[i + 1];
    } else {
      closest = start + along * d;
    }
    const double distance = (q - closest).norm();
    if (distance < best.distance) {
      best.closest = closest;
      best.distance = distance;
      // Positive to the right of travel: (d_y, −d_x)·r.
      const double cross = r.x() * d.y() - d.x() * r.y();
      best.signed_distance = cross >= 0.0 ? distance : -distance;
      best.arc_length = cumulative_[i] + clamped;
      best.segment = i;
      best.at_vertex = along < 0.0 || along > segment_length;
      best.tangent = d;
    }
  }
  return best;
}

}  // namespace flinq
