// `shellsmooth smooth` and `shellsmooth batch` on an analysis deck (docs/cli.md "Analysis decks"):
// the deck read whole (core/deck), its shells as the mesh to smooth, the nodes that stay fixed
// (connection nodes by default, the --fix-nodes list, named sets, a --select's outside) with their
// reasons, and the same deck written back with only the moved nodes' coordinate fields rewritten
// and the midside nodes of second-order shells put on the geometry. The steps both commands share
// live here, once.
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "absl/status/statusor.h"
#include "core/deck/deck.h"
#include "core/deck/deck_mesh.h"
#include "core/geometry/classify_by_projection.h"
#include "core/geometry/prepared_geometry.h"
#include "core/mesh/shell_mesh.h"
#include "core/pipeline/smooth_options.h"
#include "core/pipeline/smoothing_job.h"
#include "core/selection/element_selection.h"
#include "core/selection/fixed_node_set.h"
#include "core/selection/id_file.h"
#include "shellsmooth/v1/smoothing.pb.h"

namespace shellsmooth {
struct InputSets;  // core/selection/named_sets.h
}  // namespace shellsmooth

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
// every node of the named sets `fix_sets` (--fix-set, core/selection/named_sets.h; midside nodes
// too). Errors name file, line and card (the deck reader's), the --fix-nodes file and line, or the
// set (under `fix_set_flag`: "--fix-set", batch's "fix-set=").
absl::StatusOr<DeckJob> ReadDeckJob(const std::filesystem::path& path, bool move_connected,
                                    const std::vector<ListedNodeId>& listed,
                                    const std::filesystem::path& fix_file,
                                    const std::vector<std::string>& fix_sets = {},
                                    std::string_view fix_set_flag = "--fix-set");

// A deck job's inputs (`smooth` and `batch` in-process on a deck): the geometry read
// (cad::ReadJobGeometry, core/cad/cad_geometry.h, with `facet_deflection`, its tolerances into
// `options.locate`; `summary`, if given, gets its one-line description) and prepared, the deck read
// whole (ReadDeckJob), its shell mesh classified by projection into `projection` (so that each
// shell's face is known for its midside nodes) and the fixed nodes into `options.fixed_nodes`; the
// deck job into `deck_job`.
absl::StatusOr<SmoothingJobInput> ReadDeckInput(
    const std::filesystem::path& geometry, double facet_deflection,
    const std::filesystem::path& deck_path, bool move_connected,
    const std::vector<ListedNodeId>& listed, const std::filesystem::path& fix_file,
    const std::vector<std::string>& fix_sets, SmoothOptions& options,
    std::optional<DeckJob>& deck_job, ProjectionClassification& projection,
    std::string* summary = nullptr, std::string_view fix_set_flag = "--fix-set");

// Moves the deck's nodes to the smoothed `mesh` (one position per mesh node, classified by
// projection on `geometry`: element_face holds face tags) and places the midside nodes of
// second-order shells at the middle of their edges, projected on the shell's face; nodes of the
// --fix-nodes list stay. Returns the number of midside nodes moved.
absl::StatusOr<int64_t> ApplySmoothedMesh(DeckJob& job, const ShellMesh& mesh,
                                          const PreparedGeometry& geometry);

// --select (client/element_selection.h): the nodes touching unselected elements into `fixed`. A
// deck's shells give pid= its property ids (Nastran PID, LS-DYNA PID; an Abaqus deck's *SHELL
// SECTION element sets by name); a mesh file has none (`deck` null). `sets`: the input's named
// sets (set=), null when not read. Errors (InvalidArgument) name "--select SPEC".
absl::Status HoldUnselected(const std::string& select, const ShellMesh& mesh,
                            const deck::Deck* deck, const InputSets* sets, FixedNodeSet& fixed);

// The nodes a job's input holds besides a deck's own (ReadDeckJob fixed its connection nodes, its
// --fix-nodes and --fix-set nodes already): on a mesh file (`deck_job` null) the ids of `listed`
// (from `fix_file`) and the sets `fix_sets` (read from `mesh_path`, errors under
// `fix_set_flag`) into `mesh_fixed`; on both the nodes the selection `select` (may be empty)
// holds. `options.fixed_nodes` becomes the held set. Returns it: deck_job->fixed or mesh_fixed.
absl::StatusOr<FixedNodeSet*> HoldInputNodes(
    const std::filesystem::path& mesh_path, const ShellMesh& mesh, DeckJob* deck_job,
    const std::vector<ListedNodeId>& listed, const std::filesystem::path& fix_file,
    const std::vector<std::string>& fix_sets, const std::string& select,
    std::string_view fix_set_flag, FixedNodeSet& mesh_fixed, SmoothOptions& options);

// Whether the input's named sets are needed: sets to fix or a `set=` selection.
bool NeedsSets(const std::vector<std::string>& fix_sets, const std::string& select);

// --server: the sets `fix_sets` and the selection `select` (may be empty) into `wire`
// (SmoothOptions.fix_sets / select) for the server to resolve on the upload; an `elements=`
// file is read here and its ids sent. Returns the parsed selection (nullopt without one).
// InvalidArgument for a bad selection, an unreadable or empty elements file.
absl::StatusOr<std::optional<ElementSelection>> HeldNodesToWire(
    const std::vector<std::string>& fix_sets, const std::string& select, v1::SmoothOptions* wire);

// A server error about SmoothOptions.fix_sets / select in the words of the in-process run: the
// wire field named by its flag ("spec.options.fix_sets" -> `fix_set_flag`,
// "spec.options.select.sets" -> the selection's label, "--select set=A"), an element id by its
// file and line ("spec.options.select.element_ids[3]" -> "elements.txt:4") and the upload by
// `mesh`. nullopt for other messages.
std::optional<std::string> HeldNodesMessage(const std::optional<ElementSelection>& selection,
                                            const std::string& message,
                                            std::string_view fix_set_flag,
                                            const std::filesystem::path& mesh);

// A mesh file's job inputs on a CAD geometry (cad::ReadJobGeometry with `facet_deflection`, its
// tolerances into `options.locate`; `summary`, if not null, receives the tessellation summary),
// the geometry read first as ReadSmoothingJobFiles does.
absl::StatusOr<SmoothingJobInput> ReadCadMeshInput(const std::filesystem::path& geometry,
                                                   double facet_deflection,
                                                   const std::filesystem::path& mesh,
                                                   SmoothOptions& options, std::string* summary);

// The report's fixed_nodes.by_reason from `fixed` (total comes from the options: ToProto).
void AddFixedNodeReasons(const FixedNodeSet& fixed, v1::SmoothingReport* report);

}  // namespace shellsmooth::cli
