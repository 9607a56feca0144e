// `shellsmooth smooth` on an analysis deck (docs/cli.md "Analysis decks"): the deck read whole
// (core/deck), its shells as the mesh to smooth, the nodes that stay fixed (connection nodes by
// default, the --fix-nodes list) with their reasons, and the same deck written back with only the
// moved nodes' coordinate fields rewritten and the midside nodes of second-order shells put on the
// geometry.
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "absl/status/statusor.h"
#include "core/deck/deck.h"
#include "core/deck/deck_mesh.h"
#include "core/geometry/prepared_geometry.h"
#include "core/mesh/shell_mesh.h"
#include "core/selection/fixed_node_set.h"
#include "core/selection/id_file.h"
#include "shellsmooth/v1/smoothing.pb.h"

namespace shellsmooth::cli {

// The reason counted for nodes of a --fix-nodes file.
inline constexpr char kFixNodesReason[] = "fix-nodes";

// The node ids of a --fix-nodes file (core/selection/id_file.h ReadIdFile: integers separated
// by blanks or newlines, `#` or `$` comments). InvalidArgumentError naming file and line for
// anything else; NotFoundError when the file cannot be read.
absl::StatusOr<std::vector<ListedNodeId>> ReadNodeIdFile(const std::filesystem::path& path);

// The ids of `listed` (read from `file`) as mesh nodes of `mesh` (by node tag), added to `fixed`
// under kFixNodesReason. InvalidArgumentError naming file, line and id for an id not in the mesh.
absl::Status AddListedMeshNodes(const ShellMesh& mesh, const std::vector<ListedNodeId>& listed,
                                const std::filesystem::path& file, FixedNodeSet& fixed);

// A deck and its shell mesh, ready to smooth.
struct DeckJob {
  deck::Deck deck;
  deck::DeckMesh mesh;
  FixedNodeSet fixed;
  std::vector<int32_t> listed_deck_nodes;  // deck nodes of the --fix-nodes file and --fix-set sets
  bool move_connected = false;
};

// Reads the deck at `path` (deck::ReadDeckFile: includes relative to the including file) and
// builds its shell mesh; fixes the connection nodes (unless `move_connected`; nodes in an
// unresolved coordinate system stay fixed always), the nodes of `listed` (from `fix_file`) and
// every node of the named sets `fix_sets` (--fix-set, core/selection/named_sets.h; midside nodes too).
// Errors name file, line and card (the deck reader's), the --fix-nodes file and line, or the set.
absl::StatusOr<DeckJob> ReadDeckJob(const std::filesystem::path& path, bool move_connected,
                                    const std::vector<ListedNodeId>& listed,
                                    const std::filesystem::path& fix_file,
                                    const std::vector<std::string>& fix_sets = {});

// Moves the deck's nodes to the smoothed `mesh` (one position per mesh node, classified by
// projection on `geometry`: element_face holds face tags) and places the midside nodes of
// second-order shells at the middle of their edges, projected on the shell's face; nodes of the
// --fix-nodes list stay. Returns the number of midside nodes moved.
absl::StatusOr<int64_t> ApplySmoothedMesh(DeckJob& job, const ShellMesh& mesh,
                                          const PreparedGeometry& geometry);

// The report's fixed_nodes.by_reason from `fixed` (total comes from the options: ToProto).
void AddFixedNodeReasons(const FixedNodeSet& fixed, v1::SmoothingReport* report);

}  // namespace shellsmooth::cli
