#include "core/io/mesh_write_check.h"

#include <cstddef>

#include "absl/container/flat_hash_set.h"
#include "absl/strings/str_format.h"

namespace shellsmooth {

absl::Status CheckMeshForWriting(const ShellMesh& mesh, const IdRules& rules) {
  const std::string_view w = rules.writer;
  const size_t n = mesh.xyz.size();
  if (mesh.node_tags.size() != n) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "%s writer: mesh has %d nodes but %d node tags", w, n, mesh.node_tags.size()));
  }
  const size_t e = mesh.element_nodes.size();
  if (mesh.element_tags.size() != e || mesh.element_face.size() != e) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "%s writer: mesh has %d elements but %d element tags and %d element faces", w, e,
        mesh.element_tags.size(), mesh.element_face.size()));
  }
  absl::flat_hash_set<int64_t> seen;
  seen.reserve(n);
  for (size_t i = 0; i < n; ++i) {
    const int64_t tag = mesh.node_tags[i];
    if (tag < 1 || tag > rules.max_id) {
      return absl::InvalidArgumentError(absl::StrFormat(
          "%s writer: node %d (index %d): %s must be in [1, %d]", w, tag, i, rules.node_id,
          rules.max_id));
    }
    if (!seen.insert(tag).second) {
      return absl::InvalidArgumentError(
          absl::StrFormat("%s writer: duplicate node tag %d (index %d)", w, tag, i));
    }
    if (!mesh.xyz[i].allFinite()) {
      return absl::InvalidArgumentError(
          absl::StrFormat("%s writer: node %d has a non-finite coordinate", w, tag));
    }
  }
  seen.clear();
  for (size_t k = 0; k < e; ++k) {
    const int64_t tag = mesh.element_tags[k];
    if (tag < 1 || tag > rules.max_id) {
      return absl::InvalidArgumentError(absl::StrFormat(
          "%s writer: element %d (index %d): %s must be in [1, %d]", w, tag, k,
          rules.element_id, rules.max_id));
    }
    if (!seen.insert(tag).second) {
      return absl::InvalidArgumentError(
          absl::StrFormat("%s writer: duplicate element tag %d (index %d)", w, tag, k));
    }
    const std::array<int32_t, 4>& nodes = mesh.element_nodes[k];
    const int corners = ShellMesh::IsQuad(nodes) ? 4 : 3;
    for (int c = 0; c < corners; ++c) {
      if (nodes[c] < 0 || static_cast<size_t>(nodes[c]) >= n) {
        return absl::InvalidArgumentError(absl::StrFormat(
            "%s writer: element %d corner %d references node index %d of %d nodes", w, tag,
            c + 1, nodes[c], n));
      }
      for (int j = 0; j < c; ++j) {
        if (nodes[j] == nodes[c]) {
          return absl::InvalidArgumentError(absl::StrFormat(
              "%s writer: element %d repeats node %d (corners %d and %d)", w, tag,
              mesh.node_tags[static_cast<size_t>(nodes[c])], j + 1, c + 1));
        }
      }
    }
  }
  return absl::OkStatus();
}

}  // namespace shellsmooth
