// The shell mesh of a deck (the smoother's input) and the way back: moved mesh nodes become moved
// deck nodes, and midside nodes of second-order shells follow their corners.
//
// The ShellMesh holds the corner nodes of the smoothed shells (CTRIA3 / CQUAD4 and the like,
// second-order shells by their corners) in deck order, and one element per shell in deck order
// (element_tags = element ids, element_face = the part / property id; CTRIA6 / CQUAD8 become 3- /
// 4-node elements). Nodes used by no shell (rigid element masters, masses, beam orientation
// nodes, solids) and midside nodes are not in it. Nodes are unclassified (classification kNone):
// the pipeline classifies them by projection on the geometry.
#pragma once

#include <cstdint>
#include <functional>
#include <vector>

#include "absl/status/statusor.h"
#include "core/deck/deck.h"
#include "core/mesh/shell_mesh.h"

namespace shellsmooth::deck {

struct DeckMesh {
  ShellMesh mesh;
  std::vector<int32_t> deck_nodes;  // mesh node -> deck node
  std::vector<int32_t> mesh_nodes;  // deck node -> mesh node, -1 when not in the mesh
  // Per mesh node: a connection node or a node in an unresolved coordinate system (the pipeline
  // keeps them fixed by default).
  std::vector<bool> connection;
  int32_t connection_count = 0;
};

// Builds the shell mesh. InvalidArgumentError when node ids collide in the mesh (Abaqus parts
// numbered alike), an element repeats a node, or there are more than 2^31-1 nodes.
absl::StatusOr<DeckMesh> BuildDeckMesh(const Deck& deck);

// Moves the deck nodes of `mesh` to the positions of `positions` (one per mesh node; typically
// the smoothed ShellMesh's xyz). Nodes whose position is unchanged are left as read.
// InvalidArgumentError when the sizes differ or a node in an unresolved coordinate system would
// move.
absl::Status ApplyMeshPositions(const DeckMesh& mesh, const std::vector<Vec3>& positions,
                                Deck& deck);

// Puts the point `p` on the geometry (the pipeline's projection onto the face of `shell`).
using ProjectPoint = std::function<Vec3(const Vec3& p, int32_t shell)>;

// Places the midside nodes of second-order shells whose edge has a moved corner at the middle of
// the edge's current corner positions, projected by `project` (identity when null). A midside
// node shared by two elements is placed once (by the first in deck order). Connection nodes and
// nodes in unresolved systems are left where they are unless `move_connected`. Returns the
// number of midside nodes moved.
int64_t PlaceMidsideNodes(Deck& deck, const ProjectPoint& project, bool move_connected = false);

}  // namespace shellsmooth::deck
