// Classification of an unclassified shell mesh (Nastran bulk data carries none) by projecting
// its nodes on the faceted geometry (docs/formats.md "Nastran bulk data", "Classification"): each
// node goes onto a vertex, a curve or a face within a tolerance, and the nodes that lie on none
// are named.
//
// A node is put on the lowest-dimensional entity it lies on, within its LocateTolerances
// tolerance (relative_tolerance × the shortest edge of its shell elements, never below
// diagonal_floor × the model diagonal — the rule MeshBinding applies to classified meshes):
//   a B-rep vertex point within the tolerance → that vertex; otherwise
//   a curve polyline within the tolerance → the nearest such curve; otherwise
//   face facets within the tolerance → the nearest such face.
// An element goes on the face of its face nodes (they must agree); an element with only curve
// and vertex corners goes on the face that bounds all of them (the nearest to its centroid when
// several do). Curve node chains (ShellMesh::curve_chains, which the edge stage smooths) are
// ordered by arc length along each curve, from its start vertex's node to its end vertex's.
// The mesh's topology becomes the geometry's.
//
// Contract: only for a mesh in which no node is classified (every classification kNone);
// element_face (Nastran: the PID) is overwritten with face tags — callers that write the mesh
// back keep the input's element_face and classification (SmoothMesh does).
#pragma once

#include <cstdint>
#include <vector>

#include "absl/status/statusor.h"
#include "core/geometry/prepared_geometry.h"
#include "core/mesh/shell_mesh.h"
#include "core/spatial/node_location.h"

namespace shellsmooth {

struct ProjectionClassification {
  int32_t vertex_nodes = 0;
  int32_t curve_nodes = 0;
  int32_t face_nodes = 0;
  double max_distance = 0.0;  // largest node–entity distance accepted, model units
};

// True when no node of `mesh` is classified (a format without classification).
bool IsUnclassified(const ShellMesh& mesh);

// Classifies every node and element of `mesh` on `geometry` (see above), in place.
// Errors (InvalidArgumentError; `mesh` is then unchanged): a node already classified; nodes
// farther than their tolerance from every entity — "mesh node 12 lies 3.1 from the nearest
// geometry (face 7; local element size 10.2, tolerance 0.102); 4 more node(s) cannot be
// classified"; an element whose face nodes lie on different faces, or whose corners no single
// face bounds (named by element tag); consecutive nodes along a curve not joined by an element
// edge (named by node tags).
absl::StatusOr<ProjectionClassification> ClassifyByProjection(ShellMesh& mesh,
                                                              const PreparedGeometry& geometry,
                                                              const LocateOptions& options = {});

}  // namespace shellsmooth
