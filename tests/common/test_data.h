// Access to the shared real cases (../shared/data) from tests.
#pragma once

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

namespace shellsmooth::testing {

// Folder of the shared cases: $SHELLSMOOTH_DATA_DIR if set, else the configured default.
inline std::filesystem::path SharedDataDir() {
  if (const char* env = std::getenv("SHELLSMOOTH_DATA_DIR"); env != nullptr && *env != '\0') {
    return env;
  }
  return SHELLSMOOTH_SHARED_DATA_DIR;
}

// Folder of one case, or empty when it does not exist.
inline std::filesystem::path CaseDir(const std::string& name) {
  std::filesystem::path dir = SharedDataDir() / name;
  return std::filesystem::exists(dir / "mesh.msh") ? dir : std::filesystem::path();
}

// All case names present (folders holding geometry.msh and mesh.msh), sorted.
inline std::vector<std::string> AllCases() {
  std::vector<std::string> names;
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(SharedDataDir(), ec)) {
    if (std::filesystem::exists(entry.path() / "geometry.msh") &&
        std::filesystem::exists(entry.path() / "mesh.msh")) {
      names.push_back(entry.path().filename().string());
    }
  }
  std::sort(names.begin(), names.end());
  return names;
}

// The case "smoke_bent_strip" bundled in the repository (always present).
inline std::filesystem::path BundledSampleDir() {
  return std::filesystem::path(SHELLSMOOTH_SOURCE_DIR) / "tests" / "data" / "smoke_bent_strip";
}

}  // namespace shellsmooth::testing

// Skips the current test when a shared case is missing, naming it.
#define SHELLSMOOTH_REQUIRE_CASE(dir_var, name)                                          \
  const std::filesystem::path dir_var = ::shellsmooth::testing::CaseDir(name);           \
  if (dir_var.empty()) {                                                                 \
    GTEST_SKIP() << "case '" << (name) << "' not found under "                           \
                 << ::shellsmooth::testing::SharedDataDir() << " (set SHELLSMOOTH_DATA_DIR)"; \
  }
