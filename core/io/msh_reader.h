// Reader of Gmsh MSH 4.1 files (gmsh.html §9.1), ASCII and binary (little-endian, data-size 8).
//
// Sections read into MshDocument: $MeshFormat, $PhysicalNames, $Entities (points, curves,
// surfaces, volumes with physical tags and signed bounding entities), $Nodes (including
// parametric blocks: u on curves, (u, v) on surfaces, stored in MshNodeBlock::uv),
// $Elements (both required, as in gmsh.html; a file cut between sections is thus detected),
// $Parametrizations (surface parametrisations are kept; curve parametrisations are
// parsed, validated and dropped). Any other section ($PartitionedEntities, $Periodic,
// $GhostElements, $NodeData, $ElementData, $ElementNodeData, $InterpolationScheme, comments,
// ...) is skipped up to its `$End<name>` line and its name appended to
// MshDocument::skipped_sections (each distinct name once, at most 64 names). $Nodes and $Elements may be repeated (blocks are appended);
// $MeshFormat, $Entities and $Parametrizations may appear once.
//
// The reader only parses: it does not check that element node tags exist, that entities used
// by node/element blocks are declared in $Entities, or that tags are unique across blocks
// (the model builder, core/brep/brep_builder.h and core/mesh/mesh_builder.h, does that).
// It does check what is local to the file:
// version 4.1, file type 0/1, data size 8, endianness, every number well formed, coordinates
// finite, tags positive (node, element, entity tags >= 1; physical and bounding tags != 0),
// entity dimensions 0..3, element types with a known node count, declared counts consistent
// with the section totals and with the bytes left in the input (checked before any
// allocation), parametrisation triangle
// indices in range, unique point / curve / surface tags in $Entities.
//
// Memory: arrays grow with the values parsed, never with a declared count (a count only has to
// fit the bytes left), and empty node / element blocks are dropped, so peak memory is a small
// constant times the document returned, whatever the counts claim (docs/formats.md "Memory").
//
// Errors are absl::InvalidArgumentError whose message starts with `source:line: ` for ASCII
// files and `source: byte offset N: ` for binary files and says what is wrong (e.g.
// "unexpected end of file while reading node tag (file truncated?)", "unsupported MSH version
// 2.2 (only 4.1 is supported)", "unknown element type 200 (node count not known)").
// ReadMshFile returns NotFoundError / InternalError when the file cannot be opened / read.
#pragma once

#include <filesystem>
#include <string_view>

#include "absl/status/statusor.h"
#include "core/brep/msh_document.h"

namespace shellsmooth {

// Parses the bytes of an MSH 4.1 file held in memory. `source_name` is used only in error
// messages (a file name, "upload", ...). Never aborts on bad input.
absl::StatusOr<MshDocument> ReadMsh(std::string_view content, std::string_view source_name);

// Reads the whole file and parses it with ReadMsh (source name = the path).
absl::StatusOr<MshDocument> ReadMshFile(const std::filesystem::path& path);

// Number of nodes of one element of gmsh element type `element_type` (the table of gmsh 4.8,
// GmshDefines.h), or 0 when the type is unknown or has a variable node count (polygons).
int MshNodesPerElement(int element_type);

}  // namespace shellsmooth
