// Faceted B-rep from the image of a Gmsh geometry file (paper §3; docs/architecture.md "Data
// model", docs/formats.md "A case: geometry and mesh").
//
// The geometry file (`geometry.msh`, see docs/formats.md "Gmsh MSH 4.1") holds a fine triangulation
// of every surface (3-node triangles, gmsh type 2), 2-node lines (type 1) on every curve, 1-node
// point elements (type 15) on every point, and the `$Entities` topology. Node tags are shared by
// all entities (conforming across faces).
#pragma once

#include <array>
#include <cstdint>
#include <string_view>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/types/span.h"
#include "core/brep/brep.h"
#include "core/brep/msh_document.h"

namespace shellsmooth {

// Builds the faceted B-rep of `geometry`. `source_name` (a file name, "upload", ...) starts
// every error message.
//
// Output (indices are 0-based positions in the Brep arrays, tags those of the file):
// - points: every node of every node block (tag + xyz). A node tag defined twice with the same
//   coordinates is tolerated (one point), with different coordinates it is an error.
// - vertices: one per `$Entities` point, in entity order; `point` is the node of the point's
//   type-15 element, else the node of a node block on the point, else -1 (no node).
// - curves: one per `$Entities` curve, in entity order. The curve's 2-node lines are chained
//   into one polyline from its start point (+p of bounding_points) to its end point (-p);
//   closed curves (start == end) repeat the first point at the end and are walked in the
//   direction of their line elements. Declared curves without lines are kDegenerate with an
//   empty polyline. `faces` lists the faces bounded by the curve (entity order, each once) and
//   `kind` is: kDegenerate (no segments) / kUnused (no face) / kSeam (one face, used twice in
//   its boundary) / kFree (one face) / kManifold (two faces) / kNonManifold (more).
// - faces: one per `$Entities` surface, in entity order: its triangles as facets (file corner
//   order) and its boundary loops. The signed bounding curves (+ along the curve, - against it)
//   are chained end to start into closed cycles: uses connected through shared vertices form
//   one loop (a seam appears in one loop twice, once in each direction, separated by the curves
//   between its two sides); the loop of largest 3D length comes first, the others keep the
//   order of their first use in the file. Uses are oriented by the file's signs;
//   the loop direction is not checked against the facet orientation.
// - vertex_index / curve_index / face_index: tag -> index.
//
// Errors (absl::InvalidArgumentError, message "<source_name>: <entity>: <what>"):
// entities duplicated or referenced by a block / bounding list but not declared; node or
// element blocks on an entity of the wrong dimension or of an unsupported element type
// (quads and higher-order elements are rejected: facets must be 3-node triangles); NaN/Inf
// coordinates; element referencing an undefined node tag or repeating a node; a curve whose
// segments branch (names the node), leave a gap / form several pieces (names a node of a
// loose end), or do not end on its declared points (names the nodes); a face whose bounding
// curves do not close into loops (names the vertex), a curve used more than twice by one face,
// a surface without facets; facets not conforming with the bounding
// curves (names the face and the node tags of an offending edge: an open facet edge that is
// not a segment of a bounding curve, a segment not used exactly once — twice for a seam — by
// the facets, a facet edge used by more than two facets); facets not consistently oriented
// (an interior edge used twice in the same direction; names face and edge node tags).
absl::StatusOr<Brep> BuildBrep(const MshDocument& geometry, std::string_view source_name);

// Building blocks shared with the shell-mesh builder (core/mesh/mesh_builder.h).

// Orders the 2-node segments of one curve into one path of node indices. `start` / `end` are
// the node indices of the curve's start / end vertex (-1 when unknown); start == end >= 0
// declares the curve closed. A closed path repeats its first node at the end and is walked in
// the direction of the segment (as stored) leaving its start node. Empty input -> empty path.
// Errors (InvalidArgumentError) are prefixed with `what` (e.g. "geometry.msh: curve 12") and
// name nodes by `tags[index]`: a branch (node used by 3+ segments), a gap or several pieces
// (a loose end or a disconnected node), a segment from a node to itself, a chain that does not
// start / end on the declared nodes, an open chain on a closed curve and vice versa.
absl::StatusOr<std::vector<int32_t>> ChainCurveSegments(
    absl::Span<const std::array<int32_t, 2>> segments, int32_t start, int32_t end,
    absl::Span<const int64_t> tags, std::string_view what);

// Human-readable name of a gmsh element type ("6-node triangle"), "unknown type" if unknown.
std::string_view GmshElementTypeName(int element_type);

}  // namespace shellsmooth
