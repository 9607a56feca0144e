#include "server/result_encoding.h"

#include <sstream>
#include <vector>

#include "absl/strings/str_cat.h"
#include "core/common/status_macros.h"
#include "core/io/mesh_files.h"
#include "core/io/msh_writer.h"
#include "core/io/nastran_writer.h"
#include "core/io/vtu_writer.h"
#include "core/mesh/mesh_builder.h"

namespace shellsmooth::server {
namespace {

// Every metric and its 0/1 failing flag per element, `inverted` with a geometry (the layout of
// the CLI's VTU output).
absl::StatusOr<std::vector<VtuCellArray>> QualityCells(const ShellMesh& mesh,
                                                       const Brep* geometry,
                                                       const quality::Thresholds& thresholds) {
  ASSIGN_OR_RETURN(quality::MeshQuality evaluated,
                   quality::EvaluateMesh(mesh, geometry, thresholds));
  std::vector<VtuCellArray> arrays;
  const int32_t n = mesh.NumElements();
  for (quality::Metric m : quality::kAllMetrics) {
    VtuCellArray values{std::string(quality::MetricName(m)), std::vector<double>(n)};
    VtuCellArray failing{"failing_" + std::string(quality::MetricName(m)),
                         std::vector<double>(n)};
    const int i = static_cast<int>(m);
    for (int32_t e = 0; e < n; ++e) {
      const quality::ElementMetrics& em = evaluated.elements[e];
      values.values[e] = em.applies[i] ? em.values[i] : 0.0;
      failing.values[e] =
          em.applies[i] && thresholds.Fails(m, em.values[i], mesh.NumCorners(e)) ? 1.0 : 0.0;
    }
    arrays.push_back(std::move(values));
    arrays.push_back(std::move(failing));
  }
  if (geometry != nullptr) {
    VtuCellArray inverted{"inverted", std::vector<double>(n)};
    for (int32_t e = 0; e < n; ++e) inverted.values[e] = evaluated.elements[e].inverted ? 1 : 0;
    arrays.push_back(std::move(inverted));
  }
  return arrays;
}

}  // namespace

absl::StatusOr<std::string> EncodeResultMesh(const ShellMesh& mesh, v1::FileFormat format,
                                             const Brep* geometry,
                                             const quality::Thresholds& thresholds) {
  switch (format) {
    case v1::FILE_FORMAT_MSH:
      if (mesh.topology.empty()) {
        ShellMesh classified = mesh;
        ClassifyOnElementFaces(classified);
        return WriteMshToString(ShellMeshToMsh(classified));
      }
      return WriteMshToString(ShellMeshToMsh(mesh));
    case v1::FILE_FORMAT_NASTRAN: {
      std::ostringstream out;
      RETURN_IF_ERROR(WriteNastran(mesh, out));
      return std::move(out).str();
    }
    case v1::FILE_FORMAT_VTU: {
      ASSIGN_OR_RETURN(std::vector<VtuCellArray> cells, QualityCells(mesh, geometry, thresholds));
      std::ostringstream out(std::ios::out | std::ios::binary);
      RETURN_IF_ERROR(WriteVtu(mesh, cells, out, VtuEncoding::kBinaryAppended));
      return std::move(out).str();
    }
    default:
      break;
  }
  return absl::InvalidArgumentError(
      absl::StrCat("unsupported result format ", static_cast<int>(format)));
}

}  // namespace shellsmooth::server
