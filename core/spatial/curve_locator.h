// Closest-point location on one geometry-edge polyline (paper §4.2, §4.3; docs/algorithms.md §3.6
// step 1) and the arc-length parametrisation the edge smoother uses to keep node order.
//
// A curve is the polyline p_0 .. p_M (model units), M ≥ 1 segments; segment k joins p_k and
// p_{k+1}. A location is (k, τ) with τ ∈ [0, 1]: q = p_k + τ (p_{k+1} − p_k). For a closed curve
// p_M == p_0 (as in BrepCurve::polyline) and (M−1, 1) and (0, 0) are the same point.
//
// Index: an AabbTree of segment boxes (built only for curves of more than kBruteForceSegments
// segments; below that a linear scan is faster). Thread safety: immutable after Create; every
// query is const and may run concurrently from any number of threads.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "absl/status/statusor.h"
#include "core/common/types.h"
#include "core/spatial/aabb_tree.h"

namespace shellsmooth {

// A point on a curve polyline.
struct CurvePoint {
  int32_t segment = -1;  // k, 0 ≤ k < NumSegments()
  double tau = 0.0;      // τ ∈ [0, 1] along segment k
  Vec3 point = Vec3::Zero();
  double distance = 0.0;  // |query − point|, model units
};

class CurveLocator {
 public:
  // Curves with at most this many segments are searched linearly (no tree).
  static constexpr int32_t kBruteForceSegments = 16;
  // Half width (in segments) of the window searched around a hint segment.
  static constexpr int32_t kHintWindow = 4;

  // Builds the locator of the polyline `points` (≥ 2 points, all finite). `closed`: the curve
  // is a loop; the last point must then equal the first (within 1e-12 of the curve length).
  // Errors: InvalidArgumentError naming `curve_tag` for fewer than 2 points, non-finite
  // coordinates, or a closed curve whose ends differ.
  static absl::StatusOr<CurveLocator> Create(std::span<const Vec3> points, bool closed,
                                             int curve_tag = 0);

  int32_t NumSegments() const { return static_cast<int32_t>(points_.size()) - 1; }
  bool closed() const { return closed_; }
  const std::vector<Vec3>& points() const { return points_; }
  // Total length of the polyline (model units).
  double Length() const { return arc_.back(); }

  // The point at (segment, τ); segment is clamped to [0, NumSegments()), τ to [0, 1].
  Vec3 PointAt(int32_t segment, double tau) const;

  // Global closest point of the polyline to x (exact over all segments).
  CurvePoint Closest(const Vec3& x) const;

  // Closest point that stays on the branch of the curve around `hint_segment` (the node's
  // previous segment). Searches the window hint ± kHintWindow (wrapping on closed curves),
  // sliding it along the curve while the window's best lies in its end segment (the node
  // follows its branch however far it moved along it). The result of this local search is
  // kept when its distance d_loc ≤ jump_tolerance; otherwise the global closest point
  // (distance d_glob) replaces it only when d_glob < d_loc − jump_tolerance, i.e. when the
  // local branch is clearly not the closest part of the curve. Pass jump_tolerance of the
  // order of the local element size: a node near the turn of a hairpin then never jumps to the
  // other branch, while a stale hint is still corrected. An out-of-range hint gives Closest(x).
  CurvePoint ClosestNear(const Vec3& x, int32_t hint_segment, double jump_tolerance) const;

  // Arc length from p_0 to (segment, τ), in [0, Length()] (model units).
  double ArcLength(int32_t segment, double tau) const;

  // Inverse of ArcLength: the (segment, τ) at arc length s. Open curve: s is clamped to
  // [0, Length()]; closed curve: s is taken modulo Length(). Zero-length segments are skipped
  // (the result lies on a segment of positive length when the curve has one). The returned
  // `distance` is 0 and `point` is the point at s.
  CurvePoint AtArcLength(double s) const;

 private:
  CurveLocator() = default;
  CurvePoint Finish(const Vec3& x, int32_t segment, double tau) const;
  double SegmentDistanceSq(const Vec3& x, int32_t segment) const;

  std::vector<Vec3> points_;
  std::vector<double> arc_;  // arc_[i] = arc length from p_0 to p_i
  bool closed_ = false;
  AabbTree<3> tree_;  // over segments; empty for short curves
};

}  // namespace shellsmooth
