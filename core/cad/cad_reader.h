// Geometry from CAD (docs/formats.md "CAD geometry"): STEP, IGES and OpenCASCADE BREP files read
// through OpenCASCADE and tessellated into the faceted Brep the smoother works on — the same
// structure BuildBrep makes from a Gmsh geometry file, and built by it, so it passes the same
// topology checks.
//
// Every face is triangulated (BRepMesh) with the chordal deflection of CadOptions; edges are
// discretised once and shared by the faces on both sides, so facets conform across edges. The
// result, like a Gmsh geometry file:
//   vertices = the CAD vertices, curves = the edges of the faces (polylines of the shared edge
//   discretisation, from the edge's first vertex to its last; degenerated edges — cone apexes,
//   sphere poles — are declared without segments), faces = the triangulated faces with their
//   boundary loops (a seam edge appears in its face twice, once each way; facets touching a
//   pole that collapse to a segment are dropped), entity tags 1..n in OpenCASCADE's map order,
//   facet point tags 1..N.
//
// Units: coordinates are in the length unit the file declares (STEP: the unit of its
// representation context; IGES: the unit flag of its global section), unless CadOptions::unit
// names another; BREP files carry no unit and are taken as they are. CadInfo::unit reports the
// unit used.
#pragma once

#include <filesystem>
#include <string>

#include "absl/status/statusor.h"
#include "core/brep/brep.h"
#include "core/cad/cad_format.h"

namespace shellsmooth::cad {

// The default chordal deflection as a fraction of the model's bounding-box diagonal.
inline constexpr double kDefaultRelativeDeflection = 2e-4;

struct CadOptions {
  // Largest distance between a facet and the surface it stands for, in the output unit. 0: the
  // default, kDefaultRelativeDeflection x the bounding-box diagonal.
  double deflection = 0.0;
  // Largest angle between the normals at the two ends of a facet edge, radians.
  double angular_deflection = 0.35;
  // Output length unit: empty = the file's; else one of MM CM M KM UM INCH FT MI MIL UIN.
  std::string unit;
};

struct CadInfo {
  std::string unit;         // the length unit of the output coordinates ("MM", ...); "" for BREP
  std::string file_unit;    // as the file declares it ("MILLIMETRE", "2 (MM)", ...)
  double deflection = 0.0;  // chordal deflection used, output units
  double diagonal = 0.0;    // bounding-box diagonal of the shape, output units
  int faces = 0, edges = 0, vertices = 0;
};

// Reads `content` (the file's bytes, gzip inflated) named `name`. The Brep's chordal_deflection
// and cad_diagonal are set (CadInfo's deflection and diagonal). Errors (InvalidArgumentError
// naming `name`): the file does not parse, holds no face, a face cannot be triangulated, the
// tessellation does not conform (an edge discretised differently on its two faces), or
// BuildBrep's checks fail; InvalidArgumentError for an unknown unit.
absl::StatusOr<Brep> ReadCad(const std::string& content, const std::string& name, CadFormat format,
                             const CadOptions& options = {}, CadInfo* info = nullptr);

// Reads the file at `path` (format from the extension; gzip recognised by its bytes).
absl::StatusOr<Brep> ReadCadFile(const std::filesystem::path& path, const CadOptions& options = {},
                                 CadInfo* info = nullptr);

}  // namespace shellsmooth::cad
