// Named sets of a deck (Deck::node_sets, Deck::element_sets) as the format parsers collect them:
// labels and inclusive label ranges (THRU, GENERATE), resolved to node / shell indices once the
// whole deck is read.
//
// Memory: a range costs what it holds, not its width (resolved by binary search in a sorted
// label table). Ranges can still make many sets of the same nodes out of few bytes, so the
// resolved members of all sets together are capped (SetStore::kMembersPerItem per node and
// shell, plus kMinMembers); sets beyond the cap are dropped with one warning.
#pragma once

#include <algorithm>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "core/deck/deck.h"

namespace shellsmooth::deck {

// Members of one set as written: labels and inclusive ranges of labels (lo <= hi). Repeated
// labels and ranges are dropped now and then, so that memory follows the distinct members
// rather than the input (a set listing one label ten million times).
struct SetLabels {
  std::vector<int64_t> ids;
  std::vector<std::pair<int64_t, int64_t>> ranges;
  void Add(int64_t id) {
    ids.push_back(id);
    if (ids.size() >= compact_ids_at) Compact(ids, compact_ids_at);
  }
  void AddRange(int64_t lo, int64_t hi) {
    if (lo > hi) std::swap(lo, hi);
    ranges.emplace_back(lo, hi);
    if (ranges.size() >= compact_ranges_at) Compact(ranges, compact_ranges_at);
  }

 private:
  template <typename T>
  static void Compact(std::vector<T>& v, size_t& at) {
    std::sort(v.begin(), v.end());
    v.erase(std::unique(v.begin(), v.end()), v.end());
    at = std::max(at, 2 * v.size());
  }
  size_t compact_ids_at = size_t{1} << 16, compact_ranges_at = size_t{1} << 16;
};

// (label, index) of the nodes or shells of one scope, sorted by label (a label may repeat: a
// part's shells).
using LabelTable = std::vector<std::pair<int64_t, int32_t>>;

// The nodes of `scope` (Deck::node_index).
LabelTable NodeLabelTable(const Deck& deck, int32_t scope);
// Every shell of the deck by its id (formats with one scope).
LabelTable ShellLabelTable(const Deck& deck);
// Every shell of the deck by its property / part id (DeckShell::part).
LabelTable PartLabelTable(const Deck& deck);

// Appends to `out` the indices of every entry of `table` whose label `labels` holds (unsorted,
// may repeat).
void ResolveLabels(const SetLabels& labels, const LabelTable& table, std::vector<int32_t>& out);

// Stores resolved sets into a deck within the memory cap (header).
class SetStore {
 public:
  static constexpr int64_t kMembersPerItem = 16;
  static constexpr int64_t kMinMembers = int64_t{1} << 22;

  explicit SetStore(Deck& deck);
  // Sorts and dedupes `members`, then adds them to node_sets / element_sets[name] (merged with
  // a set of that name already stored).
  void Store(bool element_set, const std::string& name, std::vector<int32_t> members);

 private:
  Deck& deck_;
  int64_t budget_ = 0;
  int64_t dropped_ = 0;
};

}  // namespace shellsmooth::deck
