// Reading and writing mesh and geometry files by extension (docs/formats.md):
//   .msh              Gmsh MSH 4.1 (ASCII or binary in; ASCII out) — keeps tags + classification
//   .bdf .nas .dat    Nastran bulk data (GRID / CTRIA3 / CQUAD4) — no classification
//   .k .key .dyn      LS-DYNA keyword: read as a deck's shell mesh (core/deck), written as
//                     *NODE / *ELEMENT_SHELL — no classification
//   .inp              Abaqus input: read as a deck's shell mesh, written as *NODE / *ELEMENT
//   .vtu              VTK XML unstructured grid (out only), with every quality metric as cell data
// Any of them may carry a final `.gz`: inputs are inflated when their bytes are gzip (whatever
// the name), outputs named `*.gz` are written gzip-compressed.
#pragma once

#include <filesystem>
#include <ostream>
#include <optional>

#include "absl/status/statusor.h"
#include "core/brep/brep.h"
#include "core/mesh/shell_mesh.h"
#include "core/quality/quality_report.h"

namespace shellsmooth {

enum class MeshFileFormat { kMsh, kNastran, kVtu, kLsDyna, kAbaqus };

// The format named by the file's extension (case-insensitive, a final `.gz` skipped); the error
// names the extension.
absl::StatusOr<MeshFileFormat> MeshFileFormatFromPath(const std::filesystem::path& path);

// Reads a shell mesh (.msh, Nastran, LS-DYNA or Abaqus). Errors name the file and line / node /
// element. An LS-DYNA or Abaqus file is read whole as a deck (includes relative to it) and gives
// its shells' corner nodes and elements (core/deck/deck_mesh.h: midside nodes and nodes of no
// shell are not in the mesh; element_face = the part).
absl::StatusOr<ShellMesh> ReadMeshFile(const std::filesystem::path& path);

// Reads a faceted B-rep geometry (.msh only).
absl::StatusOr<Brep> ReadGeometryFile(const std::filesystem::path& path);

struct WriteMeshOptions {
  // Geometry for the VTU quality cell data (reference normals, `inverted`); may be null.
  const Brep* geometry = nullptr;
  quality::Thresholds thresholds;  // VTU: thresholds for the `failing_*` cell arrays
  bool vtu_ascii = false;          // VTU: ASCII instead of raw appended binary
  bool nastran_free_field = false;  // Nastran: free field instead of large field
};

// Writes `mesh` in `format` to a stream (the server encodes results with it; WriteMeshFile
// below wraps it). VTU cell data: every metric, a 0/1 `failing_<metric>` flag per metric, and
// `inverted` when options.geometry is set.
absl::Status WriteMesh(const ShellMesh& mesh, MeshFileFormat format, std::ostream& out,
                       const WriteMeshOptions& options = {});

// Writes `mesh` in the format of the extension, atomically (temporary file + rename): on error
// no partial output is left. A mesh without entities written as .msh gets one surface entity per
// element face tag and its nodes classified on the first face that uses them.
absl::Status WriteMeshFile(const ShellMesh& mesh, const std::filesystem::path& path,
                           const WriteMeshOptions& options = {});

// Gives a mesh without classification (e.g. from Nastran) one surface entity per element face
// tag; each node is classified on the lowest face tag among its elements. No-op when the mesh
// already has entities.
void ClassifyOnElementFaces(ShellMesh& mesh);

}  // namespace shellsmooth
