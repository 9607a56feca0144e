// The state of one EdgeSmoother::Smooth() call shared by its parts (internal to core/smooth):
//   edge_smoother.cc       setup (Create), fixed flags and tangents, the chain results
//   edge_gauss_seidel.cc   the local scheme
//   edge_global_system.cc  the global scheme's sparse system: assembly, value refill, solve
//   edge_backtracking.cc   the checks, and the global scheme's step halving
#pragma once

#include <chrono>
#include <cstdint>
#include <span>
#include <vector>

#include "Eigen/Core"
#include "core/common/stopwatch.h"
#include "core/common/types.h"
#include "core/smooth/edge_smoother.h"

namespace shellsmooth {

struct EdgeSmoother::Pass {
  std::span<const Vec3> xyz;  // the positions at the start of the call (x_i0)
  EdgeSmoothStats* stats = nullptr;
  std::chrono::steady_clock::time_point phase_start;
  std::vector<uint8_t> slot_fixed;          // per slot: fixed in this call
  std::vector<Vec3> tangent;                // per slot: t_i (free slots)
  std::vector<int32_t> free_slots;          // ascending
  std::vector<Vec3> work;                   // the positions being computed
  bool checks = false;                      // min_edge_length or a validity predicate is set
  std::vector<uint8_t> shortened, refused;  // per slot
  // Global scheme: the unknown of each mesh node (-1: none), right-hand side and solution.
  std::vector<int32_t> unknown_of_node;
  Eigen::VectorXd rhs, sol;
};

template <typename F>
void EdgeSmoother::ForEachCheckNeighbour(size_t slot, F&& fn) const {
  const int32_t node = slot_node_[slot];
  if (!adj_offset_.empty()) {
    for (int32_t k = adj_offset_[static_cast<size_t>(node)];
         k < adj_offset_[static_cast<size_t>(node) + 1]; ++k) {
      fn(adj_index_[static_cast<size_t>(k)]);
    }
  } else {
    fn(slot_prev_[slot]);
    if (slot_next_[slot] != slot_prev_[slot]) fn(slot_next_[slot]);
  }
}

}  // namespace shellsmooth
