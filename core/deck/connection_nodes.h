// Connection nodes (docs/formats.md "Connection nodes"): the nodes of a deck that something other
// than the smoothed shells references — constraints (SPC, MPC, *BOUNDARY, ...), loads, rigid and
// spring / beam / mass / weld elements, solids, node sets, coordinate systems defined by nodes.
// Moving them would change what the analysis means, so the pipeline keeps them fixed by default.
//
// The parsers collect references while they read (PendingReferences, by file id, before every
// node is known) and resolve them once the whole deck is read.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "core/deck/deck.h"

namespace shellsmooth::deck {

class PendingReferences {
 public:
  // Node `id` (in `scope`) is referenced by card / keyword `name` (Deck::names).
  void Add(int64_t id, int32_t scope, int16_t name) {
    ids_.push_back({id, scope, name});
    if (ids_.size() >= compact_at_) Compact();
  }
  // Every node with an id in [lo, hi] (a THRU / GENERATE range; only ids of existing nodes
  // count, so a wide range costs no more than the nodes it holds).
  void AddRange(int64_t lo, int64_t hi, int32_t scope, int16_t name) {
    if (lo > hi) std::swap(lo, hi);
    ranges_.push_back({lo, hi, scope, name});
  }
  void AddNode(int32_t node, int16_t name) {
    direct_.push_back({node, name});
    if (direct_.size() >= compact_direct_at_) Compact();
  }

  // Fills deck.references (sorted by node, then name; unique). Ids that are no node of the
  // deck (Nastran scalar points, nodes of other superelements or files not given) are counted
  // in one warning naming the first few.
  void Resolve(Deck& deck);

 private:
  struct Id {
    int64_t id = 0;
    int32_t scope = 0;
    int16_t name = 0;
  };
  struct Range {
    int64_t lo = 0, hi = 0;
    int32_t scope = 0;
    int16_t name = 0;
  };
  // Sorts and removes repeated references, so that memory follows the distinct references, not
  // the input (a set listing the same few ids millions of times).
  void Compact();

  std::vector<Id> ids_;
  size_t compact_at_ = size_t{1} << 20, compact_direct_at_ = size_t{1} << 20;
  std::vector<Range> ranges_;
  std::vector<NodeReference> direct_;
};

// A connection node and every card / keyword that references it.
struct ConnectionNode {
  int32_t node = -1;                 // index into Deck::nodes
  std::vector<std::string> reasons;  // card / keyword names, sorted, unique
};

// The connection nodes of `deck`, sorted by node index. Nodes whose coordinate system could not
// be resolved are included with the reason "unresolved coordinate system" (they cannot be moved
// either).
std::vector<ConnectionNode> ConnectionNodes(const Deck& deck);

}  // namespace shellsmooth::deck
