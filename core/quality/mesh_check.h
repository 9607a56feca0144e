// Validation of the parts of a ShellMesh that the quality metrics read (docs/architecture.md
// "Reliability": bad input is an error naming the element or node at fault, never a crash or a
// NaN in a report).
#pragma once

#include "absl/status/status.h"

namespace shellsmooth {
struct ShellMesh;
}  // namespace shellsmooth

namespace shellsmooth::quality {

// OK when element_nodes, element_tags and element_face have the same length, node_tags and xyz
// have the same length, every corner of every element (3 for a triangle, i.e. element_nodes[e][3]
// == -1, else 4) is a node index in range, and every corner's coordinates are finite.
// Errors (InvalidArgument) name the element tag, corner and node tag at fault.
absl::Status CheckMeshElements(const ShellMesh& mesh);

}  // namespace shellsmooth::quality
