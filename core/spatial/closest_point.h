// Closest-point primitives on segments and triangles (docs/algorithms.md §3.6 step 1, paper
// §4.2/§4.5), shared by the curve, face and uv locators. Templates over the dimension D (2 = uv
// space, 3 = model space); only dot products are used, so the same code serves both.
//
// Robust on degenerate input: a zero-length segment returns τ = 0; a zero-area (collinear or
// collapsed) triangle falls back to the closest of its three edges. Never divides by zero.
#pragma once

#include <array>

#include <Eigen/Core>

namespace shellsmooth {

// Parameter τ ∈ [0, 1] of the point of segment [a, b] closest to p:
// τ = clamp(((p − a)·(b − a)) / |b − a|², 0, 1); τ = 0 when a == b.
template <int D>
double ClosestOnSegment(const Eigen::Matrix<double, D, 1>& p, const Eigen::Matrix<double, D, 1>& a,
                        const Eigen::Matrix<double, D, 1>& b) {
  const Eigen::Matrix<double, D, 1> ab = b - a;
  const double len_sq = ab.squaredNorm();
  if (!(len_sq > 0.0)) return 0.0;
  const double t = (p - a).dot(ab) / len_sq;
  return t < 0.0 ? 0.0 : (t > 1.0 ? 1.0 : t);
}

// Barycentric coordinates (λa, λb, λc), each in [0, 1] and summing to 1, of the point of
// triangle (a, b, c) closest to p (Ericson, Real-Time Collision Detection §5.1.5, region tests).
template <int D>
std::array<double, 3> ClosestOnTriangle(const Eigen::Matrix<double, D, 1>& p,
                                        const Eigen::Matrix<double, D, 1>& a,
                                        const Eigen::Matrix<double, D, 1>& b,
                                        const Eigen::Matrix<double, D, 1>& c) {
  using V = Eigen::Matrix<double, D, 1>;
  const V ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0.0 && d2 <= 0.0) return {1.0, 0.0, 0.0};
  const V bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0.0 && d4 <= d3) return {0.0, 1.0, 0.0};
  const V cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0.0 && d5 <= d6) return {0.0, 0.0, 1.0};
  const double vc = d1 * d4 - d3 * d2;
  const double vb = d5 * d2 - d1 * d6;
  const double va = d3 * d6 - d5 * d4;
  const double denom = va + vb + vc;  // = |ab × ac|², twice the area squared
  // Degenerate triangle (collinear corners): closest of the three edges.
  const double scale = ab.squaredNorm() * ac.squaredNorm();
  if (!(denom > 1e-24 * scale) || !(scale > 0.0)) {
    std::array<double, 3> best{1.0, 0.0, 0.0};
    double best_d = ap.squaredNorm();
    const auto try_edge = [&](const V& e0, const V& e1, int i0, int i1) {
      const double t = ClosestOnSegment<D>(p, e0, e1);
      const double d = (p - (e0 + t * (e1 - e0))).squaredNorm();
      if (d < best_d) {
        best_d = d;
        best = {0.0, 0.0, 0.0};
        best[i0] = 1.0 - t;
        best[i1] = t;
      }
    };
    try_edge(a, b, 0, 1);
    try_edge(b, c, 1, 2);
    try_edge(c, a, 2, 0);
    return best;
  }
  if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) {  // edge ab
    const double v = d1 / (d1 - d3);
    return {1.0 - v, v, 0.0};
  }
  if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) {  // edge ac
    const double w = d2 / (d2 - d6);
    return {1.0 - w, 0.0, w};
  }
  if (va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0) {  // edge bc
    const double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    return {0.0, 1.0 - w, w};
  }
  const double v = vb / denom, w = vc / denom;
  return {1.0 - v - w, v, w};
}

}  // namespace shellsmooth
