#include "server/server_limits.h"

#include <unistd.h>

#include <cmath>
#include <fstream>
#include <string>

#include "absl/strings/ascii.h"
#include "absl/strings/numbers.h"

namespace shellsmooth::server {
namespace {

// A limit file's value in bytes; 0 for "max", absent files and values that are no limit (cgroup
// v1 reports "no limit" as a huge number near 2^63).
int64_t ReadLimit(const std::string& path) {
  std::ifstream in(path);
  std::string text;
  if (!in || !std::getline(in, text)) return 0;
  int64_t value = 0;
  if (!absl::SimpleAtoi(absl::StripAsciiWhitespace(text), &value)) return 0;
  if (value <= 0 || value >= (int64_t{1} << 60)) return 0;
  return value;
}

}  // namespace

MemoryLimitSource DetectMemoryLimit(const std::string& cgroup_root) {
  int64_t ram = 0;
  const long pages = sysconf(_SC_PHYS_PAGES);
  const long page = sysconf(_SC_PAGESIZE);
  if (pages > 0 && page > 0) ram = static_cast<int64_t>(pages) * page;
  if (int64_t v2 = ReadLimit(cgroup_root + "/memory.max"); v2 > 0 && (ram == 0 || v2 < ram)) {
    return {v2, "cgroup v2 memory.max"};
  }
  if (int64_t v1 = ReadLimit(cgroup_root + "/memory/memory.limit_in_bytes");
      v1 > 0 && (ram == 0 || v1 < ram)) {
    return {v1, "cgroup v1 memory.limit_in_bytes"};
  }
  return {ram, "RAM"};
}

int64_t DefaultMemoryBudget(const MemoryLimitSource& limit) {
  const double fraction = limit.source == "RAM" ? kBudgetFractionOfRam : kBudgetFractionOfCgroup;
  return static_cast<int64_t>(std::floor(static_cast<double>(limit.bytes) * fraction));
}

}  // namespace shellsmooth::server
