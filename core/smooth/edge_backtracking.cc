// The edge stage's checks (core/smooth/edge_smoother.h, min_edge_length and the validity
// predicate) and the global scheme's backtracking: the solved moves applied together, then every
// node whose check fails halves its move (or that of a neighbour within its 2-ring when its own
// is already zero), until all checks pass or nothing is left to halve (valid in, valid out).
#include <cstdint>
#include <deque>
#include <span>
#include <vector>

#include "core/smooth/edge_smoother_pass.h"

namespace shellsmooth {

bool EdgeSmoother::Acceptable(const Pass& pass, size_t slot, const Vec3& candidate,
                              std::span<const Vec3> ref) const {
  const EdgeSmoothOptions& opt = options_;
  const std::vector<Vec3>& work = pass.work;
  const int32_t node = slot_node_[slot];
  if (opt.min_edge_length > 0.0) {
    bool ok = true;
    ForEachCheckNeighbour(slot, [&](int32_t j) {
      const double l_new = (work[static_cast<size_t>(j)] - candidate).norm();
      if (l_new < opt.min_edge_length) {
        const double l_old = (ref[static_cast<size_t>(j)] - ref[static_cast<size_t>(node)]).norm();
        if (l_new < l_old) ok = false;
      }
    });
    if (!ok) return false;
  }
  if (opt.validity) return opt.validity(node, candidate, std::span<const Vec3>(work));
  return true;
}

// Per row of the global system: the move applied (the solution, halved), halvings done, and the
// queue of rows to check.
struct EdgeSmoother::Backtracking {
  const EdgeSmoother& smoother;
  Pass& pass;
  int32_t rows;
  std::vector<double> applied;
  std::vector<int32_t> halvings;
  std::vector<uint8_t> queued, unresolved;
  std::deque<int32_t> queue;

  Backtracking(const EdgeSmoother& s, Pass& p)
      : smoother(s),
        pass(p),
        rows(static_cast<int32_t>(p.free_slots.size())),
        applied(p.sol.data(), p.sol.data() + rows),
        halvings(static_cast<size_t>(rows), 0),
        queued(static_cast<size_t>(rows), 1),
        unresolved(static_cast<size_t>(rows), 0) {}

  size_t SlotOf(int32_t r) const {
    return static_cast<size_t>(pass.free_slots[static_cast<size_t>(r)]);
  }

  void Place(int32_t r) {
    const size_t si = SlotOf(r);
    const size_t node = static_cast<size_t>(smoother.slot_node_[si]);
    pass.work[node] = pass.xyz[node] + applied[static_cast<size_t>(r)] * pass.tangent[si];
  }
  void Push(int32_t r) {
    if (!queued[static_cast<size_t>(r)]) {
      queued[static_cast<size_t>(r)] = 1;
      queue.push_back(r);
    }
  }
  // Halve the move of row r (or put it back at x_i0 after max_step_halvings halvings).
  void Reduce(int32_t r) {
    const size_t ri = static_cast<size_t>(r);
    if (halvings[ri] < smoother.options_.max_step_halvings) {
      ++halvings[ri];
      applied[ri] *= 0.5;
    } else {
      applied[ri] = 0.0;
    }
    Place(r);
    Push(r);
  }
  // fn(node) for the check neighbours of `slot` and theirs.
  template <typename F>
  void ForEachTwoRing(size_t slot, F&& fn) const {
    smoother.ForEachCheckNeighbour(slot, [&](int32_t j) {
      fn(j);
      const int32_t u = pass.unknown_of_node[static_cast<size_t>(j)];
      if (!smoother.adj_offset_.empty()) {
        for (int32_t k = smoother.adj_offset_[static_cast<size_t>(j)];
             k < smoother.adj_offset_[static_cast<size_t>(j) + 1]; ++k) {
          fn(smoother.adj_index_[static_cast<size_t>(k)]);
        }
      } else if (u >= 0) {
        const size_t sj = SlotOf(u);
        fn(smoother.slot_prev_[sj]);
        fn(smoother.slot_next_[sj]);
      }
    });
  }
  // Checks row r: passes, or halves its move, or those of its 2-ring, or is unresolved.
  void Check(int32_t r) {
    const size_t ri = static_cast<size_t>(r);
    queued[ri] = 0;
    const size_t si = SlotOf(r);
    const size_t node = static_cast<size_t>(smoother.slot_node_[si]);
    if (smoother.Acceptable(pass, si, pass.work[node], pass.xyz)) {
      unresolved[ri] = 0;
      return;
    }
    if (applied[ri] != 0.0) {
      Reduce(r);
      return;
    }
    bool changed = false;
    ForEachTwoRing(si, [&](int32_t k) {
      const int32_t u = pass.unknown_of_node[static_cast<size_t>(k)];
      if (u >= 0 && u != r && applied[static_cast<size_t>(u)] != 0.0) {
        Reduce(u);
        changed = true;
      }
    });
    if (changed) {
      Push(r);
    } else {
      unresolved[ri] = 1;
    }
  }
  void Run() {
    for (int32_t r = 0; r < rows; ++r) queue.push_back(r);
    while (!queue.empty()) {
      const int32_t r = queue.front();
      queue.pop_front();
      Check(r);
    }
    for (int32_t r = 0; r < rows; ++r) {
      const size_t ri = static_cast<size_t>(r);
      const size_t si = SlotOf(r);
      if (unresolved[ri]) ++pass.stats->unresolved_nodes;
      if (applied[ri] == 0.0 && pass.sol[r] != 0.0) {
        pass.refused[si] = 1;
      } else if (halvings[ri] > 0) {
        pass.shortened[si] = 1;
      }
    }
  }
};

void EdgeSmoother::Backtrack(Pass& pass) const {
  Backtracking b(*this, pass);
  for (int32_t r = 0; r < b.rows; ++r) b.Place(r);
  if (pass.checks) b.Run();
}

}  // namespace shellsmooth
