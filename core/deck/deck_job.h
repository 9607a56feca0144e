// A deck as a smoothing job, the part the CLI's in-process run and the server share
// (docs/formats.md "Connection nodes"): which mesh nodes of the deck's shell mesh stay fixed and
// why, and the smoothed positions carried back into the deck (midside nodes placed, listed nodes
// left as read).
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "core/deck/deck.h"
#include "core/deck/deck_mesh.h"

namespace shellsmooth::deck {

// The reason counted for nodes whose coordinate system could not be resolved (fixed always).
inline constexpr char kUnresolvedSystemReason[] = "unresolved coordinate system";

// The mesh nodes a deck job keeps fixed (the report's fixed_nodes).
struct DeckFixedNodes {
  std::vector<int32_t> nodes;              // mesh node indices, ascending, distinct
  std::map<std::string, int64_t> reasons;  // reason -> mesh nodes it holds
  std::vector<int32_t> listed_deck_nodes;  // deck nodes listed by id (AddListedDeckNodes)
};

// The connection nodes of `deck` that are nodes of `mesh` (shell corners), each counted under
// every card / keyword that references it; with `move_connected` only the nodes in unresolved
// coordinate systems.
DeckFixedNodes ConnectionFixedNodes(const Deck& deck, const DeckMesh& mesh, bool move_connected);

// Adds the deck nodes `deck_nodes` (deck node indices, listed by the user) to `fixed`: their
// mesh nodes under `reason` (counted once each, the reason present even when none is a mesh
// node), every one in listed_deck_nodes (a listed midside node stays too).
void AddListedDeckNodes(const DeckMesh& mesh, std::vector<int32_t> deck_nodes,
                        const std::string& reason, DeckFixedNodes& fixed);

// Moves the deck's nodes to `positions` (one per mesh node: the smoothed mesh's xyz), places the
// midside nodes of second-order shells with `project` (PlaceMidsideNodes, connection nodes left
// unless `move_connected`) and puts the listed nodes back where they were read. Returns the
// number of midside nodes moved. Errors: ApplyMeshPositions'.
absl::StatusOr<int64_t> ApplySmoothedPositions(const DeckMesh& mesh,
                                               const std::vector<Vec3>& positions,
                                               const ProjectPoint& project, bool move_connected,
                                               const std::vector<int32_t>& listed_deck_nodes,
                                               Deck& deck);

}  // namespace shellsmooth::deck
