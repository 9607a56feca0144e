// A shell mesh bound to a prepared geometry (docs/architecture.md "Data model"): where every node
// lies on its entity (curve segment + parameter, facet + barycentric), its uv on every face it
// touches (two on a seam), and per face the patch of elements the face smoother works on.
//
// Seams: a node on a seam curve (or on a vertex at a seam end) has two uv positions on the face
// — one per side of the cut. Each element corner uses the copy on the element's side, chosen
// once at binding time as the copy nearest (in uv) to the element's other corners.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "absl/status/statusor.h"
#include "core/geometry/prepared_geometry.h"
#include "core/mesh/shell_mesh.h"
#include "core/spatial/node_location.h"

namespace shellsmooth {

// A node of a face patch: mesh node `node`, on side `side` (0: the forward use of its seam
// curve, 1: the reversed use; always 0 off seams).
struct PatchNode {
  int32_t node = -1;
  uint8_t side = 0;
};

// The elements of one face in the face's uv space.
struct FaceMeshPatch {
  int32_t face = -1;               // index into Brep::faces
  std::vector<int32_t> elements;   // mesh element indices on this face
  std::vector<PatchNode> nodes;    // patch-local nodes
  // Per element (same order as `elements`): patch-local corner indices, counter-clockwise in
  // uv; [3] = -1 for triangles.
  std::vector<std::array<int32_t, 4>> corners;
  // Per element: true when its corner order was reversed to make it counter-clockwise in uv
  // (the face's facets run against the mesh's element orientation).
  std::vector<bool> reversed;
  // Per patch node: 1 when it may not move in the face stage (on a curve or vertex).
  std::vector<uint8_t> fixed;
  int32_t interior_nodes = 0;  // patch nodes classified on the face
};

// uv of one node on one face: one position, or two on a seam.
struct NodeUv {
  Vec2 uv[2] = {Vec2::Zero(), Vec2::Zero()};
  bool two_sided = false;
};

class MeshBinding {
 public:
  // Locates every node (errors name node, entity and distance — see LocateMeshNodes) and builds
  // the face patches. Errors: an element on a face that is not in the geometry, an element
  // whose corner is not classified on that face or its boundary, elements of one face with
  // inconsistent orientation in uv (named).
  static absl::StatusOr<MeshBinding> Bind(const ShellMesh& mesh,
                                          std::shared_ptr<const PreparedGeometry> geometry,
                                          const LocateOptions& options = {});

  const PreparedGeometry& geometry() const { return *geometry_; }
  const std::vector<NodeLocation>& locations() const { return locations_; }
  std::vector<NodeLocation>& mutable_locations() { return locations_; }
  const std::vector<FaceMeshPatch>& patches() const { return patches_; }  // one per face
  NodeDistanceSummary distance_summary() const { return distances_; }

  // uv of node `node` on face `face` from its current location (both copies on a seam).
  // The node must be classified on the face, or on a curve / vertex of its boundary.
  NodeUv UvOnFace(int32_t node, int32_t face) const;

  // 3D point of a node's current location (on the polyline / facets).
  Vec3 PointOf(int32_t node) const;

 private:
  MeshBinding() = default;

  std::shared_ptr<const PreparedGeometry> geometry_;
  std::vector<NodeLocation> locations_;
  std::vector<FaceMeshPatch> patches_;
  NodeDistanceSummary distances_;
  // Per vertex node and face: the two local vertices of the vertex point on the face.
  struct VertexUvKey {
    int32_t node, face;
    int32_t local[2];
  };
  std::vector<VertexUvKey> vertex_uv_;  // sorted by (node, face)
  // Per face: its curves' uses (indices into FaceParametrization::curve_uses; -1 none) on the
  // forward and the reversed side, sorted by curve — UvOnFace's lookup for curve nodes, a binary
  // search (a linear scan of the uses per call, as FaceParametrization::CurveNode does, costs
  // noticeably on faces with many curves: docs/benchmarks.md "Curve-use lookup").
  struct CurveUseIndex {
    int32_t curve;
    int32_t forward, reversed;
  };
  std::vector<std::vector<CurveUseIndex>> curve_uses_;
};

}  // namespace shellsmooth
