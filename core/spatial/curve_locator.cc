#include "core/spatial/curve_locator.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "absl/status/status.h"
#include "absl/strings/str_format.h"
#include "core/spatial/closest_point.h"

namespace shellsmooth {

absl::StatusOr<CurveLocator> CurveLocator::Create(std::span<const Vec3> points, bool closed,
                                                  int curve_tag) {
  if (points.size() < 2) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "curve %d: a polyline needs at least 2 points, got %d", curve_tag, points.size()));
  }
  CurveLocator loc;
  loc.closed_ = closed;
  loc.points_.assign(points.begin(), points.end());
  loc.arc_.resize(points.size());
  loc.arc_[0] = 0.0;
  for (size_t i = 0; i < points.size(); ++i) {
    if (!points[i].allFinite()) {
      return absl::InvalidArgumentError(absl::StrFormat(
          "curve %d: polyline point %d has non-finite coordinates", curve_tag, i));
    }
    if (i > 0) loc.arc_[i] = loc.arc_[i - 1] + (points[i] - points[i - 1]).norm();
  }
  if (closed) {
    const double gap = (points.back() - points.front()).norm();
    if (gap > 1e-12 * std::max(1.0, loc.Length())) {
      return absl::InvalidArgumentError(absl::StrFormat(
          "curve %d is closed but its polyline ends %g apart (first and last point must "
          "coincide)",
          curve_tag, gap));
    }
  }
  const int32_t m = loc.NumSegments();
  if (m > kBruteForceSegments) {
    std::vector<AabbTree<3>::Box> boxes(m);
    for (int32_t k = 0; k < m; ++k) {
      boxes[k].Extend(loc.points_[k]);
      boxes[k].Extend(loc.points_[k + 1]);
    }
    loc.tree_ = AabbTree<3>(boxes);
  }
  return loc;
}

Vec3 CurveLocator::PointAt(int32_t segment, double tau) const {
  segment = std::clamp(segment, 0, NumSegments() - 1);
  tau = std::clamp(tau, 0.0, 1.0);
  return points_[segment] + tau * (points_[segment + 1] - points_[segment]);
}

double CurveLocator::SegmentDistanceSq(const Vec3& x, int32_t segment) const {
  const Vec3& a = points_[segment];
  const Vec3& b = points_[segment + 1];
  const double t = ClosestOnSegment<3>(x, a, b);
  return (x - (a + t * (b - a))).squaredNorm();
}

CurvePoint CurveLocator::Finish(const Vec3& x, int32_t segment, double tau) const {
  CurvePoint r;
  r.segment = segment;
  r.tau = tau;
  r.point = points_[segment] + tau * (points_[segment + 1] - points_[segment]);
  r.distance = (x - r.point).norm();
  return r;
}

CurvePoint CurveLocator::Closest(const Vec3& x) const {
  const int32_t m = NumSegments();
  int32_t best = 0;
  if (tree_.empty()) {
    double best_sq = SegmentDistanceSq(x, 0);
    for (int32_t k = 1; k < m; ++k) {
      const double d = SegmentDistanceSq(x, k);
      if (d < best_sq) {
        best_sq = d;
        best = k;
      }
    }
  } else {
    const auto [k, d] =
        tree_.Closest(x, [&](int32_t seg) { return SegmentDistanceSq(x, seg); });
    // k < 0 only for a non-finite query point: fall back to segment 0.
    best = k < 0 ? 0 : k;
  }
  return Finish(x, best, ClosestOnSegment<3>(x, points_[best], points_[best + 1]));
}

CurvePoint CurveLocator::ClosestNear(const Vec3& x, int32_t hint_segment,
                                     double jump_tolerance) const {
  const int32_t m = NumSegments();
  if (hint_segment < 0 || hint_segment >= m) return Closest(x);
  const auto wrap = [&](int32_t j) { return ((j % m) + m) % m; };
  // Window [lo, hi] in unwrapped segment numbers (closed curves may leave [0, m)).
  int32_t lo = hint_segment - kHintWindow, hi = hint_segment + kHintWindow;
  if (!closed_) {
    lo = std::max(lo, 0);
    hi = std::min(hi, m - 1);
  } else if (hi - lo + 1 > m) {
    lo = 0;
    hi = m - 1;
  }
  int32_t best_j = lo;
  double best_sq = std::numeric_limits<double>::infinity();
  const auto scan = [&](int32_t from, int32_t to) {
    for (int32_t j = from; j <= to; ++j) {
      const double d = SegmentDistanceSq(x, wrap(j));
      if (d < best_sq) {
        best_sq = d;
        best_j = j;
      }
    }
  };
  scan(lo, hi);
  // Slide the window along the curve while the best lies in an end segment that can grow.
  while (true) {
    const int32_t covered = hi - lo + 1;
    const int32_t room = closed_ ? m - covered : 0;
    if (best_j == hi && (closed_ ? room > 0 : hi < m - 1)) {
      const int32_t to = closed_ ? hi + std::min(kHintWindow, room)
                                 : std::min(hi + kHintWindow, m - 1);
      scan(hi + 1, to);
      hi = to;
    } else if (best_j == lo && (closed_ ? room > 0 : lo > 0)) {
      const int32_t from = closed_ ? lo - std::min(kHintWindow, room)
                                   : std::max(lo - kHintWindow, 0);
      scan(from, lo - 1);
      lo = from;
    } else {
      break;
    }
  }
  const int32_t k = wrap(best_j);
  const CurvePoint local = Finish(x, k, ClosestOnSegment<3>(x, points_[k], points_[k + 1]));
  if (!(local.distance > jump_tolerance)) return local;
  const CurvePoint global = Closest(x);
  return global.distance < local.distance - jump_tolerance ? global : local;
}

double CurveLocator::ArcLength(int32_t segment, double tau) const {
  segment = std::clamp(segment, 0, NumSegments() - 1);
  tau = std::clamp(tau, 0.0, 1.0);
  return arc_[segment] + tau * (arc_[segment + 1] - arc_[segment]);
}

CurvePoint CurveLocator::AtArcLength(double s) const {
  const int32_t m = NumSegments();
  const double length = Length();
  CurvePoint r;
  if (!(length > 0.0) || !std::isfinite(s)) {
    r.segment = 0;
    r.tau = 0.0;
    r.point = points_[0];
    return r;
  }
  if (closed_) {
    s = std::fmod(s, length);
    if (s < 0.0) s += length;
  } else {
    s = std::clamp(s, 0.0, length);
  }
  // Last point index i with arc_[i] <= s, as a segment number in [0, m).
  int32_t k = static_cast<int32_t>(std::upper_bound(arc_.begin(), arc_.end(), s) - arc_.begin()) - 1;
  k = std::clamp(k, 0, m - 1);
  // At the very end (s == length) with trailing zero-length segments, step back.
  while (k > 0 && !(arc_[k + 1] > arc_[k])) --k;
  // Leading zero-length segments (s == 0): step forward.
  while (k < m - 1 && !(arc_[k + 1] > arc_[k])) ++k;
  const double len = arc_[k + 1] - arc_[k];
  r.segment = k;
  r.tau = len > 0.0 ? std::clamp((s - arc_[k]) / len, 0.0, 1.0) : 0.0;
  r.point = points_[k] + r.tau * (points_[k + 1] - points_[k]);
  r.distance = 0.0;
  return r;
}

}  // namespace shellsmooth
