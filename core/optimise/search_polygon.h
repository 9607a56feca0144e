// The search space of a face node (paper Algorithm 3; docs/algorithms.md §4.3): the one-ring
// projected onto the node's tangent plane, as a fan of triangles around the node at uv = (0, 0).
// Gives the exact feasible λ-interval of a line (for Powell) and the inverse map uv → 3D
// (barycentric in the containing fan triangle).
#pragma once

#include <array>
#include <optional>
#include <utility>
#include <vector>

#include "core/common/types.h"

namespace shellsmooth::optimise {

class SearchPolygon {
 public:
  // Adds the fan triangle (centre, a, b): uv of a and b and their 3D points. The centre is uv
  // (0, 0) at `centre_xyz` (set with SetCentre). The boundary of the polygon is the union of
  // the segments a–b.
  void SetCentre(const Vec3& centre_xyz) { centre_ = centre_xyz; }
  void AddTriangle(const Vec2& a_uv, const Vec3& a_xyz, const Vec2& b_uv, const Vec3& b_xyz);
  void Clear() { tris_.clear(); }
  int NumTriangles() const { return static_cast<int>(tris_.size()); }

  // λ-interval of p + λ d up to the first boundary segment hit on each side, shrunk by
  // `shrink` (e.g. 0.98); (0, 0) on a side without a hit or for d = 0.
  std::pair<double, double> LineInterval(const Vec2& p, const Vec2& d, double shrink = 0.98) const;

  // 3D point of uv: barycentric interpolation in the first fan triangle containing uv (with a
  // relative tolerance of 1e-9); nullopt when no triangle contains it.
  std::optional<Vec3> Map(const Vec2& uv) const;

 private:
  struct Tri {
    Vec2 a, b;
    Vec3 xa, xb;
  };
  Vec3 centre_ = Vec3::Zero();
  std::vector<Tri> tris_;
};

}  // namespace shellsmooth::optimise
