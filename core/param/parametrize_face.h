// Bijective parametrisation of faceted B-rep faces (paper §3, §4.5; docs/algorithms.md §5.1): a
// fixed-boundary Tutte / Floater mean-value map onto a convex polygon.
//
// Per face:
//  1. Boundary loops are chained from their curve uses (degenerate curves — fewer than two
//     polyline points — are skipped). A face without a non-empty loop (a closed sphere or torus
//     without curves) is an error naming the face.
//  2. Seams: a curve used twice by one loop (once each way) is cut open — its points get one local
//     vertex per side — so that loop bounds a topological disk. That loop is the outer loop; with
//     no seam the outer loop is the longest one in 3D.
//  3. The outer loop goes onto a convex polygon (core/param/boundary_polygon.h): corners are the
//     starts of curve uses (B-rep vertices) where the 3D turning angle between the incoming and the
//     outgoing boundary segment exceeds `corner_angle_deg`; 4 corners → rectangle with the 3D side
//     lengths (so a pipe maps to circumference × length, with the two sides of its seam on
//     opposite sides u = 0 and u = W), 3 or ≥ 5 → polygon with its corners on a circle, 0–2 →
//     circle of the loop's 3D length. With `choose_polygon`, faces with ≥ 3 corners also try the
//     convex polygon with the corners' turning angles and the sides' lengths, and (≥ 5 corners)
//     the rectangle on the four sharpest convex corners. The system matrix does not depend on
//     the polygon, so all candidates share one factorisation (two right-hand sides each); the
//     bijective one of lowest area-weighted mean distortion is kept (the first, the standard
//     layout, on ties). `num_corners` reports the corners of the polygon used. A polygon side that carries a dividing edge (a facet edge that is not a
//     boundary edge but joins two boundary vertices of that side, which breaks Tutte's guarantee)
//     is bowed outward into a shallow circular arc (`side_sagitta`); other sides stay straight so a
//     planar quadrilateral face maps affinely.
//  4. Other loops (holes; annuli and seamless cylinders have no curve to cut along, and we do not
//     cut) are filled with virtual triangles: a fan from each loop edge to a virtual vertex at the
//     loop's 3D centroid. The filled disk is a triangulated disk with a convex boundary, so the
//     map with positive weights is one-to-one (Tutte/Floater), hence also its real part; the
//     virtual triangles are then dropped. Mesh elements never straddle a cut this way.
//  5. Interior (and hole) vertices: Σ_j w_ij (uv_i − uv_j) = 0 with Floater mean-value weights
//     w_ij = (tan(δ_ij/2) + tan(γ_ij/2)) / |x_i − x_j| from the 3D facet angles (virtual vertices
//     use uniform weights), solved with SuperLU (dgssv with an AMD ordering, see
//     core/param/sparse_solve.h); small systems with Eigen's SparseLU.
//  6. Orientation: uv is mirrored if needed so that every facet is counter-clockwise in uv; the
//     result must be bijective (every signed facet uv area > 0), else an error naming the face
//     and the worst facet.
#pragma once

#include <vector>

#include "absl/status/statusor.h"
#include "core/brep/brep.h"
#include "core/common/cancellation.h"
#include "core/param/face_parametrization.h"

namespace shellsmooth {

enum class ParamWeights {
  kMeanValue,  // Floater mean-value coordinates (default)
  kUniform,    // Tutte barycentric (w_ij = 1)
};

struct ParamOptions {
  // A B-rep vertex on the outer loop is a polygon corner when the boundary turns there by more
  // than this angle in 3D (degrees, between incoming and outgoing segment directions).
  double corner_angle_deg = 30.0;
  // Sagitta of a bowed polygon side, as a fraction of the side's chord.
  double side_sagitta = 0.01;
  // With ≥ 3 corners, also try the polygon from the corners' turning angles and, with ≥ 5, the
  // rectangle on the four sharpest convex corners, and keep the bijective result of lowest mean
  // distortion (false: rectangle / corners on a circle only).
  bool choose_polygon = true;
  ParamWeights weights = ParamWeights::kMeanValue;
  // Systems with fewer unknowns than this are solved with Eigen::SparseLU, larger with SuperLU.
  int superlu_min_unknowns = 300;
  // When false, a non-bijective result is returned (quality.bijective == false) instead of an
  // error — for diagnostics only.
  bool require_bijective = true;
};

// Parametrises face `face_index` (index into brep.faces). Errors: OUT_OF_RANGE for a bad index;
// INVALID_ARGUMENT for a face without facets, a closed face without boundary loop, a loop that
// does not chain, indices out of range, loop points missing from the facets, a face whose facets
// are not a manifold around a seam; UNIMPLEMENTED for seams in several loops; FAILED_PRECONDITION
// (naming the face and facet) for a non-bijective result; INTERNAL when the solver fails.
absl::StatusOr<FaceParametrization> ParametrizeFace(const Brep& brep, int face_index,
                                                    const ParamOptions& options);

// All faces of `brep`, in parallel (oneTBB parallel_for over faces). Returns the first error by
// face index, or CANCELLED when `cancel` is set (polled before each face).
absl::StatusOr<std::vector<FaceParametrization>> ParametrizeAllFaces(
    const Brep& brep, const ParamOptions& options, const CancellationToken* cancel = nullptr);

}  // namespace shellsmooth
