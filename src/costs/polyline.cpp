// SPDX-License-Identifier: BSD-3-Clause
#include "flinq/costs/polyline.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>
#include <limits>
#include <utility>

#include "flinq/core/check.hpp"

#if defined(__AVX2__) && defined(__FMA__)
#include <immintrin.h>
#define FLINQ_POLYLINE_LANES 1
#endif

namespace flinq {

namespace {
constexpr double kMinSegmentLength = 1e-9;
constexpr int kLaneFields = 7;  // start x, y, direction x, y, length, end x, y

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
  const int groups = (num_segments() + 3) / 4;
  lanes_.assign(static_cast<std::size_t>(groups) * kLaneFields * 4,
                std::numeric_limits<double>::quiet_NaN());
  for (int i = 0; i < num_segments(); ++i) {
    double* group = lanes_.data() + (i / 4) * kLaneFields * 4 + i % 4;
    const double fields[kLaneFields] = {vertices_[i].x(),
                                        vertices_[i].y(),
                                        directions_[i].x(),
                                        directions_[i].y(),
                                        cumulative_[i + 1] - cumulative_[i],
                                        vertices_[i + 1].x(),
                                        vertices_[i + 1].y()};
    for (int f = 0; f < kLaneFields; ++f) group[4 * f] = fields[f];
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

void Polyline2::ProjectOnSegment(int i, const Point2& q, PolylineProjection& best) const {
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

#ifdef FLINQ_POLYLINE_LANES
namespace {
// Keeps the compiler from fusing a product into a following sum: ProjectOnSegment's dot
// products and norms round each product (Eigen's packet product, then the lanes' sum), and
// the distances here must be its bits.
inline __m256d Rounded(__m256d product) {
  asm("" : "+x"(product));
  return product;
}
}  // namespace
#endif

PolylineProjection Polyline2::ProjectAllSegments(const Point2& q) const {
  PolylineProjection best;
  best.distance = std::numeric_limits<double>::infinity();
#ifdef FLINQ_POLYLINE_LANES
  // Four segments' distances per pass, with ProjectOnSegment's operations in its order (the
  // interior point fused, start + along·d, as Eigen's packet code does under FMA), so that
  // the same segment wins; then that segment alone in full. 15-segment lanes: a scalar pass
  // per segment was 10 % of the roundabout's instructions. Below four segments (the
  // overtaking's one) there is no pass to share.
  const int n = num_segments();
  if (n < 4) {
    for (int i = 0; i < n; ++i) ProjectOnSegment(i, q, best);
    return best;
  }
  double distance[4];
  const __m256d qx = _mm256_set1_pd(q.x()), qy = _mm256_set1_pd(q.y()), zero = _mm256_setzero_pd();
  // The pass's distances match ProjectOnSegment's only where the compiler fuses as assumed
  // (gcc does; clang's contraction differs): every segment within kTie of the pass's best is a
  // candidate, and ProjectOnSegment decides among them in index order, as the scalar loop does.
  constexpr double kTie = 1e-9;  // m, far above the passes' rounding differences
  constexpr int kMaxCandidates = 8;
  int candidates[kMaxCandidates];
  int count = 0;
  bool overflow = false;
  double best_distance = best.distance;
  for (int g = 0; 4 * g < n; ++g) {
    const double* lane = lanes_.data() + g * kLaneFields * 4;
    const __m256d sx = _mm256_loadu_pd(lane), sy = _mm256_loadu_pd(lane + 4);
    const __m256d dx = _mm256_loadu_pd(lane + 8), dy = _mm256_loadu_pd(lane + 12);
    const __m256d length = _mm256_loadu_pd(lane + 16);
    const __m256d rx = _mm256_sub_pd(qx, sx), ry = _mm256_sub_pd(qy, sy);
    const __m256d along =
        _mm256_add_pd(Rounded(_mm256_mul_pd(rx, dx)), Rounded(_mm256_mul_pd(ry, dy)));
    __m256d cx = _mm256_fmadd_pd(along, dx, sx), cy = _mm256_fmadd_pd(along, dy, sy);
    const __m256d beyond = _mm256_cmp_pd(along, length, _CMP_GE_OQ);
    cx = _mm256_blendv_pd(cx, _mm256_loadu_pd(lane + 20), beyond);
    cy = _mm256_blendv_pd(cy, _mm256_loadu_pd(lane + 24), beyond);
    const __m256d before = _mm256_cmp_pd(along, zero, _CMP_LE_OQ);
    cx = _mm256_blendv_pd(cx, sx, before);
    cy = _mm256_blendv_pd(cy, sy, before);
    const __m256d ex = _mm256_sub_pd(qx, cx), ey = _mm256_sub_pd(qy, cy);
    _mm256_storeu_pd(distance, _mm256_sqrt_pd(_mm256_add_pd(Rounded(_mm256_mul_pd(ex, ex)),
                                                            Rounded(_mm256_mul_pd(ey, ey)))));
    for (int l = 0; l < 4 && 4 * g + l < n; ++l) {
      if (!(distance[l] <= best_distance + kTie)) continue;
      if (distance[l] < best_distance - kTie) count = 0;  // the earlier ones are out of reach
      if (count == kMaxCandidates) overflow = true;
      if (!overflow) candidates[count++] = 4 * g + l;
      best_distance = std::min(best_distance, distance[l]);
    }
  }
  if (overflow) {
    for (int i = 0; i < n; ++i) ProjectOnSegment(i, q, best);
  } else {
    for (int c = 0; c < count; ++c) ProjectOnSegment(candidates[c], q, best);
  }
#else
  for (int i = 0; i < num_segments(); ++i) ProjectOnSegment(i, q, best);
#endif
  return best;
}

}  // namespace flinq
