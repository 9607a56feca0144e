// In-memory image of a Gmsh MSH 4.1 file (gmsh.html §9.1): what the reader returns and the
// writer takes. Raw and lossless for the sections we model; no geometry semantics here (see
// core/brep/brep_builder.h and core/mesh/mesh_builder.h for the Brep / ShellMesh built from it).
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/brep/topology.h"
#include "core/common/types.h"

namespace shellsmooth {

// One `$Nodes` entity block: nodes classified on entity (dim, tag).
struct MshNodeBlock {
  int entity_dim = 0;
  int entity_tag = 0;
  bool parametric = false;
  std::vector<int64_t> tags;
  std::vector<Vec3> xyz;
  // Parametric coordinates when `parametric`: u for curves, (u, v) for surfaces, one entry per
  // node (v = 0 on curves). Empty otherwise.
  std::vector<Vec2> uv;
};

// One `$Elements` entity block: elements of one gmsh type on entity (dim, tag).
struct MshElementBlock {
  int entity_dim = 0;
  int entity_tag = 0;
  int element_type = 0;  // gmsh type: 15 point, 1 line, 2 triangle, 3 quad, ...
  int nodes_per_element = 0;
  std::vector<int64_t> tags;
  std::vector<int64_t> node_tags;  // nodes_per_element per element, row-major
};

// One surface parametrisation of `$Parametrizations` (gmsh 4.1): a triangulation of the
// surface's parameter domain with xyz and uv per node. Curve parametrisations are parsed and
// dropped by the reader (msh_reader.h); only surface ones are kept.
struct MshSurfaceParametrization {
  int surface_tag = 0;
  std::vector<Vec3> xyz;
  std::vector<Vec2> uv;
  // Principal curvature directions per node as stored by gmsh (curvMax, curvMin), kept so the
  // section can be written back unchanged. Same length as `xyz`.
  std::vector<Vec3> curvature_max;
  std::vector<Vec3> curvature_min;
  std::vector<std::array<int32_t, 3>> triangles;  // 0-based node indices of this block
};

// One `$PhysicalNames` entry: physical group (dim, tag) and its name (without quotes).
struct MshPhysicalName {
  int dim = 0;
  int tag = 0;
  std::string name;
};

struct MshDocument {
  double version = 4.1;
  bool binary = false;  // as read; the writer writes ASCII unless asked otherwise
  Topology entities;
  std::vector<MshNodeBlock> node_blocks;
  std::vector<MshElementBlock> element_blocks;
  std::vector<MshSurfaceParametrization> surface_parametrizations;
  std::vector<MshPhysicalName> physical_names;  // `$PhysicalNames`, in file order
  // Names of sections present in the file that we do not model and skipped (for diagnostics).
  std::vector<std::string> skipped_sections;
};

}  // namespace shellsmooth
