// The geometry file of a CLI job (docs/cli.md "smooth"): a faceted B-rep (.msh, ReadGeometryFile)
// or a CAD model (.step .stp .iges .igs .brep .brp, also .gz) tessellated through OpenCASCADE
// (core/cad; only when shellsmooth is built with it).
#pragma once

#include <filesystem>
#include <string>

#include "absl/status/statusor.h"
#include "core/brep/brep.h"
#include "core/spatial/node_location.h"

namespace shellsmooth::cli {

// How many chordal deflections a node meshed on the exact CAD may lie off the facets.
inline constexpr double kCadDeflectionsTolerance = 3.0;

// The extension names a CAD format (core/cad), whether or not this build reads it.
bool IsCadGeometryPath(const std::filesystem::path& path);

// Reads `path`. A CAD model is tessellated with chordal deflection `deflection` (model units;
// 0 = core/cad's default, kDefaultRelativeDeflection x the bounding-box diagonal), and
// `locate->diagonal_floor` is raised to kCadDeflectionsTolerance deflections / the model diagonal
// so that a mesh made on the exact CAD classifies and binds on the facets. `summary` (if given)
// gets a one-line description of the tessellation ("" for .msh). Errors name the file;
// FailedPrecondition for a CAD file when this build has no OpenCASCADE.
absl::StatusOr<Brep> ReadJobGeometry(const std::filesystem::path& path, double deflection,
                                     LocateOptions* locate, std::string* summary = nullptr);

}  // namespace shellsmooth::cli
