// The stage repairs of the global stage (core/smooth/global_smoother.h, "valid in, valid out"):
// nodes moved by a stage are put back to the stage's snapshot until no element they touch breaks
// the 3D rule (Driver::Accepts3d) or, if valid on input, the uv rule, and no pair of consecutive
// chain nodes has swapped its order along the curve, and no moved node lies beyond its move limit
// (GlobalSmoothOptions::move_limit; the snapshot is within it).
#include <cmath>
#include <utility>
#include <vector>

#include "core/smooth/global_driver.h"

namespace shellsmooth::global_smoothing {

double Driver::ArcOf(const OrderPair& p, bool first) const {
  const int32_t v = first ? p.a : p.b;
  const int32_t pos = first ? p.pos_a : p.pos_b;
  const NodeLocation& loc = binding_.locations()[v];
  if (loc.dim == EntityDim::kCurve && loc.entity == p.curve) {
    return p.locator->ArcLength(loc.segment, loc.tau);
  }
  // A vertex (or foreign) node: the chain's start is arc 0, an open chain's end the length.
  if (!p.chain_closed && pos == p.chain_size - 1) return p.length;
  return 0.0;
}

// Arc-length step from a to b; on a closed curve taken modulo the length into [0, L).
double Driver::PairDelta(const OrderPair& p) const {
  double d = ArcOf(p, false) - ArcOf(p, true);
  if (p.chain_closed) {
    d = std::fmod(d, p.length);
    if (d < 0) d += p.length;
  }
  return d;
}

// Pass 0 checks every element and chain pair around the moved nodes; a later pass only those
// around the nodes the previous pass restored — nothing else changed since it was accepted (an
// element's rules and a pair's order read its own nodes only, and a node within its move limit
// stays so), so the result is the same as re-checking all, in time proportional to what moves
// back rather than to the moved nodes times the passes.
int Driver::Repair(std::vector<int32_t> moved) {
  int restored = 0;
  std::vector<uint8_t> flag(static_cast<size_t>(mesh_.NumNodes()), 0);
  // Element de-duplication per pass: an element with several moved nodes is checked once.
  std::vector<int32_t> checked_in(static_cast<size_t>(mesh_.NumElements()), -1);
  std::vector<int32_t> restored_last;  // the previous pass's restored nodes
  for (int pass = 0; pass < 1000 && !moved.empty(); ++pass) {
    std::vector<int32_t> bad;
    auto flag_moved = [&](int32_t v) {
      if (flag[v] == 1) {  // moved and not yet flagged
        flag[v] = 2;
        bad.push_back(v);
      }
    };
    for (int32_t v : moved) flag[v] = 1;
    const std::vector<int32_t>& around = pass == 0 ? moved : restored_last;
    for (int32_t v : around) {
      if (pass == 0 && !WithinMoveLimit(v)) flag_moved(v);
      for (int32_t k = topo_.ne_off[v]; k < topo_.ne_off[v + 1]; ++k) {
        const int32_t e = topo_.ne_idx[k];
        if (checked_in[e] == pass) continue;
        checked_in[e] = pass;
        std::array<Vec3, 4> p;
        const int nc = GatherCorners(mesh_, e, mesh_.xyz, -1, Vec3::Zero(), p);
        if (pass > 0) {  // only an element with a corner still moved can be refused
          bool any_moved = false;
          for (int c = 0; c < nc; ++c)
            any_moved = any_moved || flag[mesh_.element_nodes[e][c]] != 0;
          if (!any_moved) continue;
        }
        if (Accepts3d(e, p, nc) && (!protected_[e] || ValidUv(binding_, topo_, e))) continue;
        for (int c = 0; c < nc; ++c) flag_moved(mesh_.element_nodes[e][c]);
      }
      for (int32_t k = np_off_[v]; k < np_off_[v + 1]; ++k) {
        const int32_t q = np_idx_[k];
        const OrderPair& p = pairs_[q];
        if (!(pair_delta0_[q] > 0.0)) continue;
        const double d = PairDelta(p);
        bool flipped = !(d > 0.0);
        if (p.chain_closed) {
          flipped = flipped || d > 0.5 * p.length;
        }
        if (flipped) {
          flag_moved(p.a);
          flag_moved(p.b);
        }
      }
    }
    for (int32_t v : moved) flag[v] = 0;
    if (bad.empty()) break;
    for (int32_t v : bad) {
      Restore(v);
      flag[v] = 3;  // restored: no longer moved
    }
    restored += static_cast<int>(bad.size());
    std::vector<int32_t> still;
    for (int32_t v : moved) {
      if (flag[v] != 3) still.push_back(v);
    }
    for (int32_t v : bad) flag[v] = 0;
    // Restored nodes' elements contain other moved nodes that now need a re-check (the next
    // pass looks around `bad`); elements with only restored nodes are back to the snapshot.
    moved = std::move(still);
    restored_last = std::move(bad);
  }
  return restored;
}

}  // namespace shellsmooth::global_smoothing
