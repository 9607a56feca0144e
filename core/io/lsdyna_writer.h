// LS-DYNA keyword writer (docs/formats.md): a ShellMesh as `*NODE` and `*ELEMENT_SHELL` — the mesh
// part of a deck, to be included by a master deck that defines the parts, sections and materials.
//
// Output: `*KEYWORD`, `$` header comments, `*NODE` (node order; NID = node tag, X Y Z in 16
// columns, TC = RC = 0), `*ELEMENT_SHELL` (element order; EID = element tag, PID = the element's
// face tag mapped as NastranPropertyIds maps it, N1..N4 with N4 = N3 for a triangle), `*END`.
// Fixed columns: standard format (8-column ids) when every id fits 8 digits, else I10 format
// (`*NODE %`, 10-column ids, up to kMaxLsDynaId). Reals take the most precise text that fits 16
// columns (the shortest exact text when it fits; at least 9 significant digits for any double, at
// least 14 for 1e-4 <= |x| < 1e10).
// Everything is checked before anything is written (CheckMeshForWriting); a rejected mesh
// writes nothing. DataLossError if the stream fails.
#pragma once

#include <cstdint>
#include <ostream>

#include "absl/status/status.h"
#include "core/mesh/shell_mesh.h"

namespace shellsmooth {

inline constexpr int64_t kMaxLsDynaId = 2147483647;  // I10 ids are 32-bit in LS-DYNA

absl::Status WriteLsDyna(const ShellMesh& mesh, std::ostream& out);

}  // namespace shellsmooth
