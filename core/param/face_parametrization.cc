#include "core/param/face_parametrization.h"

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <limits>

#include "absl/strings/str_format.h"

namespace shellsmooth {
namespace {

double Cross2(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }

// Singular values (σ_max, σ_min) of a 2×2 matrix, closed form.
std::pair<double, double> SingularValues2x2(const Eigen::Matrix2d& m) {
  const double e = 0.5 * (m(0, 0) + m(1, 1));
  const double f = 0.5 * (m(0, 0) - m(1, 1));
  const double g = 0.5 * (m(1, 0) + m(0, 1));
  const double h = 0.5 * (m(1, 0) - m(0, 1));
  const double q = std::hypot(e, h);
  const double r = std::hypot(f, g);
  return {q + r, std::abs(q - r)};
}

}  // namespace

absl::StatusOr<CurveNodeVertices> FaceParametrization::CurveNode(int curve,
                                                                 int polyline_index) const {
  CurveNodeVertices result;
  bool found = false;
  for (const FaceCurveUse& use : curve_uses) {
    if (use.curve != curve) continue;
    found = true;
    if (polyline_index < 0 || polyline_index >= static_cast<int>(use.vertices.size())) {
      return absl::OutOfRangeError(absl::StrFormat(
          "polyline point %d of curve index %d is outside its %d points (face tag %d)",
          polyline_index, curve, use.vertices.size(), face_tag));
    }
    const int32_t v = use.vertices[static_cast<size_t>(polyline_index)];
    if (use.reversed) {
      result.reversed_side = v;
    } else {
      result.forward_side = v;
    }
  }
  if (!found) {
    return absl::NotFoundError(absl::StrFormat("curve index %d does not bound face tag %d", curve,
                                               face_tag));
  }
  if (result.forward_side < 0) result.forward_side = result.reversed_side;
  if (result.reversed_side < 0) result.reversed_side = result.forward_side;
  return result;
}

bool FaceParametrization::IsSeam(int curve) const {
  bool forward = false, backward = false;
  for (const FaceCurveUse& use : curve_uses) {
    if (use.curve != curve) continue;
    (use.reversed ? backward : forward) = true;
  }
  return forward && backward;
}

double FacetUvArea(const FaceParametrization& param, int facet) {
  const auto& f = param.facets[static_cast<size_t>(facet)];
  const Vec2& a = param.uv[static_cast<size_t>(f[0])];
  const Vec2& b = param.uv[static_cast<size_t>(f[1])];
  const Vec2& c = param.uv[static_cast<size_t>(f[2])];
  return 0.5 * Cross2(b - a, c - a);
}

ParamQuality ComputeParamQuality(const FaceParametrization& param, const Brep& brep) {
  ParamQuality q;
  q.bijective = !param.facets.empty();
  q.min_facet_uv_area = std::numeric_limits<double>::infinity();
  double weighted = 0.0;
  for (size_t t = 0; t < param.facets.size(); ++t) {
    const auto& f = param.facets[t];
    const double area = FacetUvArea(param, static_cast<int>(t));
    q.uv_area += area;
    if (area < q.min_facet_uv_area) {
      q.min_facet_uv_area = area;
      q.worst_area_facet = static_cast<int32_t>(t);
    }
    if (!(area > 0.0)) q.bijective = false;

    const Vec3& x0 = brep.points[static_cast<size_t>(param.points[static_cast<size_t>(f[0])])];
    const Vec3& x1 = brep.points[static_cast<size_t>(param.points[static_cast<size_t>(f[1])])];
    const Vec3& x2 = brep.points[static_cast<size_t>(param.points[static_cast<size_t>(f[2])])];
    const Vec3 e1 = x1 - x0, e2 = x2 - x0;
    const Vec3 n = e1.cross(e2);
    const double area3 = 0.5 * n.norm();
    q.xyz_area += area3;
    if (!(area3 > 0.0)) continue;  // a degenerate 3D facet has no distortion to report
    // Facet in its own orthonormal frame (a, b): p1 = (|e1|, 0), p2 = (e2·a, e2·b).
    const Vec3 a = e1.normalized();
    const Vec3 b = n.cross(e1).normalized();
    Eigen::Matrix2d p;
    p << e1.norm(), e2.dot(a), 0.0, e2.dot(b);
    Eigen::Matrix2d u;
    u.col(0) = param.uv[static_cast<size_t>(f[1])] - param.uv[static_cast<size_t>(f[0])];
    u.col(1) = param.uv[static_cast<size_t>(f[2])] - param.uv[static_cast<size_t>(f[0])];
    const Eigen::Matrix2d jac = u * p.inverse();
    const auto [smax, smin] = SingularValues2x2(jac);
    const double ratio =
        smin > 0.0 ? smax / smin : std::numeric_limits<double>::infinity();
    if (ratio > q.max_distortion || q.worst_distortion_facet < 0) {
      q.max_distortion = ratio;
      q.worst_distortion_facet = static_cast<int32_t>(t);
    }
    weighted += ratio * area3;
  }
  if (param.facets.empty()) q.min_facet_uv_area = 0.0;
  q.mean_distortion = q.xyz_area > 0.0 ? weighted / q.xyz_area : 0.0;
  return q;
}

Vec3 UvToXyz(const FaceParametrization& param, const Brep& brep, int facet,
             const Vec3& barycentric) {
  const auto& f = param.facets[static_cast<size_t>(facet)];
  Vec3 x = Vec3::Zero();
  for (int k = 0; k < 3; ++k) {
    x += barycentric[k] *
         brep.points[static_cast<size_t>(param.points[static_cast<size_t>(f[static_cast<size_t>(k)])])];
  }
  return x;
}

Vec3 UvBarycentric(const FaceParametrization& param, int facet, const Vec2& uv) {
  const auto& f = param.facets[static_cast<size_t>(facet)];
  const Vec2& a = param.uv[static_cast<size_t>(f[0])];
  const Vec2& b = param.uv[static_cast<size_t>(f[1])];
  const Vec2& c = param.uv[static_cast<size_t>(f[2])];
  const double det = Cross2(b - a, c - a);
  const double l1 = Cross2(uv - a, c - a) / det;
  const double l2 = Cross2(b - a, uv - a) / det;
  return Vec3(1.0 - l1 - l2, l1, l2);
}

std::optional<UvLocation> LocateUvBruteForce(const FaceParametrization& param, const Vec2& uv) {
  if (param.facets.empty()) return std::nullopt;
  UvLocation best;
  double best_dist = std::numeric_limits<double>::infinity();
  for (size_t t = 0; t < param.facets.size(); ++t) {
    const Vec3 lambda = UvBarycentric(param, static_cast<int>(t), uv);
    if (!lambda.allFinite()) continue;
    if (lambda.minCoeff() >= 0.0) {
      return UvLocation{static_cast<int32_t>(t), lambda, true};
    }
    // Nearest point of the triangle: clamp to the closest point on its three edges.
    const auto& f = param.facets[t];
    for (int k = 0; k < 3; ++k) {
      const Vec2& p = param.uv[static_cast<size_t>(f[static_cast<size_t>(k)])];
      const Vec2& r = param.uv[static_cast<size_t>(f[static_cast<size_t>((k + 1) % 3)])];
      const Vec2 d = r - p;
      const double len2 = d.squaredNorm();
      const double s = len2 > 0.0 ? std::clamp((uv - p).dot(d) / len2, 0.0, 1.0) : 0.0;
      const double dist = (p + s * d - uv).squaredNorm();
      if (dist < best_dist) {
        best_dist = dist;
        best.facet = static_cast<int32_t>(t);
        best.barycentric = Vec3::Zero();
        best.barycentric[k] = 1.0 - s;
        best.barycentric[(k + 1) % 3] = s;
        best.inside = false;
      }
    }
  }
  if (best.facet < 0) return std::nullopt;
  return best;
}

}  // namespace shellsmooth
