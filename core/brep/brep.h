// Faceted B-rep geometry (paper §3; docs/architecture.md "Data model"): vertices, curves as ordered
// polylines of facet points, faces as triangulations of facet points, with the topology that links
// them.
//
// Built from a Gmsh geometry file by BuildBrep() (core/brep/brep_builder.h). Indices below are
// 0-based positions in the arrays of this struct, never file tags; tags are kept alongside.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "absl/container/flat_hash_map.h"
#include "core/brep/topology.h"
#include "core/common/types.h"

namespace shellsmooth {

// How a curve is used by the faces it bounds (docs/architecture.md "Data model").
enum class CurveKind : int8_t {
  kDegenerate,   // declared but without segments (collapsed edge of a cone / B-spline face)
  kFree,         // bounds one face once
  kManifold,     // bounds two faces
  kSeam,         // bounds the same face on both sides (appears twice in its boundary)
  kNonManifold,  // bounds more than two faces
  kUnused,       // bounds no face (a wire)
};

struct BrepVertex {
  int tag = 0;
  int32_t point = -1;  // index into Brep::points
};

struct BrepCurve {
  int tag = 0;
  // Facet point indices in order from the start vertex to the end vertex. For a closed curve
  // the first and last entries are the same point. Empty for a degenerate curve.
  std::vector<int32_t> polyline;
  int start_vertex = -1;  // index into Brep::vertices, -1 if none
  int end_vertex = -1;
  bool closed = false;
  CurveKind kind = CurveKind::kUnused;
  // Indices into Brep::faces of the faces this curve bounds, each once (a seam lists its face
  // once; see `kind`).
  std::vector<int32_t> faces;
};

// One oriented use of a curve in a face boundary loop.
struct CurveUse {
  int32_t curve = -1;     // index into Brep::curves
  bool reversed = false;  // true: traversed from end to start
};

struct BrepFace {
  int tag = 0;
  // Facets as triples of indices into Brep::points, consistently oriented (the face normal is
  // (p1 - p0) x (p2 - p0) normalised).
  std::vector<std::array<int32_t, 3>> facets;
  // Closed boundary loops, each a cycle of curve uses that chain end to start. The first loop
  // is the outer one when that can be decided (the longest in 3D). A seam curve appears in one
  // loop twice, once in each direction.
  std::vector<std::vector<CurveUse>> loops;
};

struct Brep {
  Topology topology;  // the `$Entities` of the geometry file

  // Facet points shared by all faces and curves: file node tags and coordinates (model units).
  std::vector<int64_t> point_tags;
  std::vector<Vec3> points;

  std::vector<BrepVertex> vertices;
  std::vector<BrepCurve> curves;
  std::vector<BrepFace> faces;

  // Index into vertices / curves / faces by entity tag, -1 if absent.
  int VertexIndex(int tag) const { return Find(vertex_index, tag); }
  int CurveIndex(int tag) const { return Find(curve_index, tag); }
  int FaceIndex(int tag) const { return Find(face_index, tag); }

  // Diagonal of the bounding box of all points (model units); the model's length scale.
  double Diagonal() const;

  // A B-rep tessellated from a CAD model (core/cad): its facets lie within chordal_deflection of
  // the exact surfaces, and cad_diagonal is the exact model's bounding-box diagonal (model
  // units). Both 0 for a faceted geometry read as such (a Gmsh file).
  double chordal_deflection = 0.0;
  double cad_diagonal = 0.0;

  absl::flat_hash_map<int, int> vertex_index, curve_index, face_index;

 private:
  static int Find(const absl::flat_hash_map<int, int>& map, int tag) {
    auto it = map.find(tag);
    return it == map.end() ? -1 : it->second;
  }
};

}  // namespace shellsmooth
