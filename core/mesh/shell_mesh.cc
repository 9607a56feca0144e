#include "core/mesh/shell_mesh.h"

namespace shellsmooth {

bool ShellMesh::BuildNodeIndex(int64_t* duplicate_tag) {
  node_index.clear();
  node_index.reserve(node_tags.size());
  for (int32_t i = 0; i < static_cast<int32_t>(node_tags.size()); ++i) {
    if (!node_index.emplace(node_tags[i], i).second) {
      if (duplicate_tag != nullptr) *duplicate_tag = node_tags[i];
      return false;
    }
  }
  return true;
}

}  // namespace shellsmooth
