#include "core/cad/cad_geometry.h"

#include <algorithm>
#include <cmath>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "core/common/input_file.h"
#include "core/common/status_macros.h"
#include "core/io/mesh_files.h"
#ifdef SHELLSMOOTH_HAVE_CAD
#include "core/cad/cad_reader.h"
#endif

namespace shellsmooth::cad {

bool CadReaderAvailable() {
#ifdef SHELLSMOOTH_HAVE_CAD
  return true;
#else
  return false;
#endif
}

bool IsCadGeometryPath(const std::filesystem::path& path) {
  return CadFormatFromPath(path).has_value();
}

absl::StatusOr<Brep> ReadCadGeometry(const std::string& content, const std::string& name,
                                     CadFormat format, double deflection, std::string* summary) {
  if (summary != nullptr) summary->clear();
  if (!std::isfinite(deflection) || deflection < 0.0) {
    return absl::InvalidArgumentError(
        absl::StrCat(name, ": the facet deflection must be a finite length >= 0 (0: the "
                           "default), got ",
                     deflection));
  }
#ifdef SHELLSMOOTH_HAVE_CAD
  CadOptions options;
  options.deflection = deflection;
  CadInfo info;
  ASSIGN_OR_RETURN(Brep brep, ReadCad(content, name, format, options, &info));
  if (summary != nullptr) {
    *summary = absl::StrFormat(
        "%s: %d faces, %d edges, %d vertices tessellated with chordal deflection %.4g %s "
        "(model diagonal %.4g)",
        name, info.faces, info.edges, info.vertices, info.deflection,
        info.unit.empty() ? std::string("(no unit)") : info.unit, info.diagonal);
  }
  return brep;
#else
  (void)content;
  return absl::FailedPreconditionError(absl::StrCat(
      name, ": this shellsmooth is built without OpenCASCADE and reads no CAD geometry (",
      CadFormatName(format), "); give a faceted .msh geometry"));
#endif
}

void WidenLocateForTessellation(const Brep& brep, LocateOptions* locate) {
  if (locate == nullptr || !(brep.cad_diagonal > 0.0)) return;
  const double wanted = kCadDeflectionsTolerance * brep.chordal_deflection / brep.cad_diagonal;
  locate->diagonal_floor = std::max(locate->diagonal_floor, std::min(0.5, wanted));
}

absl::StatusOr<Brep> ReadJobGeometry(const std::filesystem::path& path, double deflection,
                                     LocateOptions* locate, std::string* summary) {
  if (summary != nullptr) summary->clear();
  const std::optional<CadFormat> format = CadFormatFromPath(path);
  if (!format.has_value()) return ReadGeometryFile(path);
  if (!CadReaderAvailable()) {
    return ReadCadGeometry(std::string(), path.string(), *format, deflection, summary);
  }
  ASSIGN_OR_RETURN(std::string content, ReadInputFile(path, "CAD file"));
  ASSIGN_OR_RETURN(Brep brep,
                   ReadCadGeometry(content, path.string(), *format, deflection, summary));
  WidenLocateForTessellation(brep, locate);
  return brep;
}

}  // namespace shellsmooth::cad
