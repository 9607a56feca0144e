#include "core/selection/element_selection.h"

#include <algorithm>
#include <utility>

#include "absl/container/flat_hash_map.h"
#include "absl/container/flat_hash_set.h"
#include "absl/strings/match.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "core/common/status_macros.h"

namespace shellsmooth {

ElementSelection PartSelection(std::vector<std::string> items, std::string label) {
  ElementSelection out;
  out.kind = ElementSelection::Kind::kParts;
  out.label = std::move(label);
  for (const std::string& item : items) {
    int64_t id = 0;
    if (!absl::SimpleAtoi(item, &id) || id <= 0) {
      if (out.bad_part.empty()) out.bad_part = item;
      continue;
    }
    out.parts.push_back(id);
  }
  out.part_names = std::move(items);
  return out;
}

absl::StatusOr<ElementSelection> ParseElementSelection(std::string_view text) {
  const std::string label = absl::StrCat("--select ", absl::string_view(text.data(), text.size()));
  const absl::string_view value(text.data(), text.size());
  if (absl::StartsWith(value, "pid=")) {
    std::vector<std::string> items;
    for (absl::string_view item : absl::StrSplit(value.substr(4), ',')) {
      if (item.empty()) {
        return absl::InvalidArgumentError(absl::StrCat(label, ": an empty property id"));
      }
      items.emplace_back(item);
    }
    return PartSelection(std::move(items), label);
  }
  ElementSelection out;
  out.label = label;
  if (absl::StartsWith(value, "set=")) {
    out.kind = ElementSelection::Kind::kSets;
    ASSIGN_OR_RETURN(out.sets, ParseSetNames(text.substr(4), label));
    return out;
  }
  if (absl::StartsWith(value, "elements=") && value.size() > 9) {
    out.kind = ElementSelection::Kind::kElements;
    out.elements_file = std::string(value.substr(9));
    return out;
  }
  return absl::InvalidArgumentError(absl::StrCat(
      label, ": expected pid=ID[,ID...], elements=FILE (element ids) or set=NAME[,NAME...]"));
}

absl::Status ReadSelectedElements(ElementSelection& selection) {
  if (selection.kind != ElementSelection::Kind::kElements || selection.elements_file.empty()) {
    return absl::OkStatus();
  }
  ASSIGN_OR_RETURN(selection.elements,
                   ReadIdFile(selection.elements_file, "--select elements file", "element"));
  return absl::OkStatus();
}

absl::Status AddUnselectedNodes(const ShellMesh& mesh, const deck::Deck* input_deck,
                                const InputSets* sets, const ElementSelection& selection,
                                FixedNodeSet& fixed) {
  const int32_t n = mesh.NumElements();
  std::vector<bool> selected(static_cast<size_t>(n), false);
  const std::string& flag = selection.label;
  // A Nastran / LS-DYNA deck's shells give pid= their property ids (element e is shell e).
  std::vector<int64_t> parts;
  if (input_deck != nullptr && input_deck->format != deck::DeckFormat::kAbaqus) {
    parts.reserve(input_deck->shells.size());
    for (const deck::DeckShell& shell : input_deck->shells) parts.push_back(shell.part);
  }
  const std::vector<int64_t>* element_parts =
      parts.size() == static_cast<size_t>(n) && n > 0 ? &parts : nullptr;
  const bool section_names = sets != nullptr && !sets->section_sets.empty();
  if (selection.kind == ElementSelection::Kind::kSets) {
    if (sets == nullptr) {
      return absl::InvalidArgumentError(
          absl::StrCat(flag, ": this input has no named sets (decks and .msh files have)"));
    }
    RETURN_IF_ERROR(MarkSetElements(mesh, *sets, selection.sets, flag, selected));
  } else if (selection.kind == ElementSelection::Kind::kParts && section_names) {
    // Abaqus: pid=NAME is the element set a *SHELL SECTION assigns.
    for (const std::string& name : selection.part_names) {
      const std::string key = sets->Key(name);
      if (std::find(sets->section_sets.begin(), sets->section_sets.end(), key) ==
          sets->section_sets.end()) {
        std::vector<std::string> listed(sets->section_sets.begin(),
                                        sets->section_sets.begin() +
                                            std::min<size_t>(8, sets->section_sets.size()));
        return absl::InvalidArgumentError(absl::StrCat(
            flag, ": no *SHELL SECTION assigns an element set named '", name, "' (sections: ",
            absl::StrJoin(listed, ", "), sets->section_sets.size() > 8 ? ", ..." : "", ")"));
      }
    }
    RETURN_IF_ERROR(MarkSetElements(mesh, *sets, selection.part_names, flag, selected));
  } else if (selection.kind == ElementSelection::Kind::kParts) {
    if (!selection.bad_part.empty()) {
      return absl::InvalidArgumentError(absl::StrCat(
          flag, ": '", selection.bad_part, "' is not a property id (a positive integer)"));
    }
    if (element_parts == nullptr) {
      return absl::InvalidArgumentError(absl::StrCat(
          flag,
          ": this mesh has no property ids (pid= selects the shells of a Nastran or LS-DYNA "
          "deck by PID, of an Abaqus deck by *SHELL SECTION ELSET name); use elements=FILE or "
          "set=NAME"));
    }
    const absl::flat_hash_set<int64_t> wanted(selection.parts.begin(), selection.parts.end());
    absl::flat_hash_set<int64_t> seen;
    for (int32_t e = 0; e < n; ++e) {
      if (wanted.contains((*element_parts)[e])) {
        selected[e] = true;
        seen.insert((*element_parts)[e]);
      }
    }
    for (int64_t part : selection.parts) {
      if (!seen.contains(part)) {
        return absl::InvalidArgumentError(
            absl::StrCat(flag, ": no shell element has property ", part));
      }
    }
  } else {
    absl::flat_hash_map<int64_t, int32_t> index;
    index.reserve(static_cast<size_t>(n));
    for (int32_t e = 0; e < n; ++e) index.emplace(mesh.element_tags[e], e);
    for (size_t i = 0; i < selection.elements.size(); ++i) {
      const ListedNodeId& id = selection.elements[i];
      auto it = index.find(id.id);
      if (it == index.end()) {
        const std::string where = selection.elements_file.empty()
                                      ? absl::StrCat(flag, "[", i, "]")
                                      : absl::StrCat(selection.elements_file.string(), ":", id.line);
        return absl::InvalidArgumentError(
            absl::StrCat(where, ": element ", id.id, " is not an element of the mesh"));
      }
      selected[it->second] = true;
    }
  }
  if (std::find(selected.begin(), selected.end(), true) == selected.end()) {
    return absl::InvalidArgumentError(absl::StrCat(flag, ": selects no element"));
  }
  std::vector<bool> held(static_cast<size_t>(mesh.NumNodes()), false);
  for (int32_t e = 0; e < n; ++e) {
    if (selected[e]) continue;
    for (int k = 0; k < mesh.NumCorners(e); ++k) held[mesh.element_nodes[e][k]] = true;
  }
  int64_t count = 0;
  for (int32_t v = 0; v < mesh.NumNodes(); ++v) {
    if (!held[v]) continue;
    fixed.nodes.push_back(v);
    ++count;
  }
  std::sort(fixed.nodes.begin(), fixed.nodes.end());
  fixed.nodes.erase(std::unique(fixed.nodes.begin(), fixed.nodes.end()), fixed.nodes.end());
  if (count > 0) fixed.reasons[kNotSelectedReason] += count;
  return absl::OkStatus();
}

}  // namespace shellsmooth
