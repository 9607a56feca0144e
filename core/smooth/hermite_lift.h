// Cubic Hermite lift of points on a faceted geometry-edge polyline onto the inferred smooth
// curve (paper §4.2 last paragraph; docs/algorithms.md §3.6 step 2 and §6.9, after the last
// iteration).
//
// Curve: on segment k (vertices p_k, p_{k+1}, chord length ℓ_k), τ ∈ [0, 1],
//     H_k(τ) = h00 p_k + h10 ℓ_k D_k⁺ + h01 p_{k+1} + h11 ℓ_k D_{k+1}⁻,
//     h00 = 2τ³−3τ²+1, h10 = τ³−2τ²+τ, h01 = −2τ³+3τ², h11 = τ³−τ²,
// where D are derivatives with respect to chord length (|D| ≈ 1) at the segment's two ends.
// H_k(0) = p_k and H_k(1) = p_{k+1}: polyline vertices are reproduced exactly.
//
// Tangent choice (from the adjacent segments only), with δ_k = (p_{k+1} − p_k)/ℓ_k:
//  * smooth interior vertex k: Bessel tangent, the derivative at p_k of the parabola through
//    p_{k−1}, p_k, p_{k+1} in the chord-length parameter,
//        D_k = (ℓ_k δ_{k−1} + ℓ_{k−1} δ_k)/(ℓ_{k−1} + ℓ_k),
//    used on both sides (the curve is C¹ there). Exact for straight polylines; second-order
//    accurate tangents, so the lifted curve is third-order accurate in the segment length.
//  * end vertex of an open polyline, or a corner (interior angle p_{k−1}–p_k–p_{k+1} below
//    corner_angle_deg): one-sided on each side, the derivative at the vertex of the parabola
//    through the vertex and the next two vertices on that side,
//        D_k⁺ = δ_k + ℓ_k (δ_k − δ_{k+1})/(ℓ_k + ℓ_{k+1}),
//    mirrored for D_k⁻; when that parabola would reach across another corner or past an end,
//    the segment's own chord direction δ is used (a segment between two corners stays
//    straight).
// Note: exact reproduction of a cubic is not possible with tangents taken from the adjacent
// segments alone (three points determine only a parabola); the tests check the convergence
// order instead.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "absl/status/statusor.h"
#include "core/common/types.h"

namespace shellsmooth {

struct HermiteLiftOptions {
  // A vertex whose interior angle (180° = straight) is below this is a corner (degrees).
  double corner_angle_deg = 120.0;
  // Samples per segment for MaxDeviationFromPolyline().
  int deviation_samples = 16;
};

// A point on a polyline: segment index k (vertices k, k+1) and parameter τ ∈ [0, 1].
struct PolylineLocation {
  int32_t segment = 0;
  double tau = 0.0;
};

struct HermiteDeviation {
  double max_deviation = 0.0;  // max_τ |H_k(τ) − linear_k(τ)| over all segments, model units
  int32_t segment = -1;        // where it occurs (-1 when the polyline has no curvature)
};

class HermiteCurve {
 public:
  // polyline: #M ≥ 2 vertices (model units) in order; closed: the polyline is a loop given
  // with its first vertex repeated at the end (B-rep convention, M ≥ 4). Errors
  // (InvalidArgument): fewer than 2 vertices, non-finite vertices, zero-length segments (naming
  // the segment), a closed polyline whose ends differ, bad options.
  static absl::StatusOr<HermiteCurve> Create(std::span<const Vec3> polyline, bool closed,
                                             const HermiteLiftOptions& options = {});

  // The lifted point H_k(τ). Errors: segment out of range, τ outside [0, 1] (beyond a 1e-9
  // tolerance; clamped within it) or not finite.
  absl::StatusOr<Vec3> Lift(PolylineLocation location) const;

  // H_k(τ) without checks (segment must be valid, τ in [0, 1]).
  Vec3 Evaluate(int32_t segment, double tau) const;

  // Largest distance between the Hermite curve and the polyline (sampled), for reporting.
  HermiteDeviation MaxDeviationFromPolyline() const;

  int32_t num_segments() const { return static_cast<int32_t>(points_.size()) - 1; }
  // Derivatives (chord-length parameter) at the start / end of segment k.
  const Vec3& start_derivative(int32_t k) const { return d_start_[static_cast<size_t>(k)]; }
  const Vec3& end_derivative(int32_t k) const { return d_end_[static_cast<size_t>(k)]; }
  // Whether vertex k (0 ≤ k < M) was treated as a corner.
  bool is_corner(int32_t k) const { return corner_[static_cast<size_t>(k)] != 0; }

 private:
  HermiteCurve() = default;

  std::vector<Vec3> points_;     // #M
  std::vector<double> length_;   // #M−1 segment lengths
  std::vector<Vec3> d_start_;    // #M−1
  std::vector<Vec3> d_end_;      // #M−1
  std::vector<uint8_t> corner_;  // #M (ends of an open polyline count as corners)
  int deviation_samples_ = 16;
};

// One-shot: HermiteCurve::Create(polyline, closed, options) then Lift(location).
absl::StatusOr<Vec3> HermiteLift(std::span<const Vec3> polyline, bool closed,
                                 PolylineLocation location, const HermiteLiftOptions& options = {});

}  // namespace shellsmooth
