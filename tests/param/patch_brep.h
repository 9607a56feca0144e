// Test fixtures: one-face B-reps built in code from triangulated patches (planar squares, thin
// fillet strips, annuli, plates with holes, pipes with a seam curve).
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <vector>

#include "absl/status/statusor.h"
#include "core/brep/brep.h"
#include "core/common/types.h"

namespace shellsmooth::testing {

struct PatchSpec {
  std::vector<Vec3> points;
  std::vector<std::array<int32_t, 3>> triangles;  // consistently oriented
  // Points that are B-rep vertices: each boundary loop is split into one curve between
  // consecutive vertices on it; a loop without vertex becomes one closed curve (and a vertex is
  // added at its first point).
  std::vector<int32_t> vertex_points;
  // Store every loop against the facet orientation (uses reversed, in reverse order).
  bool reverse_loops = false;
};

// One-face Brep (face tag 1; curve tags 1..; vertex tags 1..; point tags = index + 1) whose
// loops are the boundary cycles of the patch (open edges chained), the longest first.
// Errors: a boundary vertex with several outgoing open edges.
absl::StatusOr<Brep> BrepFromPatch(const PatchSpec& spec);

// Structured grid patch over (s, t) ∈ [0,1]²: (nu+1) × (nv+1) points map(s, t), each cell split
// into two triangles (counter-clockwise in (s, t)), vertices at the four corners.
PatchSpec GridPatch(int nu, int nv, const std::function<Vec3(double, double)>& map);

// Same grid with cells removed where `keep(i, j)` is false (cell i ∈ [0,nu), j ∈ [0,nv)).
PatchSpec GridPatchWithHoles(int nu, int nv, const std::function<Vec3(double, double)>& map,
                             const std::function<bool(int, int)>& keep);

// Pipe (cylinder of `radius` along z over [0, length]) with nu facets around and nv along,
// periodic in the angle: loop = [bottom circle, seam, top circle reversed, seam reversed], the
// seam curve (kSeam, index 1) along angle 0 from z = 0 to z = length. Curve indices: 0 bottom
// circle, 1 seam, 2 top circle.
Brep PipeWithSeam(double radius, double length, int nu, int nv);

}  // namespace shellsmooth::testing
