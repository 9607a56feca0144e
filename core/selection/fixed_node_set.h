// The mesh nodes a job keeps fixed and why: what --fix-nodes, --fix-set and --select (and their
// wire forms, SmoothOptions.fixed_node_tags / fix_sets / select) add to, and what the report's
// fixed_nodes.by_reason counts.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace shellsmooth {

struct FixedNodeSet {
  std::vector<int32_t> nodes;              // mesh node indices, ascending, distinct
  std::map<std::string, int64_t> reasons;  // reason -> mesh nodes it holds
};

}  // namespace shellsmooth
