// Decks built from the bundled cases for the deck tests: the case's shell mesh written as a
// Nastran, LS-DYNA or Abaqus deck with everything a real analysis deck carries around it
// (executive / case control, properties, materials, constraints on a free edge, rigid spiders,
// springs, masses, loads, comments, every field format and continuation style, includes,
// coordinate systems), plus what the test expects the reader to find in it.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "absl/container/flat_hash_map.h"
#include "absl/strings/str_format.h"
#include "core/deck/deck.h"
#include "core/deck/number_format.h"
#include "core/io/mesh_files.h"
#include "core/mesh/shell_mesh.h"
#include "tests/common/test_data.h"

namespace shellsmooth::testing {

struct BuiltDeck {
  std::string main_name;                     // e.g. "deck.bdf"
  std::map<std::string, std::string> files;  // name (relative to the main file) -> content
  // Node id -> the card / keyword names expected to make it a connection node.
  std::map<int64_t, std::set<std::string>> connection;
  std::vector<int64_t> shell_node_ids;  // nodes of the mesh (in mesh order)
  int64_t shells = 0;
};

inline ShellMesh LoadCaseMesh(const std::string& name) {
  const std::filesystem::path dir = CaseDir(name);
  absl::StatusOr<ShellMesh> mesh = ReadMeshFile(::shellsmooth::testing::CaseMesh(dir));
  if (!mesh.ok()) {
    ADD_FAILURE() << mesh.status();
    return {};
  }
  return *std::move(mesh);
}

// Node indices on free (boundary) edges of the mesh, in first-seen order.
inline std::vector<int32_t> FreeEdgeNodes(const ShellMesh& mesh) {
  std::map<std::pair<int32_t, int32_t>, int> count;
  for (int32_t e = 0; e < mesh.NumElements(); ++e) {
    const int n = mesh.NumCorners(e);
    for (int k = 0; k < n; ++k) {
      int32_t a = mesh.element_nodes[e][k], b = mesh.element_nodes[e][(k + 1) % n];
      ++count[{std::min(a, b), std::max(a, b)}];
    }
  }
  std::vector<int32_t> out;
  std::set<int32_t> seen;
  for (int32_t e = 0; e < mesh.NumElements(); ++e) {
    const int n = mesh.NumCorners(e);
    for (int k = 0; k < n; ++k) {
      int32_t a = mesh.element_nodes[e][k], b = mesh.element_nodes[e][(k + 1) % n];
      if (count[{std::min(a, b), std::max(a, b)}] == 1) {
        for (int32_t v : {a, b}) {
          if (seen.insert(v).second) out.push_back(v);
        }
      }
    }
  }
  return out;
}

// Fixed-width field: `text` left-justified in 8 (or `width`) columns.
inline std::string F(const std::string& text, int width = 8) {
  std::string out = text;
  if (static_cast<int>(out.size()) < width) out.append(width - out.size(), ' ');
  return out;
}
inline std::string R(const std::string& text, int width) {
  std::string out = text;
  if (static_cast<int>(out.size()) < width) out.insert(0, width - out.size(), ' ');
  return out;
}
inline std::string Num(double v, int width) {
  return deck::FormatReal(v, width, deck::RealStyle::kNastran);
}
inline std::string FNum(double v, int width) {
  return deck::FormatReal(v, width, deck::RealStyle::kFortran);
}
inline std::string I(int64_t v) { return std::to_string(v); }

// The analysis extras around a mesh: which nodes get what (shared by the three formats).
struct Extras {
  std::vector<int64_t> spc_nodes;             // free-edge nodes
  std::vector<std::vector<int64_t>> spiders;  // RBE2 legs per spider
  std::vector<int64_t> centers;               // spider centre node ids (new nodes, off the mesh)
  std::vector<Vec3> center_xyz;
  int64_t mass_node = 0;            // a shell node with a point mass
  int64_t force_node = 0;           // a shell node with a force
  std::vector<int64_t> rbe3_nodes;  // shell nodes of an RBE3 / distributing coupling
  int64_t max_id = 0;
};

inline Extras MakeExtras(const ShellMesh& mesh) {
  Extras x;
  for (int64_t t : mesh.node_tags) x.max_id = std::max(x.max_id, t);
  // Constraints on a free edge; a closed model (no free edge) gets them on its first nodes.
  std::vector<int32_t> free = FreeEdgeNodes(mesh);
  if (free.empty()) {
    for (int32_t i = 0; i < std::min<int32_t>(12, mesh.NumNodes()); ++i) free.push_back(i);
  }
  for (size_t i = 0; i < free.size() && i < 12; ++i) x.spc_nodes.push_back(mesh.node_tags[free[i]]);
  // Spiders around three elements spread over the mesh; the centre sits above the element.
  const int32_t ne = mesh.NumElements();
  for (int s = 0; s < 3; ++s) {
    const int32_t e = (ne / 4) * (s + 1);
    std::vector<int64_t> legs;
    Vec3 c = Vec3::Zero();
    for (int k = 0; k < mesh.NumCorners(e); ++k) {
      legs.push_back(mesh.node_tags[mesh.element_nodes[e][k]]);
      c += mesh.xyz[mesh.element_nodes[e][k]];
    }
    c /= mesh.NumCorners(e);
    x.spiders.push_back(legs);
    x.centers.push_back(x.max_id + 1 + s);
    x.center_xyz.push_back(c + Vec3(0.0, 0.0, 1.5));
  }
  const int32_t e = ne / 8;
  x.mass_node = mesh.node_tags[mesh.element_nodes[e][0]];
  x.force_node = mesh.node_tags[mesh.element_nodes[ne / 8 * 5][1]];
  const int32_t r = ne / 8 * 7;
  for (int k = 0; k < mesh.NumCorners(r); ++k) {
    x.rbe3_nodes.push_back(mesh.node_tags[mesh.element_nodes[r][k]]);
  }
  return x;
}

}  // namespace shellsmooth::testing
