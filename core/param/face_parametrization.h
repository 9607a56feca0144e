// Bijective parametrisation of one faceted B-rep face (paper §3, §4.3, §4.5; docs/algorithms.md
// §5): a uv position per local vertex of the face's triangulation, plus the queries the smoothers
// need (curve nodes → local vertices, uv ↔ xyz inside a facet) and quality figures.
//
// Local vertices: every Brep point used by the face's facets gets one local vertex, except the
// points of a seam curve (CurveKind::kSeam), which are cut apart and get one local vertex per side
// of the seam. uv is in model length units: the boundary polygon is laid out with the 3D lengths of
// the boundary, so uv distances are of the order of 3D distances.
//
// Built by ParametrizeFace() (core/param/parametrize_face.h).
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <vector>

#include "absl/status/statusor.h"
#include "core/brep/brep.h"
#include "core/common/types.h"

namespace shellsmooth {

// Quality of a parametrisation. The per-facet distortion is σ_max / σ_min of the affine map of
// the facet from 3D (its own plane) to uv: 1 for a similarity, ≥ 1 otherwise.
struct ParamQuality {
  bool bijective = false;          // every facet's signed uv area > 0
  double min_facet_uv_area = 0.0;  // smallest signed uv area (model units²)
  int32_t worst_area_facet = -1;   // facet (index into BrepFace::facets) with that area
  double max_distortion = 0.0;     // worst σ_max/σ_min over the facets
  int32_t worst_distortion_facet = -1;
  double mean_distortion = 0.0;    // 3D-area-weighted mean of σ_max/σ_min
  double uv_area = 0.0;            // total uv area of the facets
  double xyz_area = 0.0;           // total 3D area of the facets
};

// The local vertex (or the two, on a seam) of one polyline point of a curve bounding the face.
struct CurveNodeVertices {
  // Local vertex on the side of the curve's forward use (CurveUse::reversed == false) and on the
  // side of its reversed use. A curve used once by the face (all but seams) has one local vertex
  // per polyline point and both fields hold it. For a seam (used once each way) they differ.
  int32_t forward_side = -1;
  int32_t reversed_side = -1;
  bool on_seam() const { return forward_side != reversed_side; }
};

// One use of a curve in a boundary loop of the face, resolved to local vertices.
struct FaceCurveUse {
  int32_t curve = -1;     // index into Brep::curves
  // As in CurveUse, except for a closed non-seam curve, which may be turned to run like the rest
  // of its loop relative to the facets (a closed curve chains in either direction).
  bool reversed = false;
  int32_t loop = -1;      // index into BrepFace::loops
  // Local vertex of every polyline point, in the curve's own polyline order (not the traversal
  // order), one entry per BrepCurve::polyline entry.
  std::vector<int32_t> vertices;
};

struct FaceParametrization {
  int32_t face = -1;  // index into Brep::faces
  int face_tag = 0;

  // #L local vertices: the Brep point (index into Brep::points) of each.
  std::vector<int32_t> points;
  // #L uv positions, model units.
  std::vector<Vec2> uv;
  // Facets of the face re-indexed to local vertices, same order and orientation as
  // BrepFace::facets. Signed uv areas are positive (counter-clockwise in uv).
  std::vector<std::array<int32_t, 3>> facets;
  // True for local vertices on a boundary loop of the face (outer, hole or seam side).
  std::vector<bool> on_boundary;

  // Uses of non-degenerate curves by the face, in loop order (degenerate curves are absent).
  std::vector<FaceCurveUse> curve_uses;

  // How the face was mapped.
  int32_t outer_loop = -1;  // index into BrepFace::loops of the loop laid on the convex polygon
  int num_loops = 0;       // non-empty boundary loops
  int num_holes = 0;       // loops filled with virtual triangles (all but the outer one)
  int num_seams = 0;       // seam curves cut open
  int num_corners = 0;     // corners of the outer boundary polygon used (0-2: circle)
  int bowed_sides = 0;     // polygon sides bent into arcs to make them strictly convex
  ParamQuality quality;

  // The local vertex/vertices of polyline point `polyline_index` (0-based, curve order) of curve
  // `curve` (index into Brep::curves). Errors: NOT_FOUND if the curve does not bound this face,
  // OUT_OF_RANGE if the index is outside the polyline.
  absl::StatusOr<CurveNodeVertices> CurveNode(int curve, int polyline_index) const;

  // True when `curve` bounds this face on both sides (a seam cut open here).
  bool IsSeam(int curve) const;
};

// Signed uv area of local facet `facet` (positive when counter-clockwise).
double FacetUvArea(const FaceParametrization& param, int facet);

// Recomputes `param.quality` from the uv and the 3D points of `brep`.
ParamQuality ComputeParamQuality(const FaceParametrization& param, const Brep& brep);

// 3D point of barycentric coordinates `barycentric` (λ0, λ1, λ2; sum 1) in facet `facet` (index
// into param.facets / BrepFace::facets): x = Σ λ_i X_i (paper §4.5, map back).
Vec3 UvToXyz(const FaceParametrization& param, const Brep& brep, int facet,
             const Vec3& barycentric);

// Barycentric coordinates of uv point `uv` with respect to the uv triangle of facet `facet`.
// Outside the triangle some coordinates are negative. A degenerate uv triangle gives NaN.
Vec3 UvBarycentric(const FaceParametrization& param, int facet, const Vec2& uv);

struct UvLocation {
  int32_t facet = -1;  // index into param.facets
  Vec3 barycentric = Vec3::Zero();
  bool inside = false;  // false: `uv` is outside all facets and this is the nearest one
};

// Facet containing `uv` by a linear scan over all facets (for tests and tiny faces; the spatial
// index of core/spatial is the fast path). A point outside every facet returns the facet whose
// clamped barycentric point is nearest in uv, with the clamped coordinates. nullopt when the face
// has no facets.
std::optional<UvLocation> LocateUvBruteForce(const FaceParametrization& param, const Vec2& uv);

}  // namespace shellsmooth
