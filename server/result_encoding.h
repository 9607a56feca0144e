// The result mesh of a job as file bytes in the requested format (MSH 4.1 ASCII, Nastran large
// field, or VTU with every quality metric as cell data — the same arrays the CLI writes,
// core/io/mesh_files.cc).
#pragma once

#include <string>

#include "absl/status/statusor.h"
#include "core/brep/brep.h"
#include "core/mesh/shell_mesh.h"
#include "core/quality/quality_report.h"
#include "shellsmooth/v1/mesh.pb.h"

namespace shellsmooth::server {

// `geometry` (may be null) gives the VTU reference normals and the `inverted` array.
// Errors: INVALID_ARGUMENT for an unsupported format or a mesh the writer rejects.
absl::StatusOr<std::string> EncodeResultMesh(const ShellMesh& mesh, v1::FileFormat format,
                                             const Brep* geometry,
                                             const quality::Thresholds& thresholds);

}  // namespace shellsmooth::server
