// Test fixtures for the Nastran / VTU tests: a small hand-built mesh zoo, the deck files of
// tests/io_formats, and a minimal Gmsh MSH 4.1 ASCII node/element loader (test-only: the
// project's MSH reader is a separate module these tests must not depend on).
#pragma once

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

#include "core/mesh/shell_mesh.h"
#include "tests/common/test_files.h"

namespace shellsmooth::testing {

inline std::filesystem::path IoFormatsDir() {
  return std::filesystem::path(SHELLSMOOTH_SOURCE_DIR) / "tests" / "io_formats";
}

// 7 nodes (non-consecutive tags, coordinates of awkward magnitudes and signs), 2 quads and
// 2 triangles on faces 3, 0 and -2 (the last two need PID remapping in Nastran).
inline ShellMesh ZooMesh() {
  ShellMesh mesh;
  mesh.node_tags = {5, 17, 4, 1000, 99999999, 23, 8};
  mesh.xyz = {Vec3(0.0, 0.0, 0.0),
              Vec3(1.0 / 3.0, -2.0 / 7.0, 1e-7),
              Vec3(-123.456789012345678, 0.1, 98765.4321),
              Vec3(-1.2345678901234567e-120, 6.02214076e23, -0.0),
              Vec3(4.9e-324, -1.7976931348623157e308, 2.5),
              Vec3(-9.87654321e-5, 3.14159265358979, 1e15),
              Vec3(12.5, -7.25, 0.001)};
  mesh.classification = {{EntityDim::kVertex, 1}, {EntityDim::kCurve, 2},
                         {EntityDim::kFace, 3},   {EntityDim::kNone, 0},
                         {EntityDim::kFace, 3},   {EntityDim::kFace, 4},
                         {EntityDim::kCurve, 7}};
  mesh.element_tags = {11, 3, 12345, 7};
  mesh.element_nodes = {{0, 1, 2, 3}, {1, 4, 5, -1}, {2, 3, 6, 5}, {0, 6, 4, -1}};
  mesh.element_face = {3, 0, 3, -2};
  mesh.BuildNodeIndex();
  return mesh;
}

// Nodes and shell elements (types 2 and 3 on surfaces) of a Gmsh MSH 4.1 ASCII file.
// Classification from the node blocks; element_face = surface tag. Throws on anything odd.
inline ShellMesh ShellMeshFromMsh(const std::filesystem::path& path) {
  std::istringstream in(testing::ReadFileContent(path));
  ShellMesh mesh;
  std::string token;
  while (in >> token) {
    if (token == "$Nodes") {
      size_t blocks, count, min_tag, max_tag;
      in >> blocks >> count >> min_tag >> max_tag;
      for (size_t b = 0; b < blocks; ++b) {
        int dim, tag, parametric;
        size_t n;
        in >> dim >> tag >> parametric >> n;
        if (parametric != 0) throw std::runtime_error("parametric nodes not supported here");
        const size_t first = mesh.node_tags.size();
        for (size_t i = 0; i < n; ++i) {
          int64_t node_tag;
          in >> node_tag;
          mesh.node_tags.push_back(node_tag);
          mesh.classification.push_back({static_cast<EntityDim>(dim), tag});
        }
        for (size_t i = 0; i < n; ++i) {
          Vec3 p;
          in >> p.x() >> p.y() >> p.z();
          mesh.xyz.push_back(p);
        }
        if (mesh.xyz.size() != first + n) throw std::runtime_error("bad node block");
      }
      mesh.BuildNodeIndex();
    } else if (token == "$Elements") {
      size_t blocks, count, min_tag, max_tag;
      in >> blocks >> count >> min_tag >> max_tag;
      for (size_t b = 0; b < blocks; ++b) {
        int dim, tag, type;
        size_t n;
        in >> dim >> tag >> type >> n;
        const int nodes_per = type == 15 ? 1 : type == 1 ? 2 : type == 2 ? 3 : type == 3 ? 4 : -1;
        if (nodes_per < 0) throw std::runtime_error("unexpected element type");
        for (size_t i = 0; i < n; ++i) {
          int64_t element_tag;
          in >> element_tag;
          std::array<int32_t, 4> nodes{-1, -1, -1, -1};
          for (int k = 0; k < nodes_per; ++k) {
            int64_t node_tag;
            in >> node_tag;
            nodes[k] = mesh.NodeIndex(node_tag);
            if (nodes[k] < 0) throw std::runtime_error("element references unknown node");
          }
          if (dim == 2) {
            mesh.element_tags.push_back(element_tag);
            mesh.element_nodes.push_back(nodes);
            mesh.element_face.push_back(tag);
          }
        }
      }
    }
  }
  if (!in.eof()) throw std::runtime_error("parse error in " + path.string());
  return mesh;
}

}  // namespace shellsmooth::testing
