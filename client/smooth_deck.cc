#include "client/smooth_deck.h"

#include <algorithm>
#include <string_view>
#include <utility>

#include "absl/strings/str_cat.h"
#include "core/common/input_file.h"
#include "core/common/status_macros.h"
#include "core/deck/deck_job.h"
#include "core/deck/deck_reader.h"
#include "core/selection/named_sets.h"
#include "proto/convert/smoothing_convert.h"

namespace shellsmooth::cli {
namespace {

void Normalise(std::vector<int32_t>& nodes) {
  std::sort(nodes.begin(), nodes.end());
  nodes.erase(std::unique(nodes.begin(), nodes.end()), nodes.end());
}

}  // namespace

absl::StatusOr<std::vector<ListedNodeId>> ReadNodeIdFile(const std::filesystem::path& path) {
  return ReadIdFile(path, "--fix-nodes file", "node");
}

absl::Status AddListedMeshNodes(const ShellMesh& mesh, const std::vector<ListedNodeId>& listed,
                                const std::filesystem::path& file, FixedNodeSet& fixed) {
  const absl::flat_hash_map<int64_t, int32_t>* index = &mesh.node_index;
  absl::flat_hash_map<int64_t, int32_t> own;
  if (mesh.node_index.size() != mesh.node_tags.size()) {
    for (int32_t v = 0; v < mesh.NumNodes(); ++v) own.emplace(mesh.node_tags[v], v);
    index = &own;
  }
  std::vector<int32_t> added;
  for (const ListedNodeId& n : listed) {
    auto it = index->find(n.id);
    if (it == index->end()) {
      return absl::InvalidArgumentError(absl::StrCat(file.string(), ":", n.line, ": node ", n.id,
                                                     " is not a node of the mesh"));
    }
    added.push_back(it->second);
  }
  Normalise(added);
  fixed.reasons[kFixNodesReason] += static_cast<int64_t>(added.size());
  fixed.nodes.insert(fixed.nodes.end(), added.begin(), added.end());
  Normalise(fixed.nodes);
  return absl::OkStatus();
}

absl::StatusOr<DeckJob> ReadDeckJob(const std::filesystem::path& path, bool move_connected,
                                    const std::vector<ListedNodeId>& listed,
                                    const std::filesystem::path& fix_file,
                                    const std::vector<std::string>& fix_sets) {
  DeckJob job;
  job.move_connected = move_connected;
  ASSIGN_OR_RETURN(job.deck, deck::ReadDeckFile(path));
  ASSIGN_OR_RETURN(job.mesh, deck::BuildDeckMesh(job.deck));
  if (job.mesh.mesh.NumElements() == 0) {
    return absl::InvalidArgumentError(
        absl::StrCat(path.string(), ": the deck has no shell elements to smooth"));
  }
  // The fixed-node rules the server applies too (core/deck/deck_job.h).
  deck::DeckFixedNodes fixed = deck::ConnectionFixedNodes(job.deck, job.mesh, move_connected);
  std::vector<int32_t> listed_nodes;
  for (const ListedNodeId& n : listed) {
    const int32_t d = job.deck.NodeIndex(n.id);
    if (d < 0) {
      return absl::InvalidArgumentError(absl::StrCat(fix_file.string(), ":", n.line, ": node ",
                                                     n.id, " is not a node of the deck"));
    }
    listed_nodes.push_back(d);
  }
  if (!listed.empty()) {
    deck::AddListedDeckNodes(job.mesh, std::move(listed_nodes), kFixNodesReason, fixed);
  }
  job.fixed.nodes = std::move(fixed.nodes);
  job.fixed.reasons = std::move(fixed.reasons);
  job.listed_deck_nodes = std::move(fixed.listed_deck_nodes);
  if (!fix_sets.empty()) {
    const InputSets sets = DeckSets(job.deck);
    RETURN_IF_ERROR(AddSetNodes(job.mesh.mesh, sets, fix_sets, "--fix-set", job.fixed));
    // Every deck node of the sets stays where it was read, midside nodes included.
    const std::vector<int32_t> set_nodes = DeckSetNodes(job.deck, sets, fix_sets);
    job.listed_deck_nodes.insert(job.listed_deck_nodes.end(), set_nodes.begin(), set_nodes.end());
    Normalise(job.listed_deck_nodes);
  }
  return job;
}

absl::StatusOr<int64_t> ApplySmoothedMesh(DeckJob& job, const ShellMesh& mesh,
                                          const PreparedGeometry& geometry) {
  // A midside node goes onto the face its shell was classified on (element s of the mesh is
  // shell s of the deck).
  const deck::ProjectPoint project = [&](const Vec3& p, int32_t shell) {
    if (shell < 0 || shell >= mesh.NumElements()) return p;
    const int face = geometry.brep.FaceIndex(mesh.element_face[shell]);
    const FaceLocator* locator = face >= 0 ? geometry.index.face(face) : nullptr;
    return locator != nullptr ? locator->Closest(p).point : p;
  };
  return deck::ApplySmoothedPositions(job.mesh, mesh.xyz, project, job.move_connected,
                                      job.listed_deck_nodes, job.deck);
}

void AddFixedNodeReasons(const FixedNodeSet& fixed, v1::SmoothingReport* report) {
  SetFixedNodes(static_cast<int64_t>(fixed.nodes.size()), fixed.reasons, report);
}

}  // namespace shellsmooth::cli
