// Location of every shell-mesh node on the faceted entity it is classified on (paper §4.2, §4.5;
// docs/architecture.md "Data model", "Classification and location"), with a check that each node
// actually lies on that entity.
//
// Vertex nodes → the vertex; curve nodes → (curve, segment k, τ); face nodes → (face, facet,
// barycentric λ). The distance is always |node − located point| in model units.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "absl/status/statusor.h"
#include "core/brep/brep.h"
#include "core/common/types.h"
#include "core/mesh/shell_mesh.h"
#include "core/spatial/geometry_index.h"

namespace shellsmooth {

struct NodeLocation {
  EntityDim dim = EntityDim::kNone;
  int32_t entity = -1;   // index into Brep::vertices / curves / faces (by dim)
  int32_t segment = -1;  // curve nodes: polyline segment k
  double tau = 0.0;      // curve nodes: τ ∈ [0, 1] on segment k
  int32_t facet = -1;    // face nodes: index into BrepFace::facets
  std::array<double, 3> bary{0.0, 0.0, 0.0};  // face nodes: λ of the facet corners, sum 1
  double distance = 0.0;  // model units
};

struct LocateOptions {
  // A node may lie at most relative_tolerance × (local element size) from its entity. The
  // local element size of a node is the shortest edge of the shell elements that use it; for
  // a node in no shell element, its shortest mesh line; for a node in neither, the mean shell
  // edge length of the whole mesh (the model diagonal if the mesh has no shell element).
  double relative_tolerance = 0.01;
  // The tolerance is never below diagonal_floor × model diagonal (round-off guard for
  // collapsed elements whose shortest edge is ~0).
  double diagonal_floor = 1e-9;
  // Locate nodes with oneTBB (the result does not depend on it).
  bool parallel = true;
};

// Per node: its local element size (as LocateOptions defines it) and location tolerance
// (relative_tolerance × size, never below diagonal_floor × `diagonal`). `mesh` must have
// valid element and line node indices.
struct NodeTolerances {
  std::vector<double> size;       // #N, model units
  std::vector<double> tolerance;  // #N, model units
};
NodeTolerances LocateTolerances(const ShellMesh& mesh, double diagonal,
                                const LocateOptions& options);

// Locations of all nodes of `mesh` (same order as mesh.xyz). `index` must be
// GeometryIndex::Build(brep).
// Errors (InvalidArgumentError), each naming the node by its file tag:
// * mesh arrays of inconsistent sizes, element / line node indices out of range;
// * a node not classified (EntityDim::kNone), classified on an entity tag the geometry lacks,
//   on a degenerate curve or a face without facets; non-finite coordinates;
// * a node farther from its entity than the tolerance, e.g. "mesh node 1234 classified on
//   curve 17 lies 3.2 from it (local element size 10.1, tolerance 0.101)" (the first such node
//   in node order; the message counts the others).
// Also an error when `index` does not match `brep` (different curve / face counts).
absl::StatusOr<std::vector<NodeLocation>> LocateMeshNodes(const ShellMesh& mesh,
                                                          const Brep& brep,
                                                          const GeometryIndex& index,
                                                          const LocateOptions& options = {});

// The worst node distance of a location result (`shellsmooth inspect`: max_node_distance_rel).
struct NodeDistanceSummary {
  double max_distance = 0.0;      // model units
  double max_distance_rel = 0.0;  // max_distance / model diagonal (0 for an empty model)
  int32_t worst_node = -1;        // node index, -1 when there are no nodes
  int64_t worst_node_tag = 0;
  EntityRef worst_entity;  // what the worst node is classified on
};
NodeDistanceSummary SummariseNodeDistances(const ShellMesh& mesh, const Brep& brep,
                                           std::span<const NodeLocation> locations);

}  // namespace shellsmooth
