#include "core/deck/deck_job.h"

#include <algorithm>
#include <utility>

#include "core/common/status_macros.h"
#include "core/deck/connection_nodes.h"

namespace shellsmooth::deck {
namespace {

void Normalise(std::vector<int32_t>& nodes) {
  std::sort(nodes.begin(), nodes.end());
  nodes.erase(std::unique(nodes.begin(), nodes.end()), nodes.end());
}

}  // namespace

DeckFixedNodes ConnectionFixedNodes(const Deck& deck, const DeckMesh& mesh, bool move_connected) {
  DeckFixedNodes fixed;
  for (const ConnectionNode& c : ConnectionNodes(deck)) {
    const int32_t m = mesh.mesh_nodes[c.node];
    if (m < 0) continue;  // not a shell corner: never moved by the smoother
    bool held = false;
    for (const std::string& reason : c.reasons) {
      if (move_connected && reason != kUnresolvedSystemReason) continue;
      ++fixed.reasons[reason];
      held = true;
    }
    if (held) fixed.nodes.push_back(m);
  }
  Normalise(fixed.nodes);
  return fixed;
}

void AddListedDeckNodes(const DeckMesh& mesh, std::vector<int32_t> deck_nodes,
                        const std::string& reason, DeckFixedNodes& fixed) {
  Normalise(deck_nodes);
  std::vector<int32_t> added;
  for (int32_t d : deck_nodes) {
    if (mesh.mesh_nodes[d] >= 0) added.push_back(mesh.mesh_nodes[d]);
  }
  Normalise(added);
  fixed.reasons[reason] += static_cast<int64_t>(added.size());
  fixed.nodes.insert(fixed.nodes.end(), added.begin(), added.end());
  Normalise(fixed.nodes);
  fixed.listed_deck_nodes.insert(fixed.listed_deck_nodes.end(), deck_nodes.begin(),
                                 deck_nodes.end());
  Normalise(fixed.listed_deck_nodes);
}

absl::StatusOr<int64_t> ApplySmoothedPositions(const DeckMesh& mesh,
                                               const std::vector<Vec3>& positions,
                                               const ProjectPoint& project, bool move_connected,
                                               const std::vector<int32_t>& listed_deck_nodes,
                                               Deck& deck) {
  RETURN_IF_ERROR(ApplyMeshPositions(mesh, positions, deck));
  const int64_t placed = PlaceMidsideNodes(deck, project, move_connected);
  // Listed nodes stay where they were read, midside ones included.
  int64_t undone = 0;
  for (int32_t d : listed_deck_nodes) {
    if (!deck.nodes[d].moved) continue;
    deck.SetNodePosition(d, deck.nodes[d].xyz);
    if (mesh.mesh_nodes[d] < 0) ++undone;
  }
  return placed - undone;
}

}  // namespace shellsmooth::deck
