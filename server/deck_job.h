// Analysis decks over the wire (docs/api.md "Analysis decks"): a mesh upload in a deck format
// (FILE_FORMAT_NASTRAN, _LSDYNA, _ABAQUS) is read whole with core/deck, from memory, as the CLI
// reads a deck file in-process; its shells are the job's mesh, its connection nodes stay fixed
// (unless SmoothOptions.move_connected_nodes) beside the fixed_node_tags, fix_sets (the deck's
// sets) and select (its shells' property ids, its sets), and a result in the
// deck's format is the same deck written back with only the moved nodes' coordinate fields
// changed.
//
// An upload carries one file: an include statement (INCLUDE, *INCLUDE, INPUT=) is
// INVALID_ARGUMENT naming the line and the included name — the server never reads a path of its
// own file system.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "absl/status/statusor.h"
#include "core/deck/deck.h"
#include "core/deck/deck_job.h"
#include "core/deck/deck_mesh.h"
#include "core/geometry/prepared_geometry.h"
#include "core/mesh/shell_mesh.h"
#include "server/held_nodes.h"
#include "shellsmooth/v1/mesh.pb.h"
#include "shellsmooth/v1/smoothing.pb.h"

namespace shellsmooth::server {

// The deck format of a wire format (nullopt for MSH, VTU, unspecified).
std::optional<deck::DeckFormat> DeckFormatOf(v1::FileFormat format);
v1::FileFormat FileFormatOf(deck::DeckFormat format);

// Reads `content` (inflated) as a deck of `format` named `name`; every include is
// INVALID_ARGUMENT "<name>:<line>: INCLUDE 'part.bdf': an upload carries one file ...". Before
// parsing, content that plainly is another format (a Gmsh MSH file, Nastran cards in a keyword
// deck, LS-DYNA keywords in an Abaqus deck, ...) is INVALID_ARGUMENT naming the declared format,
// what the content looks like and the line that shows it.
absl::StatusOr<deck::Deck> ReadUploadedDeck(std::string content, std::string name,
                                            v1::FileFormat format);

// The format `content` looks like by its first telling line (comments skipped): MSH, NASTRAN,
// LSDYNA, ABAQUS, or UNSPECIFIED when nothing tells; `line` (may be null) gets its 1-based line.
v1::FileFormat SniffFormat(std::string_view content, int64_t* line);

// A deck job: the deck (kept for writing the result), the map between its nodes and the shell
// mesh, and its fixed nodes by reason.
struct DeckJob {
  deck::Deck deck;
  deck::DeckMesh mesh;  // mesh.mesh is moved out to the job (empty here)
  deck::DeckFixedNodes fixed;
  bool move_connected = false;
};

// Builds the shell mesh of `deck` into `*mesh` and the job: connection nodes fixed unless
// `move_connected`, the deck nodes of held.tags (node ids; Abaqus: of nodes outside any part)
// under "fixed_node_tags", the nodes of held.fix_sets and of unselected shells (AddHeldDeckNodes,
// server/held_nodes.h). INVALID_ARGUMENT for a deck without shells, BuildDeckMesh's errors, a
// tag that is no node of the deck ("spec.options.fixed_node_tags[3]: node 42 is not a node of
// the deck") and AddHeldDeckNodes' errors.
absl::StatusOr<DeckJob> MakeDeckJob(deck::Deck deck, bool move_connected,
                                    const HeldNodeOptions& held, ShellMesh* mesh);

// The deck written back after smoothing: the nodes moved to `smoothed` (the job's result mesh,
// its elements classified on `geometry`'s faces), midside nodes placed on their shell's face,
// the main file rendered to bytes. Errors: the deck writer's (a moved node in an unresolved
// system, a non-finite value).
absl::StatusOr<std::string> EncodeDeckResult(DeckJob& job, const ShellMesh& smoothed,
                                             const PreparedGeometry& geometry);

// The report's fixed_nodes of a deck job (total and by reason, as the CLI's AddFixedNodeReasons).
void SetDeckFixedNodes(const deck::DeckFixedNodes& fixed, v1::SmoothingReport* report);

}  // namespace shellsmooth::server
