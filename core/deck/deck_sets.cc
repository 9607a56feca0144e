#include "core/deck/deck_sets.h"

#include <algorithm>

#include "absl/strings/str_cat.h"

namespace shellsmooth::deck {

LabelTable NodeLabelTable(const Deck& deck, int32_t scope) {
  LabelTable table;
  for (const auto& [key, index] : deck.node_index) {
    if (key.first == scope) table.emplace_back(key.second, index);
  }
  std::sort(table.begin(), table.end());
  return table;
}

LabelTable ShellLabelTable(const Deck& deck) {
  LabelTable table;
  table.reserve(deck.shells.size());
  for (size_t s = 0; s < deck.shells.size(); ++s) {
    table.emplace_back(deck.shells[s].id, static_cast<int32_t>(s));
  }
  std::sort(table.begin(), table.end());
  return table;
}

LabelTable PartLabelTable(const Deck& deck) {
  LabelTable table;
  table.reserve(deck.shells.size());
  for (size_t s = 0; s < deck.shells.size(); ++s) {
    table.emplace_back(deck.shells[s].part, static_cast<int32_t>(s));
  }
  std::sort(table.begin(), table.end());
  return table;
}

void ResolveLabels(const SetLabels& labels, const LabelTable& table, std::vector<int32_t>& out) {
  const auto by_label = [](const std::pair<int64_t, int32_t>& entry, int64_t label) {
    return entry.first < label;
  };
  for (int64_t id : labels.ids) {
    for (auto it = std::lower_bound(table.begin(), table.end(), id, by_label);
         it != table.end() && it->first == id; ++it) {
      out.push_back(it->second);
    }
  }
  for (const auto& [lo, hi] : labels.ranges) {
    for (auto it = std::lower_bound(table.begin(), table.end(), lo, by_label);
         it != table.end() && it->first <= hi; ++it) {
      out.push_back(it->second);
    }
  }
}

SetStore::SetStore(Deck& deck)
    : deck_(deck),
      budget_(kMinMembers +
              kMembersPerItem * static_cast<int64_t>(deck.nodes.size() + deck.shells.size())) {}

void SetStore::Store(bool element_set, const std::string& name, std::vector<int32_t> members) {
  std::vector<int32_t>& set = (element_set ? deck_.element_sets : deck_.node_sets)[name];
  set.insert(set.end(), members.begin(), members.end());
  std::sort(set.begin(), set.end());
  set.erase(std::unique(set.begin(), set.end()), set.end());
  budget_ -= static_cast<int64_t>(members.size());
  if (budget_ < 0) {
    // Over the cap: this set is not kept (the warning names the first one dropped).
    if (dropped_++ == 0) {
      deck_.Warn(absl::StrCat(deck_.files[0].name,
                              ": the named sets hold more members in total than the deck has "
                              "nodes and shells times ",
                              kMembersPerItem, "; set ", name, " and any later ones are not kept"));
    }
    (element_set ? deck_.element_sets : deck_.node_sets).erase(name);
  }
}

}  // namespace shellsmooth::deck
