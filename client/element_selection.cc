#include "client/element_selection.h"

#include <algorithm>

#include "absl/container/flat_hash_map.h"
#include "absl/container/flat_hash_set.h"
#include "absl/strings/match.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "core/common/status_macros.h"

namespace shellsmooth::cli {

absl::StatusOr<ElementSelection> ParseElementSelection(std::string_view text) {
  ElementSelection out;
  out.text = std::string(text);
  const absl::string_view value(text.data(), text.size());
  if (absl::StartsWith(value, "pid=")) {
    out.kind = ElementSelection::Kind::kParts;
    for (absl::string_view item : absl::StrSplit(value.substr(4), ',')) {
      if (item.empty()) {
        return absl::InvalidArgumentError(
            absl::StrCat("--select ", out.text, ": an empty property id"));
      }
      out.part_names.emplace_back(item);
      int64_t id = 0;
      if (!absl::SimpleAtoi(item, &id) || id <= 0) {
        if (out.bad_part.empty()) out.bad_part = std::string(item);
        continue;
      }
      out.parts.push_back(id);
    }
    return out;
  }
  if (absl::StartsWith(value, "set=")) {
    out.kind = ElementSelection::Kind::kSets;
    ASSIGN_OR_RETURN(out.sets, ParseSetNames(text.substr(4), absl::StrCat("--select ", out.text)));
    return out;
  }
  if (absl::StartsWith(value, "elements=") && value.size() > 9) {
    out.kind = ElementSelection::Kind::kElements;
    out.elements_file = std::string(value.substr(9));
    return out;
  }
  return absl::InvalidArgumentError(absl::StrCat(
      "--select ", out.text,
      ": expected pid=ID[,ID...], elements=FILE (element ids) or set=NAME[,NAME...]"));
}

absl::Status AddUnselectedNodes(const ShellMesh& mesh, const std::vector<int64_t>* element_parts,
                                const InputSets* sets, const ElementSelection& selection,
                                FixedNodeSet& fixed) {
  const int32_t n = mesh.NumElements();
  std::vector<bool> selected(static_cast<size_t>(n), false);
  const std::string flag = absl::StrCat("--select ", selection.text);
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
            absl::StrCat("--select ", selection.text, ": no shell element has property ", part));
      }
    }
  } else {
    ASSIGN_OR_RETURN(std::vector<ListedNodeId> ids,
                     ReadIdFile(selection.elements_file, "--select elements file", "element"));
    absl::flat_hash_map<int64_t, int32_t> index;
    index.reserve(static_cast<size_t>(n));
    for (int32_t e = 0; e < n; ++e) index.emplace(mesh.element_tags[e], e);
    for (const ListedNodeId& id : ids) {
      auto it = index.find(id.id);
      if (it == index.end()) {
        return absl::InvalidArgumentError(absl::StrCat(selection.elements_file.string(), ":",
                                                       id.line, ": element ", id.id,
                                                       " is not an element of the mesh"));
      }
      selected[it->second] = true;
    }
  }
  if (std::find(selected.begin(), selected.end(), true) == selected.end()) {
    return absl::InvalidArgumentError(
        absl::StrCat("--select ", selection.text, ": selects no element"));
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

}  // namespace shellsmooth::cli
