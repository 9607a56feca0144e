// `smooth --select` (docs/cli.md "smooth"): only the selected elements are improved. Every node
// that touches an element outside the selection stays exactly where it is, so the unselected
// elements come back unchanged and the selection's border does not move.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "client/named_sets.h"
#include "client/smooth_deck.h"
#include "core/mesh/shell_mesh.h"

namespace shellsmooth::cli {

// The reason the report counts for nodes held because they touch an unselected element.
inline constexpr char kNotSelectedReason[] = "not selected";

struct ElementSelection {
  enum class Kind { kParts, kElements, kSets };
  Kind kind = Kind::kElements;
  std::vector<int64_t> parts;           // pid=1,5: property / part ids
  std::vector<std::string> part_names;  // pid=: every item as written (Abaqus: ELSET names)
  std::string bad_part;                 // pid=: the first item that is no positive integer
  std::filesystem::path elements_file;  // elements=FILE: element ids (the --fix-nodes format)
  std::vector<std::string> sets;        // set=A,B: named sets (client/named_sets.h)
  std::string text;                     // the flag's value as given (for messages)
};

// Parses `pid=ID[,ID...]`, `elements=FILE` or `set=NAME[,NAME...]`; InvalidArgumentError naming
// the flag otherwise.
absl::StatusOr<ElementSelection> ParseElementSelection(std::string_view text);

// Adds to `fixed` (under kNotSelectedReason) every node of `mesh` that touches an element outside
// `selection`. `element_parts` gives each element's property / part id (a Nastran / LS-DYNA
// deck's shells; null when the mesh has none). `sets` are the input's named sets (null: none);
// an Abaqus deck's (section_sets not empty) make pid=NAME select the element set NAME of a
// *SHELL SECTION. Errors (InvalidArgument) name the flag, a part no element has, the element file
// and line of an id that is no element of the mesh, an unknown set, or a selection that selects
// nothing.
absl::Status AddUnselectedNodes(const ShellMesh& mesh, const std::vector<int64_t>* element_parts,
                                const InputSets* sets, const ElementSelection& selection,
                                FixedNodeSet& fixed);

}  // namespace shellsmooth::cli
