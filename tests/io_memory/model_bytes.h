// The size of a decoded model, bytes: what its arrays hold (size × element size, not capacity),
// the yardstick of the memory tests ("peak at most C times the decoded model").
#pragma once

#include <cstdint>
#include <utility>

#include "core/brep/msh_document.h"
#include "core/mesh/shell_mesh.h"

namespace shellsmooth::testing {

template <typename V>
int64_t ArrayBytes(const V& v) {
  return static_cast<int64_t>(v.size() * sizeof(typename V::value_type));
}

inline int64_t ModelBytes(const ShellMesh& mesh) {
  return ArrayBytes(mesh.node_tags) + ArrayBytes(mesh.xyz) + ArrayBytes(mesh.classification) +
         ArrayBytes(mesh.element_tags) + ArrayBytes(mesh.element_nodes) +
         ArrayBytes(mesh.element_face) + ArrayBytes(mesh.lines) + ArrayBytes(mesh.points) +
         static_cast<int64_t>(mesh.node_index.size() *
                              (sizeof(std::pair<int64_t, int32_t>) + 1));
}

inline int64_t ModelBytes(const MshDocument& doc) {
  int64_t bytes = ArrayBytes(doc.entities.points) + ArrayBytes(doc.entities.curves) +
                  ArrayBytes(doc.entities.surfaces) + ArrayBytes(doc.node_blocks) +
                  ArrayBytes(doc.element_blocks) + ArrayBytes(doc.physical_names);
  for (const MshNodeBlock& b : doc.node_blocks) {
    bytes += ArrayBytes(b.tags) + ArrayBytes(b.xyz) + ArrayBytes(b.uv);
  }
  for (const MshElementBlock& b : doc.element_blocks) {
    bytes += ArrayBytes(b.tags) + ArrayBytes(b.node_tags);
  }
  for (const MshSurfaceParametrization& p : doc.surface_parametrizations) {
    bytes += ArrayBytes(p.xyz) + ArrayBytes(p.uv) + ArrayBytes(p.curvature_max) +
             ArrayBytes(p.curvature_min) + ArrayBytes(p.triangles);
  }
  return bytes;
}

}  // namespace shellsmooth::testing
