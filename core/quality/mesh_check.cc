#include "core/quality/mesh_check.h"

#include "absl/strings/str_format.h"
#include "core/mesh/shell_mesh.h"

namespace shellsmooth::quality {

absl::Status CheckMeshElements(const ShellMesh& mesh) {
  const size_t num_elements = mesh.element_nodes.size();
  if (mesh.element_tags.size() != num_elements || mesh.element_face.size() != num_elements) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "mesh has %d elements but %d element tags and %d element face tags", num_elements,
        mesh.element_tags.size(), mesh.element_face.size()));
  }
  if (mesh.node_tags.size() != mesh.xyz.size()) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "mesh has %d node coordinates but %d node tags", mesh.xyz.size(), mesh.node_tags.size()));
  }
  const int64_t num_nodes = static_cast<int64_t>(mesh.xyz.size());
  for (size_t e = 0; e < num_elements; ++e) {
    const std::array<int32_t, 4>& nodes = mesh.element_nodes[e];
    const int corners = ShellMesh::IsQuad(nodes) ? 4 : 3;
    for (int k = 0; k < corners; ++k) {
      const int32_t node = nodes[k];
      if (node < 0 || node >= num_nodes) {
        return absl::InvalidArgumentError(
            absl::StrFormat("element %d: corner %d has node index %d, out of range [0, %d)",
                            mesh.element_tags[e], k, node, num_nodes));
      }
      if (!mesh.xyz[node].allFinite()) {
        return absl::InvalidArgumentError(
            absl::StrFormat("element %d: corner node %d has non-finite coordinates",
                            mesh.element_tags[e], mesh.node_tags[node]));
      }
    }
  }
  return absl::OkStatus();
}

}  // namespace shellsmooth::quality
