// Writer of Gmsh MSH 4.1 files (gmsh.html §9.1) from an MshDocument, ASCII (default) or binary
// (little-endian, data-size 8, the layout gmsh 4.8 writes with Mesh.Binary=1).
//
// Sections written, in this order: $MeshFormat; $PhysicalNames (when any); $Entities (when the
// topology has any entity: points with coordinates, curves/surfaces/volumes with their bounding
// boxes, physical tags and signed bounding entities, exactly as stored in the Topology);
// $Nodes and $Elements (always, block by block in document order, so the classification of
// every node and element on its (entityDim, entityTag) is kept; the header's min/max tags are
// recomputed); $Parametrizations (when the document has surface parametrisations; no curve
// parametrisations). skipped_sections are not written (their content was not kept).
// Doubles are written in the shortest form that reads back to the same bits (std::to_chars),
// so ReadMsh(WriteMsh(doc)) == doc for every valid document, and gmsh reads the same values.
//
// The document is validated first (array sizes consistent with the counts, element node counts
// matching the gmsh type, tags positive, coordinates finite, parametrisation triangle indices
// in range, physical names without quotes or newlines); a violation is an
// absl::InvalidArgumentError naming the block / entity at fault and nothing is written.
#pragma once

#include <filesystem>
#include <ostream>
#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "core/brep/msh_document.h"

namespace shellsmooth {

struct MshWriteOptions {
  bool binary = false;  // binary MSH 4.1 instead of ASCII (MshDocument::binary is ignored)
};

// The complete file image.
absl::StatusOr<std::string> WriteMshToString(const MshDocument& doc,
                                             const MshWriteOptions& options = {});

// Writes the file image to `out`. InternalError when the stream fails.
absl::Status WriteMsh(const MshDocument& doc, std::ostream& out,
                      const MshWriteOptions& options = {});

// Writes to a temporary file in the folder of `path` and renames it onto `path`, so `path`
// is either left untouched (on any error; the temporary file is removed) or replaced by the
// complete new file. InternalError on I/O failure, naming the path.
absl::Status WriteMshFile(const MshDocument& doc, const std::filesystem::path& path,
                          const MshWriteOptions& options = {});

}  // namespace shellsmooth
