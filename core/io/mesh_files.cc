#include "core/io/mesh_files.h"

#include <algorithm>
#include <cctype>
#include <string>
#include <vector>

#include "absl/container/flat_hash_set.h"
#include "absl/strings/str_cat.h"
#include "core/brep/brep_builder.h"
#include "core/common/atomic_file.h"
#include "core/common/input_file.h"
#include "core/common/status_macros.h"
#include "core/deck/deck_mesh.h"
#include "core/deck/deck_reader.h"
#include "core/io/abaqus_writer.h"
#include "core/io/lsdyna_writer.h"
#include "core/io/msh_reader.h"
#include "core/io/msh_writer.h"
#include "core/io/nastran_reader.h"
#include "core/io/nastran_writer.h"
#include "core/io/vtu_writer.h"
#include "core/mesh/mesh_builder.h"

namespace shellsmooth {
namespace {

// The extension that names the format: that of the name without a final `.gz`.
std::string LowerExtension(const std::filesystem::path& path) {
  std::string ext = WithoutGzipSuffix(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

// Cell data for the VTU: every metric, a 0/1 failing flag per metric and `inverted` when a
// geometry is given.
absl::StatusOr<std::vector<VtuCellArray>> QualityCellData(const ShellMesh& mesh,
                                                          const WriteMeshOptions& options) {
  ASSIGN_OR_RETURN(quality::MeshQuality evaluated,
                   quality::EvaluateMesh(mesh, options.geometry, options.thresholds));
  std::vector<VtuCellArray> arrays;
  const int32_t n = mesh.NumElements();
  for (quality::Metric m : quality::kAllMetrics) {
    VtuCellArray values{std::string(quality::MetricName(m)), std::vector<double>(n)};
    VtuCellArray failing{"failing_" + std::string(quality::MetricName(m)),
                         std::vector<double>(n)};
    for (int32_t e = 0; e < n; ++e) {
      const quality::ElementMetrics& em = evaluated.elements[e];
      const int i = static_cast<int>(m);
      // Metrics that do not apply (quad-only metrics on triangles) are written as 0 with
      // failing 0; VTU readers do not all accept NaN.
      values.values[e] = em.applies[i] ? em.values[i] : 0.0;
      failing.values[e] =
          em.applies[i] && options.thresholds.Fails(m, em.values[i], mesh.NumCorners(e)) ? 1.0
                                                                                          : 0.0;
    }
    arrays.push_back(std::move(values));
    arrays.push_back(std::move(failing));
  }
  if (options.geometry != nullptr) {
    VtuCellArray inverted{"inverted", std::vector<double>(n)};
    for (int32_t e = 0; e < n; ++e) inverted.values[e] = evaluated.elements[e].inverted ? 1 : 0;
    arrays.push_back(std::move(inverted));
  }
  return arrays;
}

}  // namespace

absl::StatusOr<MeshFileFormat> MeshFileFormatFromPath(const std::filesystem::path& path) {
  const std::string ext = LowerExtension(path);
  if (ext == ".msh") return MeshFileFormat::kMsh;
  if (ext == ".bdf" || ext == ".nas" || ext == ".dat") return MeshFileFormat::kNastran;
  if (ext == ".vtu") return MeshFileFormat::kVtu;
  if (ext == ".k" || ext == ".key" || ext == ".dyn") return MeshFileFormat::kLsDyna;
  if (ext == ".inp") return MeshFileFormat::kAbaqus;
  return absl::InvalidArgumentError(absl::StrCat(
      path.string(), ": unknown mesh format '", ext,
      "' (expected .msh, .bdf, .nas, .dat, .k, .key, .dyn, .inp or .vtu, optionally followed by "
      ".gz)"));
}

absl::StatusOr<ShellMesh> ReadMeshFile(const std::filesystem::path& path) {
  ASSIGN_OR_RETURN(MeshFileFormat format, MeshFileFormatFromPath(path));
  switch (format) {
    case MeshFileFormat::kMsh: {
      ASSIGN_OR_RETURN(MshDocument doc, ReadMshFile(path));
      return BuildShellMesh(doc, path.string());
    }
    case MeshFileFormat::kNastran:
      return ReadNastranFile(path);
    case MeshFileFormat::kLsDyna:
    case MeshFileFormat::kAbaqus: {
      ASSIGN_OR_RETURN(deck::Deck deck, deck::ReadDeckFile(path));
      ASSIGN_OR_RETURN(deck::DeckMesh deck_mesh, deck::BuildDeckMesh(deck));
      return std::move(deck_mesh.mesh);
    }
    case MeshFileFormat::kVtu:
      break;
  }
  return absl::InvalidArgumentError(
      absl::StrCat(path.string(), ": VTU is an output format only; read .msh or a deck"));
}

absl::StatusOr<Brep> ReadGeometryFile(const std::filesystem::path& path) {
  if (LowerExtension(path) != ".msh") {
    return absl::InvalidArgumentError(
        absl::StrCat(path.string(), ": geometry must be a Gmsh .msh faceted B-rep"));
  }
  ASSIGN_OR_RETURN(MshDocument doc, ReadMshFile(path));
  return BuildBrep(doc, path.string());
}

void ClassifyOnElementFaces(ShellMesh& mesh) {
  if (!mesh.topology.empty()) return;
  std::vector<int> node_face(mesh.NumNodes(), 0);
  std::vector<bool> seen(mesh.NumNodes(), false);
  absl::flat_hash_set<int> faces;
  for (int32_t e = 0; e < mesh.NumElements(); ++e) {
    const int face = mesh.element_face[e];
    faces.insert(face);
    for (int k = 0; k < mesh.NumCorners(e); ++k) {
      const int32_t v = mesh.element_nodes[e][k];
      if (!seen[v] || face < node_face[v]) node_face[v] = face;
      seen[v] = true;
    }
  }
  std::vector<int> sorted(faces.begin(), faces.end());
  std::sort(sorted.begin(), sorted.end());
  for (int tag : sorted) {
    SurfaceEntity s;
    s.tag = tag;
    mesh.topology.surfaces.push_back(s);
  }
  // Bounding boxes of the new surface entities from their nodes.
  for (SurfaceEntity& s : mesh.topology.surfaces) {
    bool first = true;
    for (int32_t v = 0; v < mesh.NumNodes(); ++v) {
      if (!seen[v] || node_face[v] != s.tag) continue;
      if (first) {
        s.box.min = s.box.max = mesh.xyz[v];
        first = false;
      } else {
        s.box.min = s.box.min.cwiseMin(mesh.xyz[v]);
        s.box.max = s.box.max.cwiseMax(mesh.xyz[v]);
      }
    }
  }
  mesh.topology.BuildIndex();
  for (int32_t v = 0; v < mesh.NumNodes(); ++v) {
    if (seen[v]) mesh.classification[v] = {EntityDim::kFace, node_face[v]};
  }
}

absl::Status WriteMesh(const ShellMesh& mesh, MeshFileFormat format, std::ostream& out,
                       const WriteMeshOptions& options) {
  switch (format) {
    case MeshFileFormat::kMsh: {
      if (mesh.topology.empty()) {
        ShellMesh classified = mesh;
        ClassifyOnElementFaces(classified);
        return WriteMsh(ShellMeshToMsh(classified), out);
      }
      return WriteMsh(ShellMeshToMsh(mesh), out);
    }
    case MeshFileFormat::kNastran:
      return WriteNastran(mesh, out,
                          options.nastran_free_field ? NastranFormat::kFreeField
                                                     : NastranFormat::kLargeField);
    case MeshFileFormat::kLsDyna:
      return WriteLsDyna(mesh, out);
    case MeshFileFormat::kAbaqus:
      return WriteAbaqus(mesh, out);
    case MeshFileFormat::kVtu: {
      ASSIGN_OR_RETURN(std::vector<VtuCellArray> cells, QualityCellData(mesh, options));
      return WriteVtu(mesh, cells, out,
                      options.vtu_ascii ? VtuEncoding::kAscii : VtuEncoding::kBinaryAppended);
    }
  }
  return absl::InternalError("unreachable mesh format");
}

absl::Status WriteMeshFile(const ShellMesh& mesh, const std::filesystem::path& path,
                           const WriteMeshOptions& options) {
  ASSIGN_OR_RETURN(MeshFileFormat format, MeshFileFormatFromPath(path));
  // The MSH writer validates the whole document before writing; Nastran and VTU check their
  // input first too, so a failed write leaves nothing behind (atomic rename).
  return WriteFileAtomically(path, [&](std::ostream& out) {
    return WriteMesh(mesh, format, out, options);
  });
}

}  // namespace shellsmooth
