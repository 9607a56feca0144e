// The memory the server may plan with (docs/api.md "Memory and admission"): the container's
// limit when it runs in one (cgroup v2 memory.max, cgroup v1 memory.limit_in_bytes), else the
// machine's RAM, and the default --memory-budget drawn from it.
#pragma once

#include <cstdint>
#include <string>

namespace shellsmooth::server {

struct MemoryLimitSource {
  int64_t bytes = 0;
  std::string source;  // "cgroup v2 memory.max", "cgroup v1 memory.limit_in_bytes", "RAM"
};

// The cgroup limit when one is set (`cgroup_root`, normally /sys/fs/cgroup), else the RAM.
MemoryLimitSource DetectMemoryLimit(const std::string& cgroup_root = "/sys/fs/cgroup");

// Fractions of the detected limit the default budget takes: the rest is the process itself
// (code, thread stacks, gRPC's buffers, allocator slack).
inline constexpr double kBudgetFractionOfCgroup = 0.75;
inline constexpr double kBudgetFractionOfRam = 0.5;

// The default --memory-budget for `limit`.
int64_t DefaultMemoryBudget(const MemoryLimitSource& limit);

}  // namespace shellsmooth::server
