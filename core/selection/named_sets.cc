#include "core/selection/named_sets.h"

#include <algorithm>
#include <set>
#include <utility>

#include "absl/container/flat_hash_map.h"
#include "absl/container/flat_hash_set.h"
#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "absl/strings/strip.h"
#include "core/common/status_macros.h"
#include "core/deck/deck_reader.h"
#include "core/io/msh_reader.h"

namespace shellsmooth {
namespace {

constexpr size_t kNamesListed = 8;

// This Abseil's string_view is its own type.
absl::string_view A(std::string_view s) { return absl::string_view(s.data(), s.size()); }

void Normalise(std::vector<int64_t>& ids) {
  std::sort(ids.begin(), ids.end());
  ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
}

// "A, B, C, ... (12 sets)" of the sets of `sets`, for an unknown name.
std::string Available(const InputSets& sets) {
  std::vector<std::string> names;
  for (const auto& [name, ids] : sets.node_sets) names.push_back(name);
  for (const auto& [name, ids] : sets.element_sets) names.push_back(name);
  std::sort(names.begin(), names.end());
  names.erase(std::unique(names.begin(), names.end()), names.end());
  if (names.empty()) return absl::StrCat(sets.source, " defines no named set");
  const size_t total = names.size();
  if (names.size() > kNamesListed) names.resize(kNamesListed);
  return absl::StrCat("sets of ", sets.source, ": ", absl::StrJoin(names, ", "),
                      total > kNamesListed ? absl::StrCat(", ... (", total, " sets)") : "");
}

absl::Status Unknown(const InputSets& sets, std::string_view flag, std::string_view name) {
  return absl::InvalidArgumentError(absl::StrCat(A(flag), ": no node or element set named '",
                                                 A(name), "' (", Available(sets), ")"));
}

// node tag -> mesh node (node_index when it is built).
absl::flat_hash_map<int64_t, int32_t> NodeLookup(const ShellMesh& mesh) {
  if (mesh.node_index.size() == mesh.node_tags.size()) return mesh.node_index;
  absl::flat_hash_map<int64_t, int32_t> index;
  for (int32_t v = 0; v < mesh.NumNodes(); ++v) index.emplace(mesh.node_tags[v], v);
  return index;
}

}  // namespace

std::string InputSets::Key(std::string_view name) const {
  std::string key(absl::StripAsciiWhitespace(A(name)));
  if (upper_case) absl::AsciiStrToUpper(&key);
  return key;
}

InputSets DeckSets(const deck::Deck& d) {
  InputSets sets;
  sets.source = d.files.empty() ? "the deck" : d.files[0].name;
  sets.upper_case = d.format == deck::DeckFormat::kAbaqus;
  for (const auto& [name, nodes] : d.node_sets) {
    std::vector<int64_t>& ids = sets.node_sets[name];
    for (int32_t n : nodes) ids.push_back(d.nodes[n].id);
    Normalise(ids);
  }
  for (const auto& [name, shells] : d.element_sets) {
    std::vector<int64_t>& ids = sets.element_sets[name];
    for (int32_t s : shells) ids.push_back(d.shells[s].id);
    Normalise(ids);
  }
  sets.section_sets = d.section_sets;
  return sets;
}

InputSets MshSets(const MshDocument& doc, std::string source) {
  InputSets sets;
  sets.source = std::move(source);
  // (dim, physical tag) -> entity tags of that dimension.
  std::map<std::pair<int, int>, std::vector<int>> groups;
  auto add_entities = [&](int dim, const auto& entities) {
    for (const auto& entity : entities) {
      for (int tag : entity.physical_tags) {
        groups[{dim, tag < 0 ? -tag : tag}].push_back(entity.tag);
      }
    }
  };
  const Topology& topology = doc.entities;
  add_entities(0, topology.points);
  add_entities(1, topology.curves);
  add_entities(2, topology.surfaces);
  add_entities(3, topology.volumes);
  std::map<std::pair<int, int>, std::string> names;
  for (const MshPhysicalName& p : doc.physical_names) names[{p.dim, p.tag}] = p.name;
  // Entities by (dim, tag) -> node blocks / element blocks.
  std::map<std::pair<int, int>, std::vector<const MshNodeBlock*>> node_blocks;
  std::map<std::pair<int, int>, std::vector<const MshElementBlock*>> element_blocks;
  for (const MshNodeBlock& b : doc.node_blocks) {
    node_blocks[{b.entity_dim, b.entity_tag}].push_back(&b);
  }
  for (const MshElementBlock& b : doc.element_blocks) {
    element_blocks[{b.entity_dim, b.entity_tag}].push_back(&b);
  }
  for (const auto& [group, entity_tags] : groups) {
    const auto [dim, tag] = group;
    std::vector<int64_t> nodes, elements;
    // The group's entities and (for nodes classified on their boundary) their closure.
    std::set<std::pair<int, int>> closure;
    for (int e : entity_tags) {
      closure.insert({dim, e});
      if (dim == 2) {
        const int s = topology.SurfaceIndex(e);
        if (s < 0) continue;
        for (int c : topology.surfaces[s].bounding_curves) closure.insert({1, c < 0 ? -c : c});
      }
    }
    for (const auto& [d, e] : std::set<std::pair<int, int>>(closure)) {
      if (d != 1) continue;
      const int c = topology.CurveIndex(e);
      if (c < 0) continue;
      for (int p : topology.curves[c].bounding_points) closure.insert({0, p < 0 ? -p : p});
    }
    for (const auto& entity : closure) {
      if (auto it = node_blocks.find(entity); it != node_blocks.end()) {
        for (const MshNodeBlock* b : it->second)
          nodes.insert(nodes.end(), b->tags.begin(), b->tags.end());
      }
    }
    for (int e : entity_tags) {
      auto it = element_blocks.find({dim, e});
      if (it == element_blocks.end()) continue;
      for (const MshElementBlock* b : it->second) {
        nodes.insert(nodes.end(), b->node_tags.begin(), b->node_tags.end());
        if (dim == 2) elements.insert(elements.end(), b->tags.begin(), b->tags.end());
      }
    }
    std::vector<std::string> keys = {absl::StrCat(tag)};
    if (auto it = names.find(group); it != names.end() && !it->second.empty()) {
      keys.push_back(it->second);
    }
    for (const std::string& key : keys) {
      std::vector<int64_t>& n = sets.node_sets[key];
      n.insert(n.end(), nodes.begin(), nodes.end());
      Normalise(n);
      if (dim == 2) {
        std::vector<int64_t>& el = sets.element_sets[key];
        el.insert(el.end(), elements.begin(), elements.end());
        Normalise(el);
      }
    }
  }
  return sets;
}

absl::StatusOr<InputSets> ReadInputSets(const std::filesystem::path& path) {
  if (deck::DeckFormatFromPath(path).has_value()) {
    ASSIGN_OR_RETURN(deck::Deck d, deck::ReadDeckFile(path));
    return DeckSets(d);
  }
  std::string ext = path.extension().string();
  if (absl::AsciiStrToLower(ext) == ".gz") ext = path.stem().extension().string();
  if (absl::AsciiStrToLower(ext) != ".msh") {
    return absl::InvalidArgumentError(
        absl::StrCat(path.string(), ": named sets are read from decks and .msh files only"));
  }
  ASSIGN_OR_RETURN(MshDocument doc, ReadMshFile(path));
  return MshSets(doc, path.string());
}

absl::StatusOr<std::vector<std::string>> ParseSetNames(std::string_view text,
                                                       std::string_view flag) {
  std::vector<std::string> names;
  for (absl::string_view item : absl::StrSplit(A(text), ',')) {
    item = absl::StripAsciiWhitespace(item);
    if (item.empty()) {
      return absl::InvalidArgumentError(
          absl::StrCat(A(flag), " '", A(text), "': expected NAME[,NAME...] (an empty set name)"));
    }
    names.emplace_back(item);
  }
  return names;
}

absl::Status AddSetNodes(const ShellMesh& mesh, const InputSets& sets,
                         const std::vector<std::string>& names, std::string_view flag,
                         FixedNodeSet& fixed) {
  const absl::flat_hash_map<int64_t, int32_t> index = NodeLookup(mesh);
  absl::flat_hash_map<int64_t, int32_t> element_index;
  for (const std::string& name : names) {
    const std::string key = sets.Key(name);
    std::vector<int32_t> added;
    if (auto it = sets.node_sets.find(key); it != sets.node_sets.end()) {
      for (int64_t id : it->second) {
        auto n = index.find(id);
        if (n != index.end()) added.push_back(n->second);
      }
    } else if (auto el = sets.element_sets.find(key); el != sets.element_sets.end()) {
      if (element_index.empty()) {
        for (int32_t e = 0; e < mesh.NumElements(); ++e)
          element_index.emplace(mesh.element_tags[e], e);
      }
      for (int64_t id : el->second) {
        auto e = element_index.find(id);
        if (e == element_index.end()) continue;
        for (int k = 0; k < mesh.NumCorners(e->second); ++k) {
          added.push_back(mesh.element_nodes[e->second][k]);
        }
      }
    } else {
      return Unknown(sets, flag, name);
    }
    std::sort(added.begin(), added.end());
    added.erase(std::unique(added.begin(), added.end()), added.end());
    if (added.empty()) {
      return absl::InvalidArgumentError(absl::StrCat(A(flag), ": set '", name, "' of ", sets.source,
                                                     " holds no node of the smoothed mesh"));
    }
    fixed.reasons[absl::StrCat(kFixSetReason, " ", key)] += static_cast<int64_t>(added.size());
    fixed.nodes.insert(fixed.nodes.end(), added.begin(), added.end());
  }
  std::sort(fixed.nodes.begin(), fixed.nodes.end());
  fixed.nodes.erase(std::unique(fixed.nodes.begin(), fixed.nodes.end()), fixed.nodes.end());
  return absl::OkStatus();
}

std::vector<int32_t> DeckSetNodes(const deck::Deck& deck, const InputSets& sets,
                                  const std::vector<std::string>& names) {
  std::vector<int32_t> out;
  for (const std::string& name : names) {
    const std::string key = sets.Key(name);
    if (auto it = deck.node_sets.find(key); it != deck.node_sets.end()) {
      out.insert(out.end(), it->second.begin(), it->second.end());
    } else if (auto el = deck.element_sets.find(key); el != deck.element_sets.end()) {
      for (int32_t shell : el->second) {
        for (int32_t d : deck.shells[shell].nodes) {
          if (d >= 0) out.push_back(d);
        }
      }
    }
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

absl::Status MarkSetElements(const ShellMesh& mesh, const InputSets& sets,
                             const std::vector<std::string>& names, std::string_view flag,
                             std::vector<bool>& selected) {
  selected.resize(static_cast<size_t>(mesh.NumElements()), false);
  absl::flat_hash_map<int64_t, int32_t> element_index;
  absl::flat_hash_map<int64_t, int32_t> node_index;
  for (const std::string& name : names) {
    const std::string key = sets.Key(name);
    if (auto el = sets.element_sets.find(key); el != sets.element_sets.end()) {
      if (element_index.empty()) {
        for (int32_t e = 0; e < mesh.NumElements(); ++e)
          element_index.emplace(mesh.element_tags[e], e);
      }
      for (int64_t id : el->second) {
        auto e = element_index.find(id);
        if (e != element_index.end()) selected[e->second] = true;
      }
    } else if (auto it = sets.node_sets.find(key); it != sets.node_sets.end()) {
      if (node_index.empty()) node_index = NodeLookup(mesh);
      std::vector<bool> in(static_cast<size_t>(mesh.NumNodes()), false);
      for (int64_t id : it->second) {
        auto n = node_index.find(id);
        if (n != node_index.end()) in[n->second] = true;
      }
      for (int32_t e = 0; e < mesh.NumElements(); ++e) {
        bool all = true;
        for (int k = 0; k < mesh.NumCorners(e) && all; ++k) all = in[mesh.element_nodes[e][k]];
        if (all) selected[e] = true;
      }
    } else {
      return Unknown(sets, flag, name);
    }
  }
  return absl::OkStatus();
}

}  // namespace shellsmooth
