// Shell mesh (docs/architecture.md "Data model"): nodes classified on B-rep entities, 3-node
// triangles and 4-node quads on faces, plus the 1D/0D elements of the input kept so the mesh can be
// written back unchanged.
//
// Struct of arrays: node i has node_tags[i], xyz[i], classification[i]; element e has
// element_tags[e], element_nodes[e], element_face[e]. Indices are 0-based array positions;
// tags are those of the input file and are preserved on output.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "absl/container/flat_hash_map.h"
#include "core/brep/topology.h"
#include "core/common/types.h"

namespace shellsmooth {

// A mesh line (2-node) on a curve, as in the input file.
struct MeshLine {
  int64_t tag = 0;
  int curve_tag = 0;
  std::array<int32_t, 2> nodes{-1, -1};  // node indices
};

// A mesh point element (1 node) on a vertex, as in the input file.
struct MeshPoint {
  int64_t tag = 0;
  int vertex_tag = 0;
  int32_t node = -1;  // node index
};

// Mesh nodes along one curve, in order from its start vertex to its end vertex (for a closed
// curve the first and last entries are the same node).
struct CurveNodeChain {
  int curve_tag = 0;
  std::vector<int32_t> nodes;
  bool closed = false;
};

struct ShellMesh {
  // Entities copied from the mesh file (empty for formats without classification).
  Topology topology;

  // Nodes (#N).
  std::vector<int64_t> node_tags;
  std::vector<Vec3> xyz;                 // model units
  std::vector<EntityRef> classification;  // (dim, tag) the node lies on; kNone if unknown

  // Shell elements (#E). element_nodes[e][3] == -1 for a triangle. Corner order as in the file.
  std::vector<int64_t> element_tags;
  std::vector<std::array<int32_t, 4>> element_nodes;
  std::vector<int> element_face;  // surface entity tag (Nastran: the PID)

  // 1D / 0D elements kept for write-back.
  std::vector<MeshLine> lines;
  std::vector<MeshPoint> points;

  // Ordered node chains per curve (built from `lines`; see BuildCurveChains).
  std::vector<CurveNodeChain> curve_chains;

  int32_t NumNodes() const { return static_cast<int32_t>(xyz.size()); }
  int32_t NumElements() const { return static_cast<int32_t>(element_nodes.size()); }
  static bool IsQuad(const std::array<int32_t, 4>& nodes) { return nodes[3] >= 0; }
  bool IsQuad(int32_t e) const { return IsQuad(element_nodes[e]); }
  int NumCorners(int32_t e) const { return IsQuad(e) ? 4 : 3; }

  // Node index for a file node tag, -1 if absent. Valid after BuildNodeIndex().
  int32_t NodeIndex(int64_t tag) const {
    auto it = node_index.find(tag);
    return it == node_index.end() ? -1 : it->second;
  }
  // Rebuilds node_index from node_tags. Returns false (and the tag) on a duplicate tag.
  bool BuildNodeIndex(int64_t* duplicate_tag = nullptr);

  absl::flat_hash_map<int64_t, int32_t> node_index;
};

}  // namespace shellsmooth
