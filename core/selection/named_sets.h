// Named node and element sets of a job's input (docs/cli.md "Named sets"), for `smooth
// --fix-set`, `smooth --select set=`, the batch case field `fix-set=` and their wire forms
// (SmoothOptions.fix_sets, select.sets, resolved by the server on the upload): a deck's sets
// (core/deck: Nastran SET1, LS-DYNA *SET_NODE / *SET_SHELL, Abaqus *NSET / *ELSET) or an MSH
// file's physical groups, as node and element ids, looked up on the ShellMesh being smoothed by
// tag. `flag` arguments name the option in messages ("--fix-set", "spec.options.fix_sets").
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "core/brep/msh_document.h"
#include "core/deck/deck.h"
#include "core/mesh/shell_mesh.h"
#include "core/selection/fixed_node_set.h"

namespace shellsmooth {

// The report counts the nodes of --fix-set NAME under "fix-set NAME".
inline constexpr char kFixSetReason[] = "fix-set";

struct InputSets {
  std::string source;       // the file the sets come from (messages)
  bool upper_case = false;  // Abaqus: names are compared in upper case
  // name -> ids, ascending, distinct. Element sets hold shell elements only.
  std::map<std::string, std::vector<int64_t>> node_sets;
  std::map<std::string, std::vector<int64_t>> element_sets;
  // Abaqus: the element sets a *SHELL SECTION assigns (what --select pid=NAME names).
  std::vector<std::string> section_sets;

  // The key `name` is stored under (upper case for Abaqus).
  std::string Key(std::string_view name) const;
};

// A deck's sets (Deck::node_sets / element_sets) as node and shell ids.
InputSets DeckSets(const deck::Deck& deck);

// An MSH document's physical groups. Each group (dim, tag) is named by its $PhysicalNames name
// and by its tag number ("7"; a number used in several dimensions names all those groups). Its
// node set: the nodes of its entities' elements and the nodes classified on its entities and on
// their bounding curves and points. A surface group (dim 2) is also an element set: the
// elements on its surfaces.
InputSets MshSets(const MshDocument& doc, std::string source);

// The sets of the file at `path`: a deck (by extension, core/deck/deck_reader.h) or a .msh file.
// InvalidArgumentError for other formats, the readers' errors otherwise.
absl::StatusOr<InputSets> ReadInputSets(const std::filesystem::path& path);

// "A,B" as names; InvalidArgumentError naming `flag` for an empty name.
absl::StatusOr<std::vector<std::string>> ParseSetNames(std::string_view text,
                                                       std::string_view flag);

// --fix-set / fix-set=: the mesh nodes of each named set (a node set, else the nodes of an
// element set of that name) added to `fixed` under "fix-set NAME". InvalidArgumentError naming
// `flag` for a name no set has (listing some that exist) or a set that holds no mesh node.
absl::Status AddSetNodes(const ShellMesh& mesh, const InputSets& sets,
                         const std::vector<std::string>& names, std::string_view flag,
                         FixedNodeSet& fixed);

// The deck nodes (indices into deck.nodes) of the sets `names` of `deck` (`sets` =
// DeckSets(deck)): a node set's nodes, an element set's shells' nodes, midside nodes included;
// ascending, distinct. A name no set has adds nothing (AddSetNodes reports it).
std::vector<int32_t> DeckSetNodes(const deck::Deck& deck, const InputSets& sets,
                                  const std::vector<std::string>& names);

// --select set=: marks in `selected` (one flag per mesh element) the elements of each named set:
// an element set's elements, or for a node set the elements whose corners all lie in it.
// InvalidArgumentError naming `flag` for a name no set has (listing some that exist).
absl::Status MarkSetElements(const ShellMesh& mesh, const InputSets& sets,
                             const std::vector<std::string>& names, std::string_view flag,
                             std::vector<bool>& selected);

}  // namespace shellsmooth
