// Loading a test case: its mesh and its prepared geometry, read from the case folder
// (tests/data/<case>/ or SHELLSMOOTH_DATA_DIR). The one loader the tests on real cases share.
#pragma once

#include <filesystem>
#include <memory>
#include <utility>

#include "absl/status/statusor.h"
#include "core/geometry/prepared_geometry.h"
#include "core/io/mesh_files.h"
#include "core/mesh/shell_mesh.h"
#include "tests/common/test_data.h"

namespace shellsmooth::testing {

struct LoadedCase {
  ShellMesh mesh;
  std::shared_ptr<const PreparedGeometry> geometry;
};

// The case in `dir` read and its geometry prepared; the first reading or preparation error.
inline absl::StatusOr<LoadedCase> LoadCase(const std::filesystem::path& dir) {
  absl::StatusOr<Brep> brep = ReadGeometryFile(CaseGeometry(dir));
  if (!brep.ok()) return brep.status();
  absl::StatusOr<ShellMesh> mesh = ReadMeshFile(CaseMesh(dir));
  if (!mesh.ok()) return mesh.status();
  absl::StatusOr<std::shared_ptr<const PreparedGeometry>> geometry =
      PrepareGeometry(*std::move(brep));
  if (!geometry.ok()) return geometry.status();
  return LoadedCase{*std::move(mesh), *std::move(geometry)};
}

}  // namespace shellsmooth::testing
