// Small geometry and mesh builders for the quality tests (a mesh zoo built in code).
#pragma once

#include <array>
#include <functional>
#include <vector>

#include "core/brep/brep.h"
#include "core/common/types.h"
#include "core/mesh/shell_mesh.h"

namespace shellsmooth::quality::testing {

using Triangle = std::array<Vec3, 3>;

// Appends a face with tag `tag` made of `facets` (each facet gets its own three points).
inline void AddFace(Brep& brep, int tag, const std::vector<Triangle>& facets) {
  BrepFace face;
  face.tag = tag;
  for (const Triangle& t : facets) {
    std::array<int32_t, 3> idx;
    for (int k = 0; k < 3; ++k) {
      idx[k] = static_cast<int32_t>(brep.points.size());
      brep.points.push_back(t[k]);
      brep.point_tags.push_back(static_cast<int64_t>(brep.points.size()));
    }
    face.facets.push_back(idx);
  }
  brep.face_index[tag] = static_cast<int>(brep.faces.size());
  brep.faces.push_back(std::move(face));
}

// n×n grid of cells over [x0, x0+size]×[y0, y0+size], two facets per cell, z = height(x, y),
// oriented counter-clockwise seen from +z (flip = true: clockwise).
inline std::vector<Triangle> GridFacets(double x0, double y0, double size, int n,
                                        const std::function<double(double, double)>& height,
                                        bool flip = false) {
  std::vector<Triangle> out;
  const double h = size / n;
  auto at = [&](int i, int j) {
    const double x = x0 + i * h, y = y0 + j * h;
    return Vec3(x, y, height(x, y));
  };
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) {
      const Vec3 a = at(i, j), b = at(i + 1, j), c = at(i + 1, j + 1), d = at(i, j + 1);
      if (flip) {
        out.push_back({a, c, b});
        out.push_back({a, d, c});
      } else {
        out.push_back({a, b, c});
        out.push_back({a, c, d});
      }
    }
  }
  return out;
}

// Appends an element with its own nodes (tags continue from the existing ones).
inline void AddElement(ShellMesh& mesh, int64_t tag, int face_tag,
                       const std::vector<Vec3>& corners) {
  std::array<int32_t, 4> nodes{-1, -1, -1, -1};
  for (size_t k = 0; k < corners.size(); ++k) {
    nodes[k] = mesh.NumNodes();
    mesh.xyz.push_back(corners[k]);
    mesh.node_tags.push_back(static_cast<int64_t>(mesh.xyz.size()));
    mesh.classification.push_back({EntityDim::kFace, face_tag});
  }
  mesh.element_tags.push_back(tag);
  mesh.element_nodes.push_back(nodes);
  mesh.element_face.push_back(face_tag);
}

}  // namespace shellsmooth::quality::testing
