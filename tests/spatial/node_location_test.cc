#include "core/spatial/node_location.h"

#include <cmath>
#include <string>

#include "core/spatial/geometry_index.h"
#include "gtest/gtest.h"

namespace shellsmooth {
namespace {

// Geometry: the square [0, 9]² in z = 0 as face 1, facets on a 3 × 3 grid of cells (points
// every 3 units); four vertices (tags 1..4 at the corners (0,0), (9,0), (9,9), (0,9)) and four
// curves: 1 bottom, 2 right, 3 top, 4 left, each a polyline of 4 grid points.
Brep SquareBrep() {
  Brep b;
  const auto id = [](int i, int j) { return j * 4 + i; };
  for (int j = 0; j < 4; ++j) {
    for (int i = 0; i < 4; ++i) {
      b.point_tags.push_back(100 + id(i, j));
      b.points.emplace_back(3.0 * i, 3.0 * j, 0.0);
    }
  }
  const int corners[4] = {id(0, 0), id(3, 0), id(3, 3), id(0, 3)};
  for (int v = 0; v < 4; ++v) {
    b.vertices.push_back({v + 1, corners[v]});
    b.vertex_index[v + 1] = v;
  }
  const auto curve = [&](int tag, int start, int end, std::vector<int32_t> polyline) {
    BrepCurve c;
    c.tag = tag;
    c.polyline = std::move(polyline);
    c.start_vertex = start;
    c.end_vertex = end;
    c.kind = CurveKind::kFree;
    c.faces = {0};
    b.curve_index[tag] = static_cast<int>(b.curves.size());
    b.curves.push_back(std::move(c));
  };
  curve(1, 0, 1, {id(0, 0), id(1, 0), id(2, 0), id(3, 0)});
  curve(2, 1, 2, {id(3, 0), id(3, 1), id(3, 2), id(3, 3)});
  curve(3, 2, 3, {id(3, 3), id(2, 3), id(1, 3), id(0, 3)});
  curve(4, 3, 0, {id(0, 3), id(0, 2), id(0, 1), id(0, 0)});
  // A degenerate curve (tag 5) without polyline.
  BrepCurve degenerate;
  degenerate.tag = 5;
  degenerate.kind = CurveKind::kDegenerate;
  b.curve_index[5] = static_cast<int>(b.curves.size());
  b.curves.push_back(degenerate);
  BrepFace face;
  face.tag = 1;
  for (int j = 0; j < 3; ++j) {
    for (int i = 0; i < 3; ++i) {
      face.facets.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      face.facets.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  }
  face.loops = {{{0, false}, {1, false}, {2, false}, {3, false}}};
  b.faces.push_back(std::move(face));
  b.face_index[1] = 0;
  return b;
}

// Mesh: 2 × 2 quads of size 4.5 on the square. Node tags 11..19 row by row; corners on the
// vertices, edge midpoints on the curves, the centre on the face.
ShellMesh SquareMesh() {
  ShellMesh m;
  const auto node = [&](double x, double y, EntityDim dim, int tag) {
    m.node_tags.push_back(11 + m.NumNodes());
    m.xyz.emplace_back(x, y, 0.0);
    m.classification.push_back({dim, tag});
  };
  node(0, 0, EntityDim::kVertex, 1);
  node(4.5, 0, EntityDim::kCurve, 1);
  node(9, 0, EntityDim::kVertex, 2);
  node(0, 4.5, EntityDim::kCurve, 4);
  node(4.5, 4.5, EntityDim::kFace, 1);
  node(9, 4.5, EntityDim::kCurve, 2);
  node(0, 9, EntityDim::kVertex, 4);
  node(4.5, 9, EntityDim::kCurve, 3);
  node(9, 9, EntityDim::kVertex, 3);
  m.element_nodes = {{0, 1, 4, 3}, {1, 2, 5, 4}, {3, 4, 7, 6}, {4, 5, 8, 7}};
  m.element_tags = {1, 2, 3, 4};
  m.element_face = {1, 1, 1, 1};
  m.BuildNodeIndex();
  return m;
}

TEST(LocateMeshNodesTest, LocatesEveryKindOfNode) {
  const Brep brep = SquareBrep();
  const ShellMesh mesh = SquareMesh();
  auto index = GeometryIndex::Build(brep);
  ASSERT_TRUE(index.ok()) << index.status();
  EXPECT_NE(index->curve(0), nullptr);
  EXPECT_EQ(index->curve(4), nullptr);  // degenerate
  EXPECT_NE(index->face(0), nullptr);
  auto locs = LocateMeshNodes(mesh, brep, *index);
  ASSERT_TRUE(locs.ok()) << locs.status();
  ASSERT_EQ(locs->size(), 9u);
  // Vertex node (9, 9) on vertex 3 = index 2.
  EXPECT_EQ((*locs)[8].dim, EntityDim::kVertex);
  EXPECT_EQ((*locs)[8].entity, 2);
  EXPECT_EQ((*locs)[8].distance, 0.0);
  // (4.5, 0) on curve 1: segment 1 (x from 3 to 6), τ = 0.5.
  EXPECT_EQ((*locs)[1].dim, EntityDim::kCurve);
  EXPECT_EQ((*locs)[1].entity, 0);
  EXPECT_EQ((*locs)[1].segment, 1);
  EXPECT_DOUBLE_EQ((*locs)[1].tau, 0.5);
  // (4.5, 9) on curve 3, which runs from x = 9 to 0: segment 1, τ = 0.5.
  EXPECT_EQ((*locs)[7].entity, 2);
  EXPECT_EQ((*locs)[7].segment, 1);
  EXPECT_DOUBLE_EQ((*locs)[7].tau, 0.5);
  // (4.5, 4.5) on the face: a facet of the middle cell, barycentric reproduces the point.
  const NodeLocation& centre = (*locs)[4];
  EXPECT_EQ(centre.dim, EntityDim::kFace);
  EXPECT_EQ(centre.entity, 0);
  const FaceLocator* face = index->face(0);
  EXPECT_NEAR((face->PointAt(centre.facet, centre.bary) - mesh.xyz[4]).norm(), 0.0, 1e-14);
  EXPECT_NEAR(centre.bary[0] + centre.bary[1] + centre.bary[2], 1.0, 1e-15);
  for (const NodeLocation& l : *locs) EXPECT_LT(l.distance, 1e-14);

  const NodeDistanceSummary s = SummariseNodeDistances(mesh, brep, *locs);
  EXPECT_LT(s.max_distance_rel, 1e-15);
}

TEST(LocateMeshNodesTest, NodeMovedOffItsCurveIsNamed) {
  const Brep brep = SquareBrep();
  ShellMesh mesh = SquareMesh();
  auto index = GeometryIndex::Build(brep);
  ASSERT_TRUE(index.ok());
  // Node 12 at (4.5, 0) on curve 1 moved 1.0 inwards: the shortest edge of its two quads is
  // now its edge to the centre node, 3.5; tolerance 1 % = 0.035.
  mesh.xyz[1].y() = 1.0;
  auto locs = LocateMeshNodes(mesh, brep, *index);
  ASSERT_FALSE(locs.ok());
  EXPECT_EQ(locs.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(locs.status().message(),
            "mesh node 12 classified on curve 1 lies 1 from it (local element size 3.5, "
            "tolerance 0.035)");
  // Moved by less than the tolerance: accepted, and the summary reports it.
  mesh.xyz[1].y() = 0.03;
  locs = LocateMeshNodes(mesh, brep, *index);
  ASSERT_TRUE(locs.ok()) << locs.status();
  NodeDistanceSummary s = SummariseNodeDistances(mesh, brep, *locs);
  EXPECT_NEAR(s.max_distance, 0.03, 1e-15);
  EXPECT_NEAR(s.max_distance_rel, 0.03 / brep.Diagonal(), 1e-15);
  EXPECT_EQ(s.worst_node_tag, 12);
  EXPECT_EQ(s.worst_entity, (EntityRef{EntityDim::kCurve, 1}));
  // A looser option accepts the larger move.
  mesh.xyz[1].y() = 1.0;
  LocateOptions loose;
  loose.relative_tolerance = 0.5;
  EXPECT_TRUE(LocateMeshNodes(mesh, brep, *index, loose).ok());
}

TEST(LocateMeshNodesTest, FaceAndVertexNodesOffTheirEntity) {
  const Brep brep = SquareBrep();
  ShellMesh mesh = SquareMesh();
  auto index = GeometryIndex::Build(brep);
  ASSERT_TRUE(index.ok());
  mesh.xyz[4].z() = 0.5;  // the centre node lifted off the face
  mesh.xyz[8].x() = 9.2;  // and a corner node off its vertex
  auto locs = LocateMeshNodes(mesh, brep, *index);
  ASSERT_FALSE(locs.ok());
  // First failing node in node order, the other one counted.
  EXPECT_EQ(locs.status().message(),
            "mesh node 15 classified on face 1 lies 0.5 from it (local element size 4.5, "
            "tolerance 0.045); 1 more node(s) fail this check");
}

TEST(LocateMeshNodesTest, BadClassificationsAreNamed) {
  const Brep brep = SquareBrep();
  auto index = GeometryIndex::Build(brep);
  ASSERT_TRUE(index.ok());
  {
    ShellMesh mesh = SquareMesh();
    mesh.classification[3] = {EntityDim::kCurve, 99};
    auto r = LocateMeshNodes(mesh, brep, *index);
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.status().message(),
              "mesh node 14 is classified on curve 99, which the geometry lacks");
  }
  {
    ShellMesh mesh = SquareMesh();
    mesh.classification[3] = {EntityDim::kCurve, 5};
    auto r = LocateMeshNodes(mesh, brep, *index);
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.status().message().find("mesh node 14 is classified on curve 5, which has no "
                                        "geometry"),
              std::string_view::npos)
        << r.status();
  }
  {
    ShellMesh mesh = SquareMesh();
    mesh.classification[0] = {EntityDim::kNone, 0};
    auto r = LocateMeshNodes(mesh, brep, *index);
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.status().message(), "mesh node 11 is not classified on any geometry entity");
  }
  {
    ShellMesh mesh = SquareMesh();
    mesh.xyz[2].x() = std::nan("");
    auto r = LocateMeshNodes(mesh, brep, *index);
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.status().message().find("mesh node 13 has non-finite coordinates"),
              std::string_view::npos);
  }
  {
    ShellMesh mesh = SquareMesh();
    mesh.element_nodes[2][1] = 42;
    auto r = LocateMeshNodes(mesh, brep, *index);
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.status().message().find("mesh element 3: corner 1 refers to node index 42"),
              std::string_view::npos);
  }
  {
    ShellMesh mesh = SquareMesh();
    Brep other = brep;
    other.curves.pop_back();
    other.curve_index.erase(5);
    auto r = LocateMeshNodes(mesh, other, *index);
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.status().message().find("was not built from this geometry"),
              std::string_view::npos);
  }
}

TEST(LocateMeshNodesTest, ParallelAndSerialAgree) {
  const Brep brep = SquareBrep();
  ShellMesh mesh = SquareMesh();
  mesh.xyz[1].y() = 0.01;
  mesh.xyz[4] += Vec3(0.3, -0.2, 0.02);
  auto index = GeometryIndex::Build(brep);
  ASSERT_TRUE(index.ok());
  LocateOptions serial;
  serial.parallel = false;
  auto a = LocateMeshNodes(mesh, brep, *index);
  auto b = LocateMeshNodes(mesh, brep, *index, serial);
  ASSERT_TRUE(a.ok()) << a.status();
  ASSERT_TRUE(b.ok());
  for (size_t i = 0; i < a->size(); ++i) {
    EXPECT_EQ((*a)[i].entity, (*b)[i].entity);
    EXPECT_EQ((*a)[i].segment, (*b)[i].segment);
    EXPECT_EQ((*a)[i].facet, (*b)[i].facet);
    EXPECT_EQ((*a)[i].distance, (*b)[i].distance);
  }
  EXPECT_NEAR((*a)[4].distance, 0.02, 1e-15);
}

TEST(GeometryIndexTest, ErrorsNameTheEntity) {
  Brep brep = SquareBrep();
  brep.curves[2].polyline[1] = 77;
  auto index = GeometryIndex::Build(brep);
  ASSERT_FALSE(index.ok());
  EXPECT_EQ(index.status().message(),
            "curve 3: polyline entry 1 refers to point 77, outside [0, 16)");
  brep = SquareBrep();
  brep.faces[0].facets[4][2] = -1;
  index = GeometryIndex::Build(brep);
  ASSERT_FALSE(index.ok());
  EXPECT_NE(index.status().message().find("face 1: facet 4 corner 2 refers to point -1"),
            std::string_view::npos);
}

}  // namespace
}  // namespace shellsmooth
