// Abaqus input writer (docs/formats.md): a ShellMesh as `*NODE` and `*ELEMENT` — the mesh part
// of an input file, to be included by a model that defines sections and materials.
//
// Output: `*HEADING` with a summary, `*NODE` (node order; label = node tag; x, y, z in the
// shortest text that reads back exactly), then one `*ELEMENT, TYPE=S4R` / `TYPE=S3R` block per
// run of consecutive elements with the same corner count and face tag, with `ELSET=PID<p>`
// (p = the face tag mapped as NastranPropertyIds maps it), labels = element tags. Element order
// is kept. Labels must be in [1, kMaxAbaqusId]. Everything is checked before anything is written
// (CheckMeshForWriting); a rejected mesh writes nothing. DataLossError if the stream fails.
#pragma once

#include <cstdint>
#include <ostream>

#include "absl/status/status.h"
#include "core/mesh/shell_mesh.h"

namespace shellsmooth {

inline constexpr int64_t kMaxAbaqusId = 2147483647;

absl::Status WriteAbaqus(const ShellMesh& mesh, std::ostream& out);

}  // namespace shellsmooth
