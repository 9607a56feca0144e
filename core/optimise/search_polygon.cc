#include "core/optimise/search_polygon.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace shellsmooth::optimise {

namespace {
double Cross(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }
}  // namespace

void SearchPolygon::AddTriangle(const Vec2& a_uv, const Vec3& a_xyz, const Vec2& b_uv,
                                const Vec3& b_xyz) {
  tris_.push_back({a_uv, b_uv, a_xyz, b_xyz});
}

std::pair<double, double> SearchPolygon::LineInterval(const Vec2& p, const Vec2& d,
                                                      double shrink) const {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  double lmax = kInf, lmin = -kInf;
  for (const Tri& t : tris_) {
    const Vec2 s = t.b - t.a;
    const double den = Cross(d, s);
    if (den == 0.0) continue;
    const Vec2 w = t.a - p;
    const double lambda = Cross(w, s) / den;
    const double mu = Cross(w, d) / den;
    if (mu < -1e-12 || mu > 1.0 + 1e-12) continue;
    if (lambda > 0.0) lmax = std::min(lmax, lambda);
    if (lambda < 0.0) lmin = std::max(lmin, lambda);
  }
  if (lmax == kInf) lmax = 0.0;
  if (lmin == -kInf) lmin = 0.0;
  return {shrink * lmin, shrink * lmax};
}

std::optional<Vec3> SearchPolygon::Map(const Vec2& uv) const {
  for (const Tri& t : tris_) {
    const double area = Cross(t.a, t.b);  // twice the signed area of (0, a, b)
    if (std::abs(area) <= 0.0) continue;
    const double la = Cross(uv, t.b) / area;
    const double lb = Cross(t.a, uv) / area;
    const double l0 = 1.0 - la - lb;
    constexpr double kTol = -1e-9;
    if (la >= kTol && lb >= kTol && l0 >= kTol) return l0 * centre_ + la * t.xa + lb * t.xb;
  }
  return std::nullopt;
}

}  // namespace shellsmooth::optimise
