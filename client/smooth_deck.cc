#include "client/smooth_deck.h"

#include <algorithm>
#include <string_view>
#include <utility>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_replace.h"
#include "core/cad/cad_geometry.h"
#include "core/common/input_file.h"
#include "core/common/status_macros.h"
#include "core/common/stopwatch.h"
#include "core/deck/deck_job.h"
#include "core/deck/deck_reader.h"
#include "core/io/mesh_files.h"
#include "core/selection/element_selection.h"
#include "core/selection/named_sets.h"
#include "proto/convert/selection_convert.h"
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
      return absl::InvalidArgumentError(
          absl::StrCat(file.string(), ":", n.line, ": node ", n.id, " is not a node of the mesh"));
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
                                    const std::vector<std::string>& fix_sets,
                                    std::string_view fix_set_flag) {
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
    RETURN_IF_ERROR(AddSetNodes(job.mesh.mesh, sets, fix_sets, fix_set_flag, job.fixed));
    // Every deck node of the sets stays where it was read, midside nodes included.
    const std::vector<int32_t> set_nodes = DeckSetNodes(job.deck, sets, fix_sets);
    job.listed_deck_nodes.insert(job.listed_deck_nodes.end(), set_nodes.begin(), set_nodes.end());
    Normalise(job.listed_deck_nodes);
  }
  return job;
}

absl::StatusOr<SmoothingJobInput> ReadDeckInput(
    const std::filesystem::path& geometry, double facet_deflection,
    const std::filesystem::path& deck_path, bool move_connected,
    const std::vector<ListedNodeId>& listed, const std::filesystem::path& fix_file,
    const std::vector<std::string>& fix_sets, SmoothOptions& options,
    std::optional<DeckJob>& deck_job, ProjectionClassification& projection, std::string* summary,
    std::string_view fix_set_flag) {
  const Stopwatch clock;
  ASSIGN_OR_RETURN(Brep brep,
                   cad::ReadJobGeometry(geometry, facet_deflection, &options.locate, summary));
  ASSIGN_OR_RETURN(DeckJob job, ReadDeckJob(deck_path, move_connected, listed, fix_file, fix_sets,
                                            fix_set_flag));
  ASSIGN_OR_RETURN(std::shared_ptr<const PreparedGeometry> prepared,
                   PrepareGeometry(std::move(brep)));
  SmoothingJobInput input;
  input.mesh = job.mesh.mesh;
  ASSIGN_OR_RETURN(projection, ClassifyByProjection(input.mesh, *prepared, options.locate));
  input.prepared = std::move(prepared);
  options.fixed_nodes = job.fixed.nodes;
  deck_job = std::move(job);
  input.t_read = clock.Seconds();
  return input;
}

absl::Status HoldUnselected(const std::string& select, const ShellMesh& mesh,
                            const deck::Deck* deck, const InputSets* sets, FixedNodeSet& fixed) {
  ASSIGN_OR_RETURN(ElementSelection selection, ParseElementSelection(select));
  RETURN_IF_ERROR(ReadSelectedElements(selection));
  return AddUnselectedNodes(mesh, deck, sets, selection, fixed);
}

bool NeedsSets(const std::vector<std::string>& fix_sets, const std::string& select) {
  return !fix_sets.empty() || select.rfind("set=", 0) == 0;
}

absl::StatusOr<FixedNodeSet*> HoldInputNodes(
    const std::filesystem::path& mesh_path, const ShellMesh& mesh, DeckJob* deck_job,
    const std::vector<ListedNodeId>& listed, const std::filesystem::path& fix_file,
    const std::vector<std::string>& fix_sets, const std::string& select,
    std::string_view fix_set_flag, FixedNodeSet& mesh_fixed, SmoothOptions& options) {
  if (deck_job == nullptr && !listed.empty()) {
    RETURN_IF_ERROR(AddListedMeshNodes(mesh, listed, fix_file, mesh_fixed));
    options.fixed_nodes = mesh_fixed.nodes;
  }
  std::optional<InputSets> sets;  // fix sets, a set= selection (and an Abaqus deck's pid=NAME)
  if (NeedsSets(fix_sets, select) || (deck_job != nullptr && !select.empty())) {
    if (deck_job != nullptr) {
      sets = DeckSets(deck_job->deck);
    } else {
      ASSIGN_OR_RETURN(sets, ReadInputSets(mesh_path));
    }
  }
  if (deck_job == nullptr && !fix_sets.empty()) {
    RETURN_IF_ERROR(AddSetNodes(mesh, *sets, fix_sets, fix_set_flag, mesh_fixed));
    options.fixed_nodes = mesh_fixed.nodes;
  }
  FixedNodeSet& fixed = deck_job != nullptr ? deck_job->fixed : mesh_fixed;
  if (!select.empty()) {
    RETURN_IF_ERROR(HoldUnselected(select, mesh, deck_job != nullptr ? &deck_job->deck : nullptr,
                                   sets ? &*sets : nullptr, fixed));
    options.fixed_nodes = fixed.nodes;
  }
  return &fixed;
}

absl::StatusOr<std::optional<ElementSelection>> HeldNodesToWire(
    const std::vector<std::string>& fix_sets, const std::string& select, v1::SmoothOptions* wire) {
  for (const std::string& name : fix_sets) wire->add_fix_sets(name);
  if (select.empty()) return std::optional<ElementSelection>();
  ASSIGN_OR_RETURN(ElementSelection parsed, ParseElementSelection(select));
  RETURN_IF_ERROR(ReadSelectedElements(parsed));
  if (parsed.kind == ElementSelection::Kind::kElements && parsed.elements.empty()) {
    return absl::InvalidArgumentError(absl::StrCat(parsed.label, ": selects no element"));
  }
  ToProto(parsed, wire->mutable_select());
  return std::optional<ElementSelection>(std::move(parsed));
}

std::optional<std::string> HeldNodesMessage(const std::optional<ElementSelection>& selection,
                                            const std::string& message,
                                            std::string_view fix_set_flag,
                                            const std::filesystem::path& mesh) {
  constexpr std::string_view kFixSets = "spec.options.fix_sets";
  constexpr std::string_view kElementIds = "spec.options.select.element_ids[";
  constexpr std::string_view kSelect = "spec.options.select";
  std::string out;
  if (message.rfind(kFixSets, 0) == 0) {
    out = absl::StrCat(std::string(fix_set_flag), message.substr(kFixSets.size()));
  } else if (selection && message.rfind(kElementIds, 0) == 0) {
    const size_t close = message.find(']', kElementIds.size());
    size_t i = 0;
    if (close == std::string::npos ||
        !absl::SimpleAtoi(message.substr(kElementIds.size(), close - kElementIds.size()), &i) ||
        i >= selection->elements.size()) {
      return std::nullopt;
    }
    out = absl::StrCat(selection->elements_file.string(), ":", selection->elements[i].line,
                       message.substr(close + 1));
  } else if (selection && message.rfind(kSelect, 0) == 0) {
    size_t end = kSelect.size();
    while (end < message.size() && message[end] != ':' && message[end] != ' ') ++end;
    out = absl::StrCat(selection->label, message.substr(end));
  } else {
    return std::nullopt;
  }
  return absl::StrReplaceAll(out, {{"mesh upload", mesh.string()}});
}

absl::StatusOr<SmoothingJobInput> ReadCadMeshInput(const std::filesystem::path& geometry,
                                                   double facet_deflection,
                                                   const std::filesystem::path& mesh,
                                                   SmoothOptions& options, std::string* summary) {
  const Stopwatch clock;
  ASSIGN_OR_RETURN(Brep brep,
                   cad::ReadJobGeometry(geometry, facet_deflection, &options.locate, summary));
  SmoothingJobInput input;
  ASSIGN_OR_RETURN(input.mesh, ReadMeshFile(mesh));
  input.brep = std::move(brep);
  input.t_read = clock.Seconds();
  return input;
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
