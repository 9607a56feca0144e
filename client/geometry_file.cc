#include "client/geometry_file.h"

#include <algorithm>

#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "core/io/mesh_files.h"
#ifdef SHELLSMOOTH_HAVE_CAD
#include "core/cad/cad_reader.h"
#endif

namespace shellsmooth::cli {

bool IsCadGeometryPath(const std::filesystem::path& path) {
  std::filesystem::path p = path;
  if (absl::AsciiStrToLower(p.extension().string()) == ".gz") p = p.stem();
  const std::string ext = absl::AsciiStrToLower(p.extension().string());
  return ext == ".step" || ext == ".stp" || ext == ".iges" || ext == ".igs" || ext == ".brep" ||
         ext == ".brp";
}

absl::StatusOr<Brep> ReadJobGeometry(const std::filesystem::path& path, double deflection,
                                     LocateOptions* locate, std::string* summary) {
  if (summary != nullptr) summary->clear();
  if (!IsCadGeometryPath(path)) return ReadGeometryFile(path);
#ifdef SHELLSMOOTH_HAVE_CAD
  cad::CadOptions options;
  options.deflection = deflection;
  cad::CadInfo info;
  absl::StatusOr<Brep> brep = cad::ReadCadFile(path, options, &info);
  if (!brep.ok()) return brep.status();
  if (locate != nullptr && info.diagonal > 0.0) {
    locate->diagonal_floor = std::max(
        locate->diagonal_floor,
        std::min(0.5, kCadDeflectionsTolerance * info.deflection / info.diagonal));
  }
  if (summary != nullptr) {
    *summary = absl::StrFormat(
        "%s: %d faces, %d edges, %d vertices tessellated with chordal deflection %.4g %s "
        "(model diagonal %.4g)",
        path.string(), info.faces, info.edges, info.vertices, info.deflection,
        info.unit.empty() ? std::string("(no unit)") : info.unit, info.diagonal);
  }
  return brep;
#else
  (void)deflection;
  (void)locate;
  return absl::FailedPreconditionError(
      absl::StrCat(path.string(), ": this shellsmooth is built without OpenCASCADE and reads no "
                                  "CAD geometry (give a faceted .msh geometry)"));
#endif
}

}  // namespace shellsmooth::cli
