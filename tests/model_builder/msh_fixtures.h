// Small MSH documents built in code for the builder tests: a unit square face, two squares
// sharing a curve, a cylinder strip with a seam (structured grids, triangles or quads).
#pragma once

#include <cmath>
#include <cstdint>
#include <functional>
#include <map>
#include <numbers>
#include <tuple>
#include <utility>
#include <vector>

#include "core/brep/topology.h"
#include "core/brep/msh_document.h"

namespace shellsmooth::testing {

inline constexpr int kPoint = 15, kLine = 1, kTri = 2, kQuad = 3;

// Accumulates entities, node blocks (one per entity) and element blocks (one per entity and
// type) in order of first use.
class DocBuilder {
 public:
  void Point(int tag, const Vec3& xyz) {
    PointEntity p;
    p.tag = tag;
    p.xyz = xyz;
    doc_.entities.points.push_back(p);
  }
  void Curve(int tag, std::vector<int> bounding_points) {
    CurveEntity c;
    c.tag = tag;
    c.bounding_points = std::move(bounding_points);
    doc_.entities.curves.push_back(c);
  }
  void Surface(int tag, std::vector<int> bounding_curves) {
    SurfaceEntity s;
    s.tag = tag;
    s.bounding_curves = std::move(bounding_curves);
    doc_.entities.surfaces.push_back(s);
  }
  // Adds node `tag` on entity (dim, entity) unless a node with this tag was already added.
  void Node(int dim, int entity, int64_t tag, const Vec3& xyz) {
    if (!nodes_.emplace(tag, xyz).second) return;
    auto [it, inserted] = node_block_.try_emplace({dim, entity}, doc_.node_blocks.size());
    if (inserted) {
      MshNodeBlock block;
      block.entity_dim = dim;
      block.entity_tag = entity;
      doc_.node_blocks.push_back(block);
    }
    doc_.node_blocks[it->second].tags.push_back(tag);
    doc_.node_blocks[it->second].xyz.push_back(xyz);
  }
  // Adds one element with the next free element tag; returns the tag.
  int64_t Element(int dim, int entity, int type, const std::vector<int64_t>& nodes) {
    auto [it, inserted] =
        element_block_.try_emplace({dim, entity, type}, doc_.element_blocks.size());
    if (inserted) {
      MshElementBlock block;
      block.entity_dim = dim;
      block.entity_tag = entity;
      block.element_type = type;
      block.nodes_per_element = static_cast<int>(nodes.size());
      doc_.element_blocks.push_back(block);
    }
    MshElementBlock& block = doc_.element_blocks[it->second];
    block.tags.push_back(next_element_tag_);
    block.node_tags.insert(block.node_tags.end(), nodes.begin(), nodes.end());
    return next_element_tag_++;
  }
  // Lines along `nodes` (consecutive pairs) on curve `curve`.
  void Lines(int curve, const std::vector<int64_t>& nodes) {
    for (size_t i = 1; i < nodes.size(); ++i) Element(1, curve, kLine, {nodes[i - 1], nodes[i]});
  }

  MshDocument Build() {
    MshDocument doc = doc_;
    doc.entities.BuildIndex();
    return doc;
  }

 private:
  MshDocument doc_;
  std::map<int64_t, Vec3> nodes_;
  std::map<std::pair<int, int>, size_t> node_block_;
  std::map<std::tuple<int, int, int>, size_t> element_block_;
  int64_t next_element_tag_ = 1;
};

// A structured grid of (nx+1) x (ny+1) nodes mapped into 3D, meshed into one surface.
struct Grid {
  int nx = 1, ny = 1;
  std::function<Vec3(int, int)> xyz;
  std::function<int64_t(int, int)> tag;
  std::function<EntityRef(int, int)> on;  // classification of node (i, j)
};

// Adds the grid's nodes and its cells as quads (i,j)(i+1,j)(i+1,j+1)(i,j+1), or each cell as
// the two triangles (i,j)(i+1,j)(i+1,j+1) and (i,j)(i+1,j+1)(i,j+1).
inline void AddGrid(DocBuilder& b, int surface, const Grid& g, bool quads) {
  for (int j = 0; j <= g.ny; ++j) {
    for (int i = 0; i <= g.nx; ++i) {
      const EntityRef on = g.on(i, j);
      b.Node(static_cast<int>(on.dim), on.tag, g.tag(i, j), g.xyz(i, j));
    }
  }
  for (int j = 0; j < g.ny; ++j) {
    for (int i = 0; i < g.nx; ++i) {
      const int64_t a = g.tag(i, j), c1 = g.tag(i + 1, j), c2 = g.tag(i + 1, j + 1),
                    d = g.tag(i, j + 1);
      if (quads) {
        b.Element(2, surface, kQuad, {a, c1, c2, d});
      } else {
        b.Element(2, surface, kTri, {a, c1, c2});
        b.Element(2, surface, kTri, {a, c2, d});
      }
    }
  }
}

// Node tags along a grid line from (i0, j0) in steps (di, dj), `count` nodes.
inline std::vector<int64_t> GridLine(const Grid& g, int i0, int j0, int di, int dj, int count) {
  std::vector<int64_t> tags;
  for (int k = 0; k < count; ++k) tags.push_back(g.tag(i0 + k * di, j0 + k * dj));
  return tags;
}

// Unit square [0,1]^2 (z = 0) with points 1 (0,0), 2 (1,0), 3 (1,1), 4 (0,1), curves
// 1: 1->2, 2: 2->3, 3: 3->4, 4: 4->1, surface 1 bounded by 1 2 3 4; n x n cells. Node
// (i, j) has tag 1 + i + j (n + 1). Lines along each curve from start to end, a point
// element on each point.
inline Grid SquareGrid(int n, double x0 = 0.0, int64_t tag_offset = 0, int first_curve = 1,
                       int first_point = 1, int surface = 1) {
  Grid g;
  g.nx = g.ny = n;
  g.xyz = [n, x0](int i, int j) { return Vec3(x0 + double(i) / n, double(j) / n, 0.0); };
  g.tag = [n, tag_offset](int i, int j) { return tag_offset + 1 + i + j * (n + 1); };
  g.on = [n, first_curve, first_point, surface](int i, int j) -> EntityRef {
    const bool left = i == 0, right = i == n, bottom = j == 0, top = j == n;
    if (bottom && left) return {EntityDim::kVertex, first_point};
    if (bottom && right) return {EntityDim::kVertex, first_point + 1};
    if (top && right) return {EntityDim::kVertex, first_point + 2};
    if (top && left) return {EntityDim::kVertex, first_point + 3};
    if (bottom) return {EntityDim::kCurve, first_curve};
    if (right) return {EntityDim::kCurve, first_curve + 1};
    if (top) return {EntityDim::kCurve, first_curve + 2};
    if (left) return {EntityDim::kCurve, first_curve + 3};
    return {EntityDim::kFace, surface};
  };
  return g;
}

inline void AddSquareEntities(DocBuilder& b) {
  b.Point(1, {0, 0, 0});
  b.Point(2, {1, 0, 0});
  b.Point(3, {1, 1, 0});
  b.Point(4, {0, 1, 0});
  b.Curve(1, {1, -2});
  b.Curve(2, {2, -3});
  b.Curve(3, {3, -4});
  b.Curve(4, {4, -1});
}

// Point elements on the 4 points and lines of the 4 curves of a SquareGrid.
inline void AddSquareLinesAndPoints(DocBuilder& b, const Grid& g) {
  const int n = g.nx;
  b.Element(0, 1, kPoint, {g.tag(0, 0)});
  b.Element(0, 2, kPoint, {g.tag(n, 0)});
  b.Element(0, 3, kPoint, {g.tag(n, n)});
  b.Element(0, 4, kPoint, {g.tag(0, n)});
  b.Lines(1, GridLine(g, 0, 0, 1, 0, n + 1));
  b.Lines(2, GridLine(g, n, 0, 0, 1, n + 1));
  b.Lines(3, GridLine(g, n, n, -1, 0, n + 1));
  b.Lines(4, GridLine(g, 0, n, 0, -1, n + 1));
}

// The unit square as a geometry (triangles) or a mesh (quads) document.
inline DocBuilder SquareBuilder(int n, bool quads) {
  DocBuilder b;
  AddSquareEntities(b);
  b.Surface(1, {1, 2, 3, 4});
  const Grid g = SquareGrid(n);
  AddSquareLinesAndPoints(b, g);
  AddGrid(b, 1, g, quads);
  return b;
}

// Two unit squares side by side sharing curve 2 (x = 1): surface 1 = {1 2 3 4}, surface 2 on
// [1,2]x[0,1] bounded by curves 5: 2->5, 6: 5->6, 7: 6->3 and -2.
inline MshDocument TwoSquares(int n, bool quads) {
  DocBuilder b;
  AddSquareEntities(b);
  b.Point(5, {2, 0, 0});
  b.Point(6, {2, 1, 0});
  b.Curve(5, {2, -5});
  b.Curve(6, {5, -6});
  b.Curve(7, {6, -3});
  b.Surface(1, {1, 2, 3, 4});
  b.Surface(2, {5, 6, 7, -2});
  const Grid g1 = SquareGrid(n);
  AddSquareLinesAndPoints(b, g1);
  AddGrid(b, 1, g1, quads);
  Grid g2 = SquareGrid(n, 1.0, 1000);
  const auto tag2 = g2.tag;
  g2.tag = [g1, tag2](int i, int j) { return i == 0 ? g1.tag(g1.nx, j) : tag2(i, j); };
  g2.on = [n](int i, int j) -> EntityRef {
    if (i == 0) return j == 0 ? EntityRef{EntityDim::kVertex, 2}
                      : j == n ? EntityRef{EntityDim::kVertex, 3}
                               : EntityRef{EntityDim::kCurve, 2};
    if (i == n && j == 0) return {EntityDim::kVertex, 5};
    if (i == n && j == n) return {EntityDim::kVertex, 6};
    if (j == 0) return {EntityDim::kCurve, 5};
    if (i == n) return {EntityDim::kCurve, 6};
    if (j == n) return {EntityDim::kCurve, 7};
    return {EntityDim::kFace, 2};
  };
  b.Element(0, 5, kPoint, {g2.tag(n, 0)});
  b.Element(0, 6, kPoint, {g2.tag(n, n)});
  b.Lines(5, GridLine(g2, 0, 0, 1, 0, n + 1));
  b.Lines(6, GridLine(g2, n, 0, 0, 1, n + 1));
  b.Lines(7, GridLine(g2, n, n, -1, 0, n + 1));
  AddGrid(b, 2, g2, quads);
  return b.Build();
}

// Cylinder strip of radius 1 and height 1 around z: points 1 (1,0,0) and 2 (1,0,1), closed
// circles 1 (z = 0, 1 -1) and 2 (z = 1, 2 -2), seam 3 (1 -> 2 along x = 1, y = 0); surface 1
// bounded by 1 3 -2 -3. nx cells around, ny along z; node (i, j) with i mod nx.
inline Grid CylinderGrid(int nx, int ny) {
  Grid g;
  g.nx = nx;
  g.ny = ny;
  g.xyz = [nx, ny](int i, int j) {
    const double t = 2.0 * std::numbers::pi * (i % nx) / nx;
    return Vec3(std::cos(t), std::sin(t), double(j) / ny);
  };
  g.tag = [nx](int i, int j) { return 1 + (i % nx) + int64_t{j} * nx; };
  g.on = [nx, ny](int i, int j) -> EntityRef {
    const bool seam = i % nx == 0;
    if (j == 0) return seam ? EntityRef{EntityDim::kVertex, 1} : EntityRef{EntityDim::kCurve, 1};
    if (j == ny) return seam ? EntityRef{EntityDim::kVertex, 2} : EntityRef{EntityDim::kCurve, 2};
    return seam ? EntityRef{EntityDim::kCurve, 3} : EntityRef{EntityDim::kFace, 1};
  };
  return g;
}

inline MshDocument Cylinder(int nx, int ny, bool quads) {
  DocBuilder b;
  b.Point(1, {1, 0, 0});
  b.Point(2, {1, 0, 1});
  b.Curve(1, {1, -1});
  b.Curve(2, {2, -2});
  b.Curve(3, {1, -2});
  b.Surface(1, {1, 3, -2, -3});
  const Grid g = CylinderGrid(nx, ny);
  b.Element(0, 1, kPoint, {g.tag(0, 0)});
  b.Element(0, 2, kPoint, {g.tag(0, ny)});
  b.Lines(1, GridLine(g, 0, 0, 1, 0, nx + 1));
  b.Lines(2, GridLine(g, 0, ny, 1, 0, nx + 1));
  b.Lines(3, GridLine(g, 0, 0, 0, 1, ny + 1));
  AddGrid(b, 1, g, quads);
  return b.Build();
}

// Finds the element block of (dim, entity, type) in `doc`, nullptr if none.
inline MshElementBlock* FindElementBlock(MshDocument& doc, int dim, int entity, int type) {
  for (MshElementBlock& block : doc.element_blocks) {
    if (block.entity_dim == dim && block.entity_tag == entity && block.element_type == type) {
      return &block;
    }
  }
  return nullptr;
}

// A four-sided surface (points 1..4, curves 1: bottom, 2: right, 3: top, 4: left, surface 1)
// meshed by a grid of nx × ny cells at xyz(i, j), node tags 1 + i + j (nx + 1).
inline Grid FourSidedGrid(int nx, int ny, std::function<Vec3(int, int)> xyz) {
  Grid g;
  g.nx = nx;
  g.ny = ny;
  g.xyz = std::move(xyz);
  g.tag = [nx](int i, int j) { return static_cast<int64_t>(1 + i + j * (nx + 1)); };
  g.on = [nx, ny](int i, int j) -> EntityRef {
    const bool left = i == 0, right = i == nx, bottom = j == 0, top = j == ny;
    if (bottom && left) return {EntityDim::kVertex, 1};
    if (bottom && right) return {EntityDim::kVertex, 2};
    if (top && right) return {EntityDim::kVertex, 3};
    if (top && left) return {EntityDim::kVertex, 4};
    if (bottom) return {EntityDim::kCurve, 1};
    if (right) return {EntityDim::kCurve, 2};
    if (top) return {EntityDim::kCurve, 3};
    if (left) return {EntityDim::kCurve, 4};
    return {EntityDim::kFace, 1};
  };
  return g;
}

// The document of a FourSidedGrid: its entities, its cells as quads or triangles, the corner
// points and the four boundary polylines.
inline MshDocument FourSidedDocument(const Grid& g, bool quads) {
  DocBuilder b;
  b.Point(1, g.xyz(0, 0));
  b.Point(2, g.xyz(g.nx, 0));
  b.Point(3, g.xyz(g.nx, g.ny));
  b.Point(4, g.xyz(0, g.ny));
  b.Curve(1, {1, -2});
  b.Curve(2, {2, -3});
  b.Curve(3, {3, -4});
  b.Curve(4, {4, -1});
  b.Surface(1, {1, 2, 3, 4});
  AddGrid(b, 1, g, quads);
  b.Element(0, 1, kPoint, {g.tag(0, 0)});
  b.Element(0, 2, kPoint, {g.tag(g.nx, 0)});
  b.Element(0, 3, kPoint, {g.tag(g.nx, g.ny)});
  b.Element(0, 4, kPoint, {g.tag(0, g.ny)});
  b.Lines(1, GridLine(g, 0, 0, 1, 0, g.nx + 1));
  b.Lines(2, GridLine(g, g.nx, 0, 0, 1, g.ny + 1));
  b.Lines(3, GridLine(g, g.nx, g.ny, -1, 0, g.nx + 1));
  b.Lines(4, GridLine(g, 0, g.ny, 0, -1, g.ny + 1));
  return b.Build();
}

}  // namespace shellsmooth::testing
