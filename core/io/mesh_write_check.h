// The checks every mesh-file writer runs before writing a byte: consistent arrays, ids unique and
// in the format's range, elements referencing existing distinct nodes, finite coordinates. A
// writer that passes them cannot fail half-way for a reason in the mesh.
#pragma once

#include <cstdint>
#include <string_view>

#include "absl/status/status.h"
#include "core/mesh/shell_mesh.h"

namespace shellsmooth {

// How the format names its ids, and their limit (ids must be in [1, max_id]).
struct IdRules {
  std::string_view writer;      // "Nastran", "LS-DYNA", "Abaqus" (message prefix "<writer> writer: ")
  std::string_view node_id;     // "GRID id", "node id"
  std::string_view element_id;  // "element id"
  int64_t max_id = 0;
};

// InvalidArgumentError naming the node / element (tag and index) that breaks a rule.
absl::Status CheckMeshForWriting(const ShellMesh& mesh, const IdRules& rules);

}  // namespace shellsmooth
