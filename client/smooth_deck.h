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
#include "shellsmooth/v1/smoothing.pb.h"

namespace shellsmooth::cli {

// The reason counted for nodes of a --fix-nodes file.
inline constexpr char kFixNodesReason[] = "fix-nodes";

// One node id of a --fix-nodes file and the line it is on (1-based).
struct ListedNodeId {
  int64_t id = 0;
  int64_t line = 0;
};

// Node ids of `path`: integers separated by blanks or newlines; `#` or `$` starts a comment to the
// end of the line. InvalidArgumentError naming file and line for anything else; NotFoundError when
// the file cannot be read.
absl::StatusOr<std::vector<ListedNodeId>> ReadNodeIdFile(const std::filesystem::path& path);
// The same format for other ids: `what` names the file in read errors ("--select elements
// file"), `noun` the id in parse errors ("element").
absl::StatusOr<std::vector<ListedNodeId>> ReadIdFile(const std::filesystem::path& path,
                                                     std::string_view what, std::string_view noun);

// The mesh nodes a job keeps fixed and why (the report's fixed_nodes.by_reason).
struct FixedNodeSet {
  std::vector<int32_t> nodes;              // mesh node indices, ascending, distinct
  std::map<std::string, int64_t> reasons;  // reason -> mesh nodes it holds
};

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
// every node of the named sets `fix_sets` (--fix-set, client/named_sets.h; midside nodes too).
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
