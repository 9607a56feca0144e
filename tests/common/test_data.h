// The real test cases from tests: the seven bundled in the repository under tests/data (always
// present in a checkout; see tests/data/README.md), plus any extra case folders under
// $SHELLSMOOTH_DATA_DIR. A case folder holds geometry.msh.gz and mesh.msh.gz (extra cases may
// hold them uncompressed) and case.json.
#pragma once

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

namespace shellsmooth::testing {

// tests/data of the source tree.
inline std::filesystem::path BundledDataDir() {
  return std::filesystem::path(SHELLSMOOTH_SOURCE_DIR) / "tests" / "data";
}

// $SHELLSMOOTH_DATA_DIR (extra cases), or empty when unset.
inline std::filesystem::path ExtraDataDir() {
  const char* env = std::getenv("SHELLSMOOTH_DATA_DIR");
  return env != nullptr && *env != '\0' ? std::filesystem::path(env) : std::filesystem::path();
}

// `dir`/`stem`.msh.gz, else `dir`/`stem`.msh, else empty.
inline std::filesystem::path CaseFile(const std::filesystem::path& dir, const std::string& stem) {
  for (const char* suffix : {".msh.gz", ".msh"}) {
    std::filesystem::path p = dir / (stem + suffix);
    if (std::filesystem::exists(p)) return p;
  }
  return {};
}
inline std::filesystem::path CaseMesh(const std::filesystem::path& dir) {
  return CaseFile(dir, "mesh");
}
inline std::filesystem::path CaseGeometry(const std::filesystem::path& dir) {
  return CaseFile(dir, "geometry");
}

inline bool IsCaseDir(const std::filesystem::path& dir) {
  return !CaseMesh(dir).empty() && !CaseGeometry(dir).empty();
}

// Folder of case `name`: the bundled one, else the extra one; empty when neither exists.
inline std::filesystem::path CaseDir(const std::string& name) {
  for (const std::filesystem::path& root : {BundledDataDir(), ExtraDataDir()}) {
    if (!root.empty() && IsCaseDir(root / name)) return root / name;
  }
  return {};
}

// Names of every case (bundled, then extra ones not bundled), sorted.
inline std::vector<std::string> AllCases() {
  std::vector<std::string> names;
  for (const std::filesystem::path& root : {BundledDataDir(), ExtraDataDir()}) {
    if (root.empty()) continue;
    std::error_code ec;
    for (const auto& entry : std::filesystem::directory_iterator(root, ec)) {
      const std::string name = entry.path().filename().string();
      if (IsCaseDir(entry.path()) && std::find(names.begin(), names.end(), name) == names.end()) {
        names.push_back(name);
      }
    }
  }
  std::sort(names.begin(), names.end());
  return names;
}

// The large bundled case, which sweeps run in their "slow" variant only.
inline constexpr const char* kLargeCase = "casting_ribs_large";

// The cases a sweep binary runs: only kLargeCase when its translation unit is built with
// SHELLSMOOTH_SLOW_CASES (the "slow" variant), every other case otherwise.
inline std::vector<std::string> SweepCases() {
  std::vector<std::string> out;
  for (const std::string& name : AllCases()) {
#ifdef SHELLSMOOTH_SLOW_CASES
    if (name == kLargeCase) out.push_back(name);
#else
    if (name != kLargeCase) out.push_back(name);
#endif
  }
  return out;
}

// The small case "smoke_bent_strip" used by the fast tests.
inline std::filesystem::path BundledSampleDir() { return BundledDataDir() / "smoke_bent_strip"; }

}  // namespace shellsmooth::testing

// Declares `dir_var` = the folder of case `name`; fails the test when the case is missing (the
// bundled cases are part of the checkout, so a missing one is a broken tree, not a skip).
#define SHELLSMOOTH_REQUIRE_CASE(dir_var, name)                                        \
  const std::filesystem::path dir_var = ::shellsmooth::testing::CaseDir(name);         \
  if (dir_var.empty()) {                                                               \
    GTEST_FAIL() << "case '" << (name) << "' not found under "                         \
                 << ::shellsmooth::testing::BundledDataDir()                           \
                 << " or $SHELLSMOOTH_DATA_DIR";                                       \
  }
