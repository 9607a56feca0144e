// The CAD formats shellsmooth reads (docs/formats.md "CAD geometry"), named by file extension.
// Built whether or not OpenCASCADE is: a caller can tell a CAD file from a faceted one in any
// build (core/cad/cad_geometry.h answers FAILED_PRECONDITION for it without OpenCASCADE).
#pragma once

#include <filesystem>
#include <optional>

namespace shellsmooth::cad {

enum class CadFormat { kStep, kIges, kBrep };

// .step .stp (STEP), .iges .igs (IGES), .brep .brp (OpenCASCADE BREP), case-insensitive, a final
// `.gz` skipped; nullopt otherwise.
std::optional<CadFormat> CadFormatFromPath(const std::filesystem::path& path);

// "STEP", "IGES", "BREP".
const char* CadFormatName(CadFormat format);

}  // namespace shellsmooth::cad
