// Point location in a face's parameter (uv) space (paper §4.5; docs/algorithms.md §5.4): the facet
// of the face's uv triangulation that contains a uv point, with its barycentric coordinates, so
// that the 3D point is Σ λi X_i of the same facet's 3D corners.
//
// Input: one uv triangle per facet (facet f of the face ↔ triangles[f]; seam points simply
// carry different uv in the facets on either side). Either orientation is accepted.
//
// Method: (1) with a hint facet (the node's previous facet), walk across facet edges towards
// the point (at most kMaxWalkSteps steps; facets are adjacent when they share an edge with
// bit-identical uv ends); (2) otherwise, or when the walk leaves the triangulation, an
// AabbTree<2> of facet boxes gives the candidates containing the point; (3) a point inside no
// facet (round-off at the boundary, or outside the domain) gets the closest facet, its
// clamped barycentric coordinates and its uv distance.
//
// Thread safety: immutable after Create; all queries are const and may run concurrently.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "absl/status/statusor.h"
#include "core/common/types.h"
#include "core/spatial/aabb_tree.h"

namespace shellsmooth {

// Location of a uv point.
struct UvPoint {
  int32_t facet = -1;  // index into the face's facets
  std::array<double, 3> bary{1.0, 0.0, 0.0};  // λ of the facet's uv corners, in [0, 1], sum 1
  double distance = 0.0;  // uv distance to the facet (0 when inside)
  bool inside = false;    // the point lies in the facet (barycentric ≥ −kInsideTolerance)
};

class UvLocator {
 public:
  // A point with all λ ≥ −kInsideTolerance counts as inside (then λ is clamped to [0, 1]
  // and renormalised).
  static constexpr double kInsideTolerance = 1e-12;
  static constexpr int kMaxWalkSteps = 32;

  // Errors: InvalidArgumentError naming `face_tag` when there are no triangles or a uv
  // coordinate is not finite. Zero-area uv triangles are accepted (they never contain a
  // point; they can be the closest facet).
  static absl::StatusOr<UvLocator> Create(std::span<const std::array<Vec2, 3>> triangles,
                                          int face_tag = 0);

  // Same from uv points and index triples (facet f = (uv[t[f][0]], uv[t[f][1]], uv[t[f][2]])).
  // Errors as above, plus an index outside [0, uv.size()).
  static absl::StatusOr<UvLocator> Create(std::span<const Vec2> uv,
                                          std::span<const std::array<int32_t, 3>> triangles,
                                          int face_tag = 0);

  int32_t NumFacets() const { return static_cast<int32_t>(corners_.size()); }
  const std::array<Vec2, 3>& Corners(int32_t facet) const { return corners_[facet]; }
  // Facet across the edge opposite corner i of `facet` (-1 on the uv boundary).
  int32_t Neighbour(int32_t facet, int i) const { return neighbours_[facet][i]; }

  // The facet containing uv (or the closest one). `hint_facet` < 0 or out of range: no walk.
  UvPoint Locate(const Vec2& uv, int32_t hint_facet = -1) const;

  // Barycentric coordinates of uv in the plane of facet f (unclamped; may be negative).
  // A zero-area facet returns {NaN, NaN, NaN}.
  std::array<double, 3> Barycentric(int32_t facet, const Vec2& uv) const;

 private:
  UvLocator() = default;
  bool TryInside(int32_t facet, const Vec2& uv, UvPoint* out) const;

  struct Affine {  // (λ1, λ2) = inv * (uv − a)
    double i00 = 0, i01 = 0, i10 = 0, i11 = 0;
    bool valid = false;
  };
  std::vector<std::array<Vec2, 3>> corners_;
  std::vector<Affine> affine_;
  std::vector<std::array<int32_t, 3>> neighbours_;
  AabbTree<2> tree_;
  double pad_ = 0.0;  // box padding for containment candidates (round-off of the uv extent)
};

}  // namespace shellsmooth
