#include "core/cad/cad_format.h"

#include <string>

#include "absl/strings/ascii.h"
#include "core/common/input_file.h"

namespace shellsmooth::cad {

std::optional<CadFormat> CadFormatFromPath(const std::filesystem::path& path) {
  const std::string ext = absl::AsciiStrToLower(WithoutGzipSuffix(path).extension().string());
  if (ext == ".step" || ext == ".stp") return CadFormat::kStep;
  if (ext == ".iges" || ext == ".igs") return CadFormat::kIges;
  if (ext == ".brep" || ext == ".brp") return CadFormat::kBrep;
  return std::nullopt;
}

const char* CadFormatName(CadFormat format) {
  switch (format) {
    case CadFormat::kStep: return "STEP";
    case CadFormat::kIges: return "IGES";
    case CadFormat::kBrep: return "BREP";
  }
  return "CAD";
}

}  // namespace shellsmooth::cad
