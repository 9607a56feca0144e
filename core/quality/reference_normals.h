// Reference normals of shell elements from the faceted geometry (n_ref of docs/metrics.md §2):
// the normal that decides the signs of distortion and "inverted" when a geometry is given.
//
// For element e on face F (ShellMesh::element_face[e] = F's tag), with centroid c (mean of the
// corners) and radius r: n_ref = the area-weighted mean unit normal of the facets of F
// (Brep::faces[..].facets, oriented (p1−p0)×(p2−p0)) whose centroids lie within distance r of
// c; when there is none, or their area-weighted sum cancels, the unit normal of the facet
// closest to c (point–triangle distance; among facets with non-zero area; ties to the lower
// facet index).
//
// Choice of r (documented contract): the element's "circumradius" is taken as the largest
// distance from the centroid to a corner, i.e. the radius of the smallest centroid-centred
// ball holding the element. It equals the true circumradius for squares, rectangles and
// equilateral triangles and, unlike the triangle circumradius abc/(4·area), stays bounded for
// slivers.
//
// Speed: each face's facet centroids go into a uniform grid (cell ≈ the mean element radius on
// that face, never below the facet size), so a query visits a few cells; faces are indexed and
// elements queried in parallel with oneTBB when available.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <utility>
#include <vector>

#include "absl/container/flat_hash_map.h"
#include "absl/status/statusor.h"
#include "core/common/types.h"
#include "core/quality/metrics.h"

namespace shellsmooth {
struct Brep;
struct ShellMesh;
}  // namespace shellsmooth

namespace shellsmooth::quality {

// Centroid (mean of the corners) and radius (largest centroid–corner distance) of an element.
struct ElementBall {
  Vec3 centre = Vec3::Zero();
  double radius = 0.0;
};
ElementBall ElementBallOf(Corners p);

// Uniform grid over the facet centroids of one B-rep face.
class FacetGrid {
 public:
  // Indexes face `face_index` (0-based into geometry.faces) with cells of edge `cell_size`
  // (model units; raised to the face's facet size and to what keeps the grid addressable).
  // Errors: face index out of range, a face without facets, a facet point index out of range
  // (the messages name the face tag).
  static absl::StatusOr<FacetGrid> Build(const Brep& geometry, int face_index, double cell_size);

  // Unit reference normal at `centre` for a ball of `radius` (see file comment). Zero only when
  // every facet of the face has zero area.
  Vec3 ReferenceNormal(const Vec3& centre, double radius) const;

  int NumFacets() const { return static_cast<int>(centroid_.size()); }
  double CellSize() const { return cell_; }

 private:
  FacetGrid() = default;
  int64_t Key(int64_t ix, int64_t iy, int64_t iz) const {
    return ix + dims_[0] * (iy + dims_[1] * iz);
  }
  // Range [begin, end) into order_ of the cell with key `key` (empty when the cell is empty).
  std::pair<int32_t, int32_t> Cell(int64_t key) const;
  // Index of the facet with non-zero area closest to `p`, -1 if none.
  int32_t Closest(const Vec3& p) const;

  std::vector<Vec3> centroid_;         // per facet
  std::vector<Vec3> weighted_normal_;  // per facet: (p1−p0)×(p2−p0), |·| = 2 × area
  std::vector<std::array<Vec3, 3>> corners_;  // per facet
  double reach_ = 0.0;  // largest centroid–corner distance of a facet
  Vec3 origin_ = Vec3::Zero();         // lower corner of the grid
  double cell_ = 1.0;
  std::array<int64_t, 3> dims_{1, 1, 1};
  std::vector<int32_t> order_;  // facets sorted by cell key
  // Cell ranges into order_: dense grids use start_[key]..start_[key + 1]; sparse grids map the
  // key to a slot s of occupied cells and use start_[s]..start_[s + 1].
  bool dense_ = true;
  std::vector<int32_t> start_;
  absl::flat_hash_map<int64_t, int32_t> slot_;
};

// Squared distance from p to the triangle (a, b, c) (to its closest vertex when degenerate).
double PointTriangleDistanceSquared(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c);

// The facet grids of the faces a mesh uses, built once and queried for any positions of that
// mesh (the grid cell size only affects speed and the order of the normal sum, i.e. the last
// bits of a normal): a smoother that needs the
// normals of its input and of its output builds the grids once. Holds a pointer to the
// geometry, which must outlive it.
class ReferenceNormalIndex {
 public:
  // Errors as ComputeReferenceNormals.
  static absl::StatusOr<ReferenceNormalIndex> Build(const ShellMesh& mesh, const Brep& geometry);

  // n_ref of every element of `mesh`, which must have the elements (count, faces) of the mesh
  // given to Build; positions may differ. Errors (InvalidArgument): another element count or
  // face, a node index out of range.
  absl::StatusOr<std::vector<Vec3>> Compute(const ShellMesh& mesh) const;

 private:
  const Brep* geometry_ = nullptr;
  std::vector<int> face_of_;                   // per element: face index
  std::vector<std::optional<FacetGrid>> grids_;  // per face; empty for unused faces
};

// n_ref of every element of `mesh` (#E unit vectors) from `geometry`.
// Errors (InvalidArgument): an element whose face tag is not a face of the geometry ("element
// <tag>: face tag <F> is not a face of the geometry"), a node index out of range, the geometry
// errors of FacetGrid::Build (with the element that needed the face).
absl::StatusOr<std::vector<Vec3>> ComputeReferenceNormals(const ShellMesh& mesh,
                                                          const Brep& geometry);

}  // namespace shellsmooth::quality
