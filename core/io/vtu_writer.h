// VTU writer (docs/formats.md "VTU"): a ShellMesh with per-element quality arrays as a VTK XML
// UnstructuredGrid file (VTK file formats, "XML File Formats"), for ParaView.
//
// File content: one Piece with #N points (Float64 x 3, model units) and #E cells
// (VTK_TRIANGLE = 5, VTK_QUAD = 9; connectivity / offsets Int64, types UInt8; corner order as in
// the mesh).
// - PointData: node_tag (Int64), classification_dim (Int32: -1 none, 0 vertex, 1 curve,
//   2 face), classification_tag (Int32).
// - CellData: face_tag (Int32, element_face), element_tag (Int64), then one Float64 array per
//   VtuCellArray in the given order.
// Encodings: kAscii (inline text; doubles in shortest round-trip form, exact) and
// kBinaryAppended (<AppendedData encoding="raw">, header_type="UInt64", little-endian: each
// array is a UInt64 byte count followed by the raw values).
//
// Errors (InvalidArgumentError, nothing written to `path`): inconsistent mesh arrays, an element
// referencing a node index out of range, a non-finite coordinate, a cell array whose size is not
// #E, an empty / duplicate / reserved (face_tag, element_tag) / non-printable array name, a
// non-finite cell value with kAscii (VTK's ASCII parser cannot read nan/inf; kBinaryAppended
// keeps them). I/O failures: PermissionDeniedError / DataLossError. The file is written to a
// temporary name and renamed, so `path` never holds a partial file.
#pragma once

#include <filesystem>
#include <ostream>
#include <span>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "core/mesh/shell_mesh.h"

namespace shellsmooth {

// One per-element array (#E values), e.g. one quality metric.
struct VtuCellArray {
  std::string name;
  std::vector<double> values;
};

enum class VtuEncoding { kAscii, kBinaryAppended };

// VTK cell type ids used.
inline constexpr int kVtkTriangle = 5;
inline constexpr int kVtkQuad = 9;

absl::Status WriteVtu(const ShellMesh& mesh, std::span<const VtuCellArray> cell_data,
                      const std::filesystem::path& path, VtuEncoding encoding);

// Same content to a stream (binary-safe stream required for kBinaryAppended).
absl::Status WriteVtu(const ShellMesh& mesh, std::span<const VtuCellArray> cell_data,
                      std::ostream& out, VtuEncoding encoding);

}  // namespace shellsmooth
