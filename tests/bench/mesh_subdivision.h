// Scale cases for the benchmarks (shellsmooth-bench --subdivide K): a real case's mesh made 4^K
// times larger, on the same geometry, with work left for the smoother.
//
// SubdivideMesh splits every quad into four (edge midpoints and the centre) and every triangle
// into four (edge midpoints), and every mesh line into two. A new node is put on the geometry:
// the midpoint of an edge that is a mesh line of a curve on that curve (closest point of its
// polyline), any other new node on the element's face (closest point of its facets), classified
// accordingly. Node and element tags of the input are kept; new ones continue after the largest.
// Curve chains, lines and point elements stay consistent (the mesh writes and reads back).
//
// DisplaceMesh then moves every face and curve node (not vertex nodes) deterministically by
// `fraction` of the way towards one of its element neighbours (chosen by a hash of its tag and
// `seed`), puts it back on its entity, and undoes the moves of nodes whose elements would invert,
// so that the result has as many inverted elements as the input (none for the bundled cases).
#pragma once

#include <cstdint>

#include "absl/status/statusor.h"
#include "core/geometry/prepared_geometry.h"
#include "core/mesh/shell_mesh.h"

namespace shellsmooth::bench {

// One level of subdivision (4× the elements). Errors: an element on a face the geometry lacks,
// a mesh line on a curve it lacks (InvalidArgument, naming them).
absl::StatusOr<ShellMesh> SubdivideMesh(const ShellMesh& mesh, const PreparedGeometry& geometry);

// The displacement described above; returns the number of nodes moved.
absl::StatusOr<int64_t> DisplaceMesh(ShellMesh& mesh, const PreparedGeometry& geometry,
                                     double fraction, uint64_t seed);

}  // namespace shellsmooth::bench
