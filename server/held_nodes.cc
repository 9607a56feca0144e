#include "server/held_nodes.h"

#include <algorithm>
#include <utility>

#include "absl/strings/str_cat.h"
#include "core/common/status_macros.h"
#include "proto/convert/selection_convert.h"

namespace shellsmooth::server {
namespace {

constexpr char kFixSetsField[] = "spec.options.fix_sets";
constexpr char kSelectField[] = "spec.options.select";

}  // namespace

bool HeldNodeOptions::NeedsSets() const {
  return !fix_sets.empty() ||
         (select.has_value() && (select->kind == ElementSelection::Kind::kSets ||
                                 select->kind == ElementSelection::Kind::kParts));
}

absl::StatusOr<HeldNodeOptions> ReadHeldNodeOptions(const v1::SmoothOptions& options) {
  HeldNodeOptions held;
  held.tags.assign(options.fixed_node_tags().begin(), options.fixed_node_tags().end());
  for (int i = 0; i < options.fix_sets_size(); ++i) {
    if (options.fix_sets(i).empty()) {
      return absl::InvalidArgumentError(
          absl::StrCat(kFixSetsField, "[", i, "]: an empty set name"));
    }
    held.fix_sets.push_back(options.fix_sets(i));
  }
  if (options.has_select()) {
    ASSIGN_OR_RETURN(held.select, FromProto(options.select(), kSelectField));
  }
  return held;
}

absl::Status AddHeldMeshNodes(ShellMesh& mesh, const InputSets* sets, const HeldNodeOptions& held,
                              FixedNodeSet& fixed) {
  if (held.NeedsSets() && sets == nullptr) {
    return absl::InternalError("the upload's named sets were not read");
  }
  if (!held.tags.empty()) {
    if (mesh.node_index.size() != mesh.node_tags.size()) mesh.BuildNodeIndex();
    std::vector<int32_t> nodes;
    nodes.reserve(held.tags.size());
    for (size_t i = 0; i < held.tags.size(); ++i) {
      const int32_t node = mesh.NodeIndex(held.tags[i]);
      if (node < 0) {
        return absl::InvalidArgumentError(
            absl::StrCat("spec.options.fixed_node_tags[", i, "]: node tag ", held.tags[i],
                         " is not a node of the mesh"));
      }
      nodes.push_back(node);
    }
    std::sort(nodes.begin(), nodes.end());
    nodes.erase(std::unique(nodes.begin(), nodes.end()), nodes.end());
    fixed.reasons[kFixedNodeTagsReason] += static_cast<int64_t>(nodes.size());
    fixed.nodes.insert(fixed.nodes.end(), nodes.begin(), nodes.end());
    std::sort(fixed.nodes.begin(), fixed.nodes.end());
    fixed.nodes.erase(std::unique(fixed.nodes.begin(), fixed.nodes.end()), fixed.nodes.end());
  }
  if (!held.fix_sets.empty()) {
    RETURN_IF_ERROR(AddSetNodes(mesh, *sets, held.fix_sets, kFixSetsField, fixed));
  }
  if (held.select.has_value()) {
    RETURN_IF_ERROR(AddUnselectedNodes(mesh, nullptr, sets, *held.select, fixed));
  }
  return absl::OkStatus();
}

absl::Status AddHeldDeckNodes(const deck::Deck& deck, const deck::DeckMesh& mesh,
                              const HeldNodeOptions& held, deck::DeckFixedNodes& fixed) {
  if (held.fix_sets.empty() && !held.select.has_value()) return absl::OkStatus();
  const InputSets sets = DeckSets(deck);
  FixedNodeSet added{std::move(fixed.nodes), std::move(fixed.reasons)};
  absl::Status status = absl::OkStatus();
  if (!held.fix_sets.empty()) {
    status = AddSetNodes(mesh.mesh, sets, held.fix_sets, kFixSetsField, added);
    if (status.ok()) {
      // Every deck node of the sets stays where it was read, midside nodes included.
      const std::vector<int32_t> listed = DeckSetNodes(deck, sets, held.fix_sets);
      fixed.listed_deck_nodes.insert(fixed.listed_deck_nodes.end(), listed.begin(), listed.end());
      std::sort(fixed.listed_deck_nodes.begin(), fixed.listed_deck_nodes.end());
      fixed.listed_deck_nodes.erase(
          std::unique(fixed.listed_deck_nodes.begin(), fixed.listed_deck_nodes.end()),
          fixed.listed_deck_nodes.end());
    }
  }
  if (status.ok() && held.select.has_value()) {
    status = AddUnselectedNodes(mesh.mesh, &deck, &sets, *held.select, added);
  }
  fixed.nodes = std::move(added.nodes);
  fixed.reasons = std::move(added.reasons);
  return status;
}

int64_t InputSetsBytes(const InputSets& sets) {
  int64_t bytes = static_cast<int64_t>(sizeof(InputSets) + sets.source.size());
  constexpr int64_t kMapNode = 64;  // a std::map node's own overhead, about
  for (const auto* group : {&sets.node_sets, &sets.element_sets}) {
    for (const auto& [name, ids] : *group) {
      bytes += kMapNode + static_cast<int64_t>(name.size() + ids.capacity() * sizeof(int64_t));
    }
  }
  for (const std::string& name : sets.section_sets) {
    bytes += static_cast<int64_t>(sizeof(std::string) + name.size());
  }
  return bytes;
}

}  // namespace shellsmooth::server
