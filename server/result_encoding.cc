#include "server/result_encoding.h"

#include <sstream>

#include "absl/strings/str_cat.h"
#include "core/common/status_macros.h"
#include "core/io/mesh_files.h"

namespace shellsmooth::server {

absl::StatusOr<std::string> EncodeResultMesh(const ShellMesh& mesh, v1::FileFormat format,
                                             const Brep* geometry,
                                             const quality::Thresholds& thresholds) {
  MeshFileFormat file_format;
  switch (format) {
    case v1::FILE_FORMAT_MSH: file_format = MeshFileFormat::kMsh; break;
    case v1::FILE_FORMAT_NASTRAN: file_format = MeshFileFormat::kNastran; break;
    case v1::FILE_FORMAT_VTU: file_format = MeshFileFormat::kVtu; break;
    case v1::FILE_FORMAT_LSDYNA: file_format = MeshFileFormat::kLsDyna; break;
    case v1::FILE_FORMAT_ABAQUS: file_format = MeshFileFormat::kAbaqus; break;
    default:
      return absl::InvalidArgumentError(
          absl::StrCat("unsupported result format ", static_cast<int>(format)));
  }
  // The same encoding as the CLI's output files (VTU: the same quality cell arrays).
  WriteMeshOptions options;
  options.geometry = geometry;
  options.thresholds = thresholds;
  std::ostringstream out(std::ios::out | std::ios::binary);
  RETURN_IF_ERROR(WriteMesh(mesh, file_format, out, options));
  return std::move(out).str();
}

}  // namespace shellsmooth::server
