// Shell mesh from the image of a Gmsh mesh file, its check against the faceted B-rep, and the way
// back to an MSH document for writing (docs/architecture.md "Data model", docs/formats.md).
#pragma once

#include <string_view>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "core/brep/brep.h"
#include "core/brep/msh_document.h"
#include "core/mesh/shell_mesh.h"

namespace shellsmooth {

// Builds the shell mesh of `mesh` (a `mesh.msh` image). `source_name` starts every error.
//
// Output: topology = the document's $Entities; nodes in block order with classification
// (block dim, block tag) and node_index filled; shell elements = 3-node triangles (gmsh
// type 2) and 4-node quads (type 3) in block order, element_face = the block's surface tag;
// lines (type 1, on curves) and points (type 15, on points) kept as they are; curve_chains:
// one per curve that has line elements, in $Entities order, its mesh nodes ordered from the
// node on its start point to the node on its end point (closed curves: from the node on their
// point, in the direction of their line elements, that node repeated at the end).
// Parametric node coordinates are not kept.
//
// Errors (InvalidArgumentError "<source_name>: ..."): an entity duplicated in $Entities or
// used by a block but not declared; non-finite coordinates; a duplicate node tag; a duplicate
// element tag; an element referencing an undefined node or repeating a node; an element type
// other than 1, 2, 3, 15 ("element 123 has gmsh type 9 (6-node triangle); only 3-node
// triangles and 4-node quads are supported"); shell elements on a non-surface entity, lines on
// a non-curve, points on a non-point; nodes on volumes; no shell elements at all; a curve
// whose lines do not form one chain from its start point's node to its end point's node, or
// whose interior chain nodes are not classified on the curve; a node classified on a curve
// that is not an interior node of the curve's chain (so every curve node is in exactly one
// chain).
absl::StatusOr<ShellMesh> BuildShellMesh(const MshDocument& mesh, std::string_view source_name);

// Checks that `mesh` lives on `brep`: every node classification entity, element face, line
// curve and point vertex exists in the geometry; every mesh node classified on a vertex lies
// on the vertex's geometry point (distance <= 1e-9 x brep.Diagonal()). The first violation is
// returned as InvalidArgumentError naming the node / element, the entity and the distance.
absl::Status CheckMeshAgainstBrep(const ShellMesh& mesh, const Brep& brep);

// The MSH document of `mesh` for writing: the same $Entities; one node block per
// classification entity in the order of first appearance in `mesh` (nodes keep their order
// and tags; unclassified nodes go into the block of the surface of the first element using
// them, or, when no element uses them, of the first surface entity); element blocks per
// (entity, type): points (15), then lines (1), then triangles (2) and quads (3) per surface,
// each group in the order of first appearance; element tags preserved. Reading the output
// back with BuildShellMesh gives the same node tags, element tags, classification and
// connectivity as `mesh`.
MshDocument ShellMeshToMsh(const ShellMesh& mesh);

}  // namespace shellsmooth
