#include "core/deck/deck_mesh.h"

#include <limits>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "core/deck/deck_text.h"

namespace shellsmooth::deck {

absl::StatusOr<DeckMesh> BuildDeckMesh(const Deck& deck) {
  DeckMesh out;
  if (deck.nodes.size() > static_cast<size_t>(std::numeric_limits<int32_t>::max()) ||
      deck.shells.size() > static_cast<size_t>(std::numeric_limits<int32_t>::max())) {
    return absl::InvalidArgumentError(
        Cat(deck.files[0].name, ": more than 2^31-1 nodes or shells"));
  }
  std::vector<bool> used(deck.nodes.size(), false);
  for (const DeckShell& shell : deck.shells) {
    for (int k = 0; k < CornerCount(shell.kind); ++k) used[shell.nodes[k]] = true;
  }
  std::vector<bool> connection(deck.nodes.size(), false);
  for (const NodeReference& r : deck.references) connection[r.node] = true;
  out.mesh_nodes.assign(deck.nodes.size(), -1);
  ShellMesh& mesh = out.mesh;
  for (int32_t n = 0; n < static_cast<int32_t>(deck.nodes.size()); ++n) {
    if (!used[n]) continue;
    out.mesh_nodes[n] = static_cast<int32_t>(out.deck_nodes.size());
    out.deck_nodes.push_back(n);
    mesh.node_tags.push_back(deck.nodes[n].id);
    mesh.xyz.push_back(deck.nodes[n].xyz);
    const bool fixed = connection[n] || !deck.nodes[n].resolved;
    out.connection.push_back(fixed);
    out.connection_count += fixed ? 1 : 0;
  }
  mesh.classification.assign(mesh.xyz.size(), EntityRef{EntityDim::kNone, 0});
  int64_t duplicate = 0;
  if (!mesh.BuildNodeIndex(&duplicate)) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "%s: node id %d is used in several parts; the shells of one deck must have distinct "
        "node ids",
        deck.files[0].name, duplicate));
  }
  mesh.element_tags.reserve(deck.shells.size());
  mesh.element_nodes.reserve(deck.shells.size());
  mesh.element_face.reserve(deck.shells.size());
  for (const DeckShell& shell : deck.shells) {
    std::array<int32_t, 4> nodes{-1, -1, -1, -1};
    const int corners = CornerCount(shell.kind);
    for (int k = 0; k < corners; ++k) {
      nodes[k] = out.mesh_nodes[shell.nodes[k]];
      for (int j = 0; j < k; ++j) {
        if (nodes[j] == nodes[k]) {
          return absl::InvalidArgumentError(
              absl::StrFormat("%s: %s %d uses node %s twice", deck.Where(shell.file, shell.line),
                              deck.names[shell.name], shell.id, deck.NodeLabel(shell.nodes[k])));
        }
      }
    }
    mesh.element_tags.push_back(shell.id);
    mesh.element_nodes.push_back(nodes);
    mesh.element_face.push_back(shell.part);
  }
  return out;
}

absl::Status ApplyMeshPositions(const DeckMesh& mesh, const std::vector<Vec3>& positions,
                                Deck& deck) {
  if (positions.size() != mesh.deck_nodes.size()) {
    return absl::InvalidArgumentError(absl::StrFormat("%d positions for a mesh of %d nodes",
                                                      positions.size(), mesh.deck_nodes.size()));
  }
  for (size_t i = 0; i < positions.size(); ++i) {
    const int32_t n = mesh.deck_nodes[i];
    if (positions[i] == deck.nodes[n].xyz) continue;
    if (!deck.nodes[n].resolved) {
      return absl::InvalidArgumentError(
          Cat(deck.Where(deck.nodes[n].file, deck.nodes[n].line), ": node ", deck.NodeLabel(n),
              " is in an unresolved coordinate system and cannot move"));
    }
  }
  for (size_t i = 0; i < positions.size(); ++i) {
    deck.SetNodePosition(mesh.deck_nodes[i], positions[i]);
  }
  return absl::OkStatus();
}

int64_t PlaceMidsideNodes(Deck& deck, const ProjectPoint& project, bool move_connected) {
  std::vector<bool> fixed(deck.nodes.size(), false);
  if (!move_connected) {
    for (const NodeReference& r : deck.references) fixed[r.node] = true;
  }
  for (size_t n = 0; n < deck.nodes.size(); ++n) {
    if (!deck.nodes[n].resolved) fixed[n] = true;
  }
  auto current = [&](int32_t n) -> const Vec3& {
    return deck.nodes[n].moved ? deck.nodes[n].new_xyz : deck.nodes[n].xyz;
  };
  std::vector<bool> placed(deck.nodes.size(), false);
  int64_t moved = 0;
  for (int32_t s = 0; s < static_cast<int32_t>(deck.shells.size()); ++s) {
    const DeckShell& shell = deck.shells[s];
    if (!IsSecondOrder(shell.kind)) continue;
    const int corners = CornerCount(shell.kind);
    for (int k = 0; k < corners; ++k) {
      const int32_t mid = shell.nodes[corners + k];
      if (mid < 0 || placed[mid] || fixed[mid]) continue;
      const int32_t a = shell.nodes[k], b = shell.nodes[(k + 1) % corners];
      if (!deck.nodes[a].moved && !deck.nodes[b].moved) continue;
      placed[mid] = true;
      Vec3 p = 0.5 * (current(a) + current(b));
      if (project) p = project(p, s);
      deck.SetNodePosition(mid, p);
      moved += deck.nodes[mid].moved ? 1 : 0;
    }
  }
  return moved;
}

}  // namespace shellsmooth::deck
