// Element selections (`smooth --select`, docs/cli.md "smooth"; on the wire SmoothOptions.select,
// resolved by the server on the upload): only the selected elements are improved. Every node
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
#include "core/deck/deck.h"
#include "core/mesh/shell_mesh.h"
#include "core/selection/fixed_node_set.h"
#include "core/selection/id_file.h"
#include "core/selection/named_sets.h"

namespace shellsmooth {

// The reason the report counts for nodes held because they touch an unselected element.
inline constexpr char kNotSelectedReason[] = "not selected";

struct ElementSelection {
  enum class Kind { kParts, kElements, kSets };
  Kind kind = Kind::kElements;
  std::vector<int64_t> parts;           // pid=1,5: property / part ids
  std::vector<std::string> part_names;  // pid=: every item as written (Abaqus: ELSET names)
  std::string bad_part;                 // pid=: the first item that is no positive integer
  // elements=FILE: the file the ids come from (messages name FILE:LINE); empty for ids given
  // as a list (messages name label[i]).
  std::filesystem::path elements_file;
  std::vector<ListedNodeId> elements;  // element ids (line: in elements_file; else unused)
  std::vector<std::string> sets;       // set=A,B: named sets (core/selection/named_sets.h)
  // The option as messages name it: "--select pid=1,5", "spec.options.select.part_ids".
  std::string label;
};

// Parses `pid=ID[,ID...]`, `elements=FILE` or `set=NAME[,NAME...]` (label "--select TEXT");
// InvalidArgumentError naming the flag otherwise. elements=FILE is not read here
// (ReadSelectedElements).
absl::StatusOr<ElementSelection> ParseElementSelection(std::string_view text);

// A pid= selection of `items` as written (property ids, or Abaqus *SHELL SECTION ELSET names).
ElementSelection PartSelection(std::vector<std::string> items, std::string label);

// elements=FILE: reads the element ids of elements_file into `elements` (ReadIdFile's errors);
// nothing for other kinds.
absl::Status ReadSelectedElements(ElementSelection& selection);

// Adds to `fixed` (under kNotSelectedReason) every node of `mesh` that touches an element outside
// `selection`. `deck`: the deck `mesh` is the shell mesh of (element e is shell e), null for a
// mesh file: a Nastran / LS-DYNA deck's shells give pid= their property ids; a mesh file has
// none. `sets` are the input's named sets (null: none); an Abaqus deck's (section_sets not
// empty) make pid=NAME select the element set NAME of a *SHELL SECTION. Errors (InvalidArgument)
// name the label, a part no element has, the element file and line (or label[i]) of an id that
// is no element of the mesh, an unknown set, or a selection that selects nothing.
absl::Status AddUnselectedNodes(const ShellMesh& mesh, const deck::Deck* deck,
                                const InputSets* sets, const ElementSelection& selection,
                                FixedNodeSet& fixed);

}  // namespace shellsmooth
