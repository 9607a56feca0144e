#include "core/deck/connection_nodes.h"

#include <algorithm>
#include <tuple>
#include <utility>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "core/deck/deck_text.h"

namespace shellsmooth::deck {

void PendingReferences::Compact() {
  std::sort(ids_.begin(), ids_.end(), [](const Id& a, const Id& b) {
    return std::tie(a.scope, a.id, a.name) < std::tie(b.scope, b.id, b.name);
  });
  ids_.erase(std::unique(ids_.begin(), ids_.end(),
                         [](const Id& a, const Id& b) {
                           return a.scope == b.scope && a.id == b.id && a.name == b.name;
                         }),
             ids_.end());
  std::sort(direct_.begin(), direct_.end(), [](const NodeReference& a, const NodeReference& b) {
    return std::tie(a.node, a.name) < std::tie(b.node, b.name);
  });
  direct_.erase(std::unique(direct_.begin(), direct_.end()), direct_.end());
  compact_at_ = std::max(compact_at_, 2 * ids_.size());
  compact_direct_at_ = std::max(compact_direct_at_, 2 * direct_.size());
}

void PendingReferences::Resolve(Deck& deck) {
  Compact();
  std::vector<NodeReference> refs = std::move(direct_);
  int64_t missing = 0;
  std::vector<std::string> examples;
  for (const Id& r : ids_) {
    const int32_t node = deck.NodeIndex(r.id, r.scope);
    if (node >= 0) {
      refs.push_back({node, r.name});
    } else {
      ++missing;
      if (examples.size() < 5) examples.push_back(Cat(deck.names[r.name], " ", r.id));
    }
  }
  if (!ranges_.empty()) {
    // Overlapping ranges of one name merge first, so that the references found never exceed
    // the nodes per name, however many ranges cover them.
    std::sort(ranges_.begin(), ranges_.end(), [](const Range& a, const Range& b) {
      return std::tie(a.scope, a.name, a.lo) < std::tie(b.scope, b.name, b.lo);
    });
    std::vector<Range> merged;
    for (const Range& r : ranges_) {
      if (!merged.empty() && merged.back().scope == r.scope && merged.back().name == r.name &&
          r.lo <= merged.back().hi + 1) {
        merged.back().hi = std::max(merged.back().hi, r.hi);
      } else {
        merged.push_back(r);
      }
    }
    ranges_ = std::move(merged);
    // Node ids sorted per scope: a range costs a binary search plus the nodes it holds.
    std::vector<std::pair<std::pair<int32_t, int64_t>, int32_t>> sorted;
    sorted.reserve(deck.nodes.size());
    for (int32_t i = 0; i < static_cast<int32_t>(deck.nodes.size()); ++i) {
      sorted.push_back({{deck.nodes[i].scope, deck.nodes[i].id}, i});
    }
    std::sort(sorted.begin(), sorted.end());
    for (const Range& r : ranges_) {
      auto it = std::lower_bound(sorted.begin(), sorted.end(),
                                 std::make_pair(std::make_pair(r.scope, r.lo), int32_t{-1}));
      for (; it != sorted.end() && it->first.first == r.scope && it->first.second <= r.hi; ++it) {
        refs.push_back({it->second, r.name});
      }
    }
  }
  ids_.clear();
  ranges_.clear();
  std::sort(refs.begin(), refs.end(), [](const NodeReference& a, const NodeReference& b) {
    return a.node != b.node ? a.node < b.node : a.name < b.name;
  });
  refs.erase(std::unique(refs.begin(), refs.end()), refs.end());
  deck.references = std::move(refs);
  if (missing > 0) {
    deck.Warn(Cat(missing,
                  " node reference(s) name no node of the deck (scalar points, or "
                  "nodes defined elsewhere), e.g. ",
                  absl::StrJoin(examples, ", ")));
  }
}

std::vector<ConnectionNode> ConnectionNodes(const Deck& deck) {
  std::vector<ConnectionNode> out;
  size_t r = 0;
  for (int32_t node = 0; node < static_cast<int32_t>(deck.nodes.size()); ++node) {
    ConnectionNode entry;
    entry.node = node;
    while (r < deck.references.size() && deck.references[r].node < node) ++r;
    for (; r < deck.references.size() && deck.references[r].node == node; ++r) {
      entry.reasons.push_back(deck.names[deck.references[r].name]);
    }
    if (!deck.nodes[node].resolved) entry.reasons.push_back("unresolved coordinate system");
    if (entry.reasons.empty()) continue;
    std::sort(entry.reasons.begin(), entry.reasons.end());
    entry.reasons.erase(std::unique(entry.reasons.begin(), entry.reasons.end()),
                        entry.reasons.end());
    out.push_back(std::move(entry));
  }
  return out;
}

}  // namespace shellsmooth::deck
