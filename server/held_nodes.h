// The nodes an upload's SmoothOptions hold besides a deck's connection nodes (docs/api.md
// "Anchors"): fixed_node_tags (node tags), fix_sets (named sets) and select (an element
// selection), read from the spec and resolved on the decoded upload — an MSH mesh and its
// physical groups, or a deck and its sets — with the CLI's in-process rules
// (core/selection). Each is counted in the report's fixed_nodes under its reason:
// "fixed_node_tags", "fix-set NAME", "not selected".
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "core/deck/deck.h"
#include "core/deck/deck_job.h"
#include "core/deck/deck_mesh.h"
#include "core/mesh/shell_mesh.h"
#include "core/selection/element_selection.h"
#include "core/selection/fixed_node_set.h"
#include "core/selection/named_sets.h"
#include "shellsmooth/v1/smoothing.pb.h"

namespace shellsmooth::server {

// The report's fixed_nodes reason for SmoothOptions.fixed_node_tags.
inline constexpr char kFixedNodeTagsReason[] = "fixed_node_tags";

struct HeldNodeOptions {
  std::vector<int64_t> tags;                // fixed_node_tags, as sent
  std::vector<std::string> fix_sets;        // fix_sets
  std::optional<ElementSelection> select;  // select (label "spec.options.select.<field>")

  // Whether resolving needs the upload's named sets (fix_sets, select.sets or part_names).
  bool NeedsSets() const;
};

// The held-node fields of `options`. INVALID_ARGUMENT naming the field for an empty fix_sets
// name and for a select that does not give exactly one of its fields (selection_convert.h).
absl::StatusOr<HeldNodeOptions> ReadHeldNodeOptions(const v1::SmoothOptions& options);

// An MSH upload: adds to `fixed` the mesh nodes of the tags (reason "fixed_node_tags", present
// when tags are given), of the sets (`sets`: the upload's physical groups, needed when
// held.NeedsSets()) and the nodes of unselected elements. INVALID_ARGUMENT naming the field and
// the tag / set / element / part that is wrong (the CLI's messages, with the wire field for the
// flag: "spec.options.fix_sets: no node or element set named 'X' (sets of mesh upload: ...)").
absl::Status AddHeldMeshNodes(ShellMesh& mesh, const InputSets* sets, const HeldNodeOptions& held,
                              FixedNodeSet& fixed);

// A deck upload: adds the nodes of held.fix_sets (their deck nodes, midside nodes included, to
// listed_deck_nodes: they stay where they were read) and of unselected shells to `fixed`, on the
// deck's own sets (DeckSets). Tags are MakeDeckJob's. Errors as AddHeldMeshNodes.
absl::Status AddHeldDeckNodes(const deck::Deck& deck, const deck::DeckMesh& mesh,
                              const HeldNodeOptions& held, deck::DeckFixedNodes& fixed);

// The bytes `sets` hold (reserved in the decode budget while they live).
int64_t InputSetsBytes(const InputSets& sets);

}  // namespace shellsmooth::server
