// Helpers shared by the MSH reader / writer tests: document comparison, file reading,
// case.json counts, the gmsh Python peer.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "core/brep/msh_document.h"
#include "gtest/gtest.h"
#include "tests/common/test_files.h"

namespace shellsmooth::testing {

inline std::filesystem::path MshTestDir() { return SHELLSMOOTH_MSH_TEST_DIR; }

// A fresh, empty scratch folder under the build tree for one test.
inline std::filesystem::path ScratchDir(const std::string& name) {
  std::filesystem::path dir =
      std::filesystem::path(SHELLSMOOTH_BINARY_DIR) / "tests" / "io_msh_scratch" / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

// Integer value of the key path `keys` in a case.json: each key is searched after the
// position of the previous one (enough for the flat layout of case.json "counts").
inline std::optional<long long> CaseJsonInt(const std::string& json,
                                            const std::vector<std::string>& keys) {
  size_t pos = 0;
  for (const std::string& key : keys) {
    pos = json.find("\"" + key + "\"", pos);
    if (pos == std::string::npos) return std::nullopt;
    pos += key.size() + 2;
  }
  pos = json.find(':', pos);
  if (pos == std::string::npos) return std::nullopt;
  return std::strtoll(json.c_str() + pos + 1, nullptr, 10);
}

inline size_t NodeCount(const MshDocument& doc) {
  size_t n = 0;
  for (const auto& b : doc.node_blocks) n += b.tags.size();
  return n;
}

inline size_t ElementCount(const MshDocument& doc, int type) {
  size_t n = 0;
  for (const auto& b : doc.element_blocks) {
    if (b.element_type == type) n += b.tags.size();
  }
  return n;
}

// How entity data is compared by ExpectSameDocument.
enum class EntityCompare {
  kExact,      // everything bit for bit
  kNear,  // all doubles within 1e-15 relative (gmsh's ASCII writer prints %.16g)
  kGmshRewrite,  // boxes ignored (gmsh recomputes them) and a seam listed once per surface
};

// The bounding curves of a surface as gmsh re-writes them: a curve whose opposite already
// appeared (the second side of a seam) is dropped.
inline std::vector<int> WithoutSeamRepeats(const std::vector<int>& tags) {
  std::vector<int> out;
  for (int t : tags) {
    if (std::find(out.begin(), out.end(), -t) == out.end()) out.push_back(t);
  }
  return out;
}

template <typename V>
void ExpectNear(const V& a, const V& b, const std::string& what) {
  for (int k = 0; k < a.size(); ++k) {
    EXPECT_LE(std::abs(a[k] - b[k]), 1e-15 * std::max(1.0, std::abs(a[k]))) << what;
  }
}

// Vectors of Vec2 / Vec3: exact, or near when `near`.
template <typename V>
void ExpectSameValues(const std::vector<V>& a, const std::vector<V>& b, bool near,
                      const std::string& what) {
  ASSERT_EQ(a.size(), b.size()) << what;
  if (!near) {
    EXPECT_TRUE(a == b) << what;
    return;
  }
  for (size_t i = 0; i < a.size(); ++i) ExpectNear(a[i], b[i], what);
}

template <typename E>
void ExpectSameBoxed(const E& a, const E& b, EntityCompare mode) {
  EXPECT_EQ(a.tag, b.tag);
  EXPECT_EQ(a.physical_tags, b.physical_tags) << "entity " << a.tag;
  if (mode == EntityCompare::kExact) {
    EXPECT_EQ(a.box.min, b.box.min) << "entity " << a.tag;
    EXPECT_EQ(a.box.max, b.box.max) << "entity " << a.tag;
  } else if (mode == EntityCompare::kNear) {
    ExpectNear(a.box.min, b.box.min, "box of entity " + std::to_string(a.tag));
    ExpectNear(a.box.max, b.box.max, "box of entity " + std::to_string(a.tag));
  }
}

// Exact equality of two documents (bit-identical doubles), entity boxes and seams compared as
// `mode` says. Ignores the `binary` flag and skipped_sections.
inline void ExpectSameDocument(const MshDocument& a, const MshDocument& b,
                               EntityCompare mode = EntityCompare::kExact) {
  ASSERT_EQ(a.entities.points.size(), b.entities.points.size());
  ASSERT_EQ(a.entities.curves.size(), b.entities.curves.size());
  ASSERT_EQ(a.entities.surfaces.size(), b.entities.surfaces.size());
  ASSERT_EQ(a.entities.volumes.size(), b.entities.volumes.size());
  for (size_t i = 0; i < a.entities.points.size(); ++i) {
    EXPECT_EQ(a.entities.points[i].tag, b.entities.points[i].tag);
    EXPECT_EQ(a.entities.points[i].xyz, b.entities.points[i].xyz);
    EXPECT_EQ(a.entities.points[i].physical_tags, b.entities.points[i].physical_tags);
  }
  for (size_t i = 0; i < a.entities.curves.size(); ++i) {
    ExpectSameBoxed(a.entities.curves[i], b.entities.curves[i], mode);
    EXPECT_EQ(a.entities.curves[i].bounding_points, b.entities.curves[i].bounding_points);
  }
  for (size_t i = 0; i < a.entities.surfaces.size(); ++i) {
    ExpectSameBoxed(a.entities.surfaces[i], b.entities.surfaces[i], mode);
    if (mode == EntityCompare::kGmshRewrite) {
      EXPECT_EQ(WithoutSeamRepeats(a.entities.surfaces[i].bounding_curves),
                b.entities.surfaces[i].bounding_curves);
    } else {
      EXPECT_EQ(a.entities.surfaces[i].bounding_curves, b.entities.surfaces[i].bounding_curves);
    }
  }
  for (size_t i = 0; i < a.entities.volumes.size(); ++i) {
    ExpectSameBoxed(a.entities.volumes[i], b.entities.volumes[i], mode);
    EXPECT_EQ(a.entities.volumes[i].bounding_surfaces,
              b.entities.volumes[i].bounding_surfaces);
  }
  ASSERT_EQ(a.node_blocks.size(), b.node_blocks.size());
  for (size_t i = 0; i < a.node_blocks.size(); ++i) {
    const MshNodeBlock& x = a.node_blocks[i];
    const MshNodeBlock& y = b.node_blocks[i];
    EXPECT_EQ(x.entity_dim, y.entity_dim) << "node block " << i;
    EXPECT_EQ(x.entity_tag, y.entity_tag) << "node block " << i;
    EXPECT_EQ(x.parametric, y.parametric) << "node block " << i;
    EXPECT_EQ(x.tags, y.tags) << "node block " << i;
    const bool near = mode == EntityCompare::kNear;
    ExpectSameValues(x.xyz, y.xyz, near, "xyz of node block " + std::to_string(i));
    ExpectSameValues(x.uv, y.uv, near, "uv of node block " + std::to_string(i));
  }
  ASSERT_EQ(a.element_blocks.size(), b.element_blocks.size());
  for (size_t i = 0; i < a.element_blocks.size(); ++i) {
    const MshElementBlock& x = a.element_blocks[i];
    const MshElementBlock& y = b.element_blocks[i];
    EXPECT_EQ(x.entity_dim, y.entity_dim) << "element block " << i;
    EXPECT_EQ(x.entity_tag, y.entity_tag) << "element block " << i;
    EXPECT_EQ(x.element_type, y.element_type) << "element block " << i;
    EXPECT_EQ(x.nodes_per_element, y.nodes_per_element) << "element block " << i;
    EXPECT_EQ(x.tags, y.tags) << "element block " << i;
    EXPECT_EQ(x.node_tags, y.node_tags) << "element block " << i;
  }
  ASSERT_EQ(a.surface_parametrizations.size(), b.surface_parametrizations.size());
  for (size_t i = 0; i < a.surface_parametrizations.size(); ++i) {
    const auto& x = a.surface_parametrizations[i];
    const auto& y = b.surface_parametrizations[i];
    EXPECT_EQ(x.surface_tag, y.surface_tag);
    const bool near = mode == EntityCompare::kNear;
    const std::string what = "parametrization " + std::to_string(i);
    ExpectSameValues(x.xyz, y.xyz, near, what);
    ExpectSameValues(x.uv, y.uv, near, what);
    ExpectSameValues(x.curvature_max, y.curvature_max, near, what);
    ExpectSameValues(x.curvature_min, y.curvature_min, near, what);
    EXPECT_EQ(x.triangles, y.triangles) << "parametrization " << i;
  }
  ASSERT_EQ(a.physical_names.size(), b.physical_names.size());
  for (size_t i = 0; i < a.physical_names.size(); ++i) {
    EXPECT_EQ(a.physical_names[i].dim, b.physical_names[i].dim);
    EXPECT_EQ(a.physical_names[i].tag, b.physical_names[i].tag);
    EXPECT_EQ(a.physical_names[i].name, b.physical_names[i].name);
  }
}

// Runs the gmsh peer script tests/io_msh/gmsh_peer.py with `args` under /usr/bin/python3.
// Returns an empty string on success, else why it could not run (the caller skips when
// python3 / the gmsh module is missing, fails otherwise).
inline bool GmshPeerAvailable() {
  if (!std::filesystem::exists("/usr/bin/python3")) return false;
  return std::system("/usr/bin/python3 -c 'import gmsh' >/dev/null 2>&1") == 0;
}

inline int RunGmshPeer(const std::string& args) {
  const std::string cmd = "/usr/bin/python3 " + (MshTestDir() / "gmsh_peer.py").string() +
                          " " + args;
  return std::system(cmd.c_str());
}

}  // namespace shellsmooth::testing
