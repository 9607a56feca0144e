// Closest-point location on the facets of one geometry face in model space (paper §4.5;
// docs/algorithms.md §4.3, the face node's return onto its face).
//
// The face is a triangulation: facet f has corners X_f0, X_f1, X_f2 (model units). A location
// is (f, λ) with barycentric λ = (λ0, λ1, λ2), λi ≥ 0, Σλi = 1, point = Σ λi X_fi.
//
// Index: an AabbTree of facet boxes; the corner coordinates are copied into the locator (the
// Brep may be destroyed afterwards). Thread safety: immutable after Create; all queries are
// const and may run concurrently.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "absl/status/statusor.h"
#include "core/common/types.h"
#include "core/spatial/aabb_tree.h"

namespace shellsmooth {

// A point on a face's facets.
struct FacePoint {
  int32_t facet = -1;  // index into the face's facet list (BrepFace::facets)
  std::array<double, 3> bary{1.0, 0.0, 0.0};  // λ of the facet corners, in [0, 1], sum 1
  Vec3 point = Vec3::Zero();
  double distance = 0.0;  // |query − point|, model units
};

class FaceLocator {
 public:
  // Builds the locator of the triangulation `facets` (triples of indices into `points`).
  // Errors: InvalidArgumentError naming `face_tag` when there are no facets, a corner index is
  // out of range or a corner has non-finite coordinates. Degenerate (zero-area) facets are
  // accepted; their closest point is taken on their edges.
  static absl::StatusOr<FaceLocator> Create(std::span<const Vec3> points,
                                            std::span<const std::array<int32_t, 3>> facets,
                                            int face_tag = 0);

  int32_t NumFacets() const { return static_cast<int32_t>(corners_.size()); }
  const std::array<Vec3, 3>& Corners(int32_t facet) const { return corners_[facet]; }

  // The point Σ λi X_fi of facet f.
  Vec3 PointAt(int32_t facet, const std::array<double, 3>& bary) const;

  // Exact closest point of all facets to x (ties: any of the equidistant facets).
  FacePoint Closest(const Vec3& x) const;
  // Same result as Closest(x) (up to ties), faster when x is near `hint_facet` (the node's
  // previous facet): the hint's distance bounds the search from the start. An out-of-range
  // hint is ignored.
  FacePoint Closest(const Vec3& x, int32_t hint_facet) const;

 private:
  FaceLocator() = default;
  double FacetDistanceSq(const Vec3& x, int32_t facet) const;
  FacePoint Finish(const Vec3& x, int32_t facet) const;

  std::vector<std::array<Vec3, 3>> corners_;
  AabbTree<3> tree_;
};

}  // namespace shellsmooth
