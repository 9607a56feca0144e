// The geometry of a smoothing job (docs/cli.md "smooth", docs/api.md "CAD geometry"): a faceted
// B-rep (.msh, ReadGeometryFile) or a CAD model (core/cad/cad_format.h: STEP, IGES, BREP, also
// gzip) tessellated through OpenCASCADE (core/cad/cad_reader.h), and the point-location
// tolerance a tessellated model needs. Used by the CLI's in-process run and by the server, so
// both read the same B-rep and locate with the same tolerance. Built in every configuration: a
// build without OpenCASCADE (no SHELLSMOOTH_HAVE_CAD) answers FAILED_PRECONDITION for a CAD
// model.
#pragma once

#include <filesystem>
#include <string>

#include "absl/status/statusor.h"
#include "core/brep/brep.h"
#include "core/cad/cad_format.h"
#include "core/spatial/node_location.h"

namespace shellsmooth::cad {

// How many chordal deflections a node meshed on the exact CAD may lie off the facets.
inline constexpr double kCadDeflectionsTolerance = 3.0;

// Whether this build reads CAD models (was built with OpenCASCADE).
bool CadReaderAvailable();

// The extension names a CAD format (CadFormatFromPath), whether or not this build reads it.
bool IsCadGeometryPath(const std::filesystem::path& path);

// Tessellates the CAD model `content` (gzip inflated) of `format`, named `name` in errors and in
// `summary`, with chordal deflection `deflection` (model units; 0 = kDefaultRelativeDeflection x
// the bounding-box diagonal). `summary` (if given) gets a one-line description of the
// tessellation. Errors: ReadCad's (INVALID_ARGUMENT naming `name`); INVALID_ARGUMENT for a
// negative or non-finite deflection; FAILED_PRECONDITION without OpenCASCADE.
absl::StatusOr<Brep> ReadCadGeometry(const std::string& content, const std::string& name,
                                     CadFormat format, double deflection,
                                     std::string* summary = nullptr);

// Raises `locate->diagonal_floor` to kCadDeflectionsTolerance x brep.chordal_deflection /
// brep.cad_diagonal (at most 0.5) so that a mesh made on the exact CAD classifies and binds on
// the facets. No change for a B-rep that is not a tessellated CAD model (cad_diagonal 0).
void WidenLocateForTessellation(const Brep& brep, LocateOptions* locate);

// Reads the geometry file `path`: a CAD model (by its extension) through ReadCadGeometry (the
// file read with ReadInputFile, gzip inflated) then WidenLocateForTessellation, else a faceted
// B-rep (ReadGeometryFile; `summary` ""). Errors name the file.
absl::StatusOr<Brep> ReadJobGeometry(const std::filesystem::path& path, double deflection,
                                     LocateOptions* locate, std::string* summary = nullptr);

}  // namespace shellsmooth::cad
