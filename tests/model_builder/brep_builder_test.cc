// BuildBrep on MSH documents built in code (tests/model_builder/msh_fixtures.h): chains, loops,
// curve kinds, and one broken input per check with the names the error must carry.
#include "core/brep/brep_builder.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <regex>
#include <string>
#include <vector>

#include "tests/model_builder/build_checks.h"
#include "tests/model_builder/msh_fixtures.h"

namespace shellsmooth {
namespace {

using ::testing::ElementsAre;
using ::testing::ElementsAreArray;
using ::testing::HasSubstr;
using testing::ExpectLoopsChain;
using testing::DocBuilder;
using testing::FindElementBlock;
using testing::kLine;
using testing::kTri;

constexpr char kSource[] = "geometry.msh";

std::vector<int64_t> PolylineTags(const Brep& brep, int curve_tag) {
  std::vector<int64_t> tags;
  for (int32_t p : brep.curves[brep.CurveIndex(curve_tag)].polyline) {
    tags.push_back(brep.point_tags[p]);
  }
  return tags;
}

std::vector<int> CurveFaceTags(const Brep& brep, int curve_tag) {
  std::vector<int> tags;
  for (int32_t f : brep.curves[brep.CurveIndex(curve_tag)].faces) tags.push_back(brep.faces[f].tag);
  return tags;
}

std::string ErrorOf(const MshDocument& doc) {
  absl::StatusOr<Brep> brep = BuildBrep(doc, kSource);
  EXPECT_FALSE(brep.ok());
  if (brep.ok()) return "";
  EXPECT_EQ(brep.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(std::string(brep.status().message()), HasSubstr(kSource));
  return std::string(brep.status().message());
}

TEST(BuildBrepTest, UnitSquareChainsLoopsAndFreeCurves) {
  const MshDocument doc = testing::SquareBuilder(4, /*quads=*/false).Build();
  absl::StatusOr<Brep> brep = BuildBrep(doc, kSource);
  ASSERT_TRUE(brep.ok()) << brep.status();
  EXPECT_EQ(brep->points.size(), 25u);
  ASSERT_EQ(brep->vertices.size(), 4u);
  ASSERT_EQ(brep->curves.size(), 4u);
  ASSERT_EQ(brep->faces.size(), 1u);
  EXPECT_EQ(brep->point_tags[brep->vertices[brep->VertexIndex(3)].point], 25);
  EXPECT_THAT(PolylineTags(*brep, 1), ElementsAre(1, 2, 3, 4, 5));
  EXPECT_THAT(PolylineTags(*brep, 2), ElementsAre(5, 10, 15, 20, 25));
  EXPECT_THAT(PolylineTags(*brep, 3), ElementsAre(25, 24, 23, 22, 21));
  EXPECT_THAT(PolylineTags(*brep, 4), ElementsAre(21, 16, 11, 6, 1));
  for (const BrepCurve& c : brep->curves) {
    EXPECT_EQ(c.kind, CurveKind::kFree) << "curve " << c.tag;
    EXPECT_FALSE(c.closed);
    EXPECT_THAT(c.faces, ElementsAre(0));
    EXPECT_EQ(brep->vertices[c.start_vertex].point, c.polyline.front());
    EXPECT_EQ(brep->vertices[c.end_vertex].point, c.polyline.back());
  }
  const BrepFace& face = brep->faces[0];
  EXPECT_EQ(face.tag, 1);
  EXPECT_EQ(face.facets.size(), 32u);
  ASSERT_EQ(face.loops.size(), 1u);
  ASSERT_EQ(face.loops[0].size(), 4u);
  for (int k = 0; k < 4; ++k) {
    EXPECT_EQ(brep->curves[face.loops[0][k].curve].tag, k + 1);
    EXPECT_FALSE(face.loops[0][k].reversed);
  }
  ExpectLoopsChain(*brep);
  EXPECT_EQ(brep->FaceIndex(1), 0);
  EXPECT_EQ(brep->CurveIndex(3), 2);
  EXPECT_EQ(brep->VertexIndex(4), 3);
  EXPECT_EQ(brep->FaceIndex(2), -1);
  EXPECT_NEAR(brep->Diagonal(), std::sqrt(2.0), 1e-15);
}

TEST(BuildBrepTest, TwoSquaresShareAManifoldCurve) {
  absl::StatusOr<Brep> brep = BuildBrep(testing::TwoSquares(3, /*quads=*/false), kSource);
  ASSERT_TRUE(brep.ok()) << brep.status();
  EXPECT_EQ(brep->faces.size(), 2u);
  // 16 + 16 grid nodes, 4 shared along x = 1.
  EXPECT_EQ(brep->points.size(), 28u);
  EXPECT_EQ(brep->curves[brep->CurveIndex(2)].kind, CurveKind::kManifold);
  EXPECT_THAT(CurveFaceTags(*brep, 2), ElementsAre(1, 2));
  for (int tag : {1, 3, 4, 5, 6, 7}) {
    EXPECT_EQ(brep->curves[brep->CurveIndex(tag)].kind, CurveKind::kFree) << "curve " << tag;
    EXPECT_EQ(brep->curves[brep->CurveIndex(tag)].faces.size(), 1u);
  }
  const BrepFace& second = brep->faces[brep->FaceIndex(2)];
  ASSERT_EQ(second.loops.size(), 1u);
  ASSERT_EQ(second.loops[0].size(), 4u);
  EXPECT_EQ(brep->curves[second.loops[0][3].curve].tag, 2);
  EXPECT_TRUE(second.loops[0][3].reversed);
  ExpectLoopsChain(*brep);
}

TEST(BuildBrepTest, CylinderSeamAppearsTwiceInOneLoop) {
  constexpr int kNx = 8, kNy = 2;
  absl::StatusOr<Brep> brep = BuildBrep(testing::Cylinder(kNx, kNy, /*quads=*/false), kSource);
  ASSERT_TRUE(brep.ok()) << brep.status();
  EXPECT_EQ(brep->points.size(), static_cast<size_t>(kNx * (kNy + 1)));
  const BrepCurve& seam = brep->curves[brep->CurveIndex(3)];
  EXPECT_EQ(seam.kind, CurveKind::kSeam);
  EXPECT_THAT(seam.faces, ElementsAre(0));
  EXPECT_FALSE(seam.closed);
  EXPECT_THAT(PolylineTags(*brep, 3), ElementsAre(1, 9, 17));
  for (int tag : {1, 2}) {
    const BrepCurve& circle = brep->curves[brep->CurveIndex(tag)];
    EXPECT_TRUE(circle.closed) << "curve " << tag;
    EXPECT_EQ(circle.kind, CurveKind::kFree);
    ASSERT_EQ(circle.polyline.size(), static_cast<size_t>(kNx + 1));
    EXPECT_EQ(circle.polyline.front(), circle.polyline.back());
    EXPECT_EQ(circle.polyline.front(), brep->vertices[circle.start_vertex].point);
  }
  EXPECT_THAT(PolylineTags(*brep, 1), ElementsAre(1, 2, 3, 4, 5, 6, 7, 8, 1));
  const BrepFace& face = brep->faces[0];
  ASSERT_EQ(face.loops.size(), 1u);
  const auto& loop = face.loops[0];
  ASSERT_EQ(loop.size(), 4u);
  std::vector<int> seam_positions;
  for (size_t k = 0; k < loop.size(); ++k) {
    if (brep->curves[loop[k].curve].tag == 3) seam_positions.push_back(static_cast<int>(k));
  }
  ASSERT_EQ(seam_positions.size(), 2u);
  EXPECT_NE(loop[seam_positions[0]].reversed, loop[seam_positions[1]].reversed);
  // The two sides of the seam are separated by a circle on each side.
  EXPECT_EQ(seam_positions[1] - seam_positions[0], 2);
  ExpectLoopsChain(*brep);
}

TEST(BuildBrepTest, ClosedCircleFollowsItsLineDirection) {
  DocBuilder b;
  b.Point(1, {1, 0, 0});
  b.Curve(1, {1, -1});
  constexpr int kN = 6;
  for (int k = 0; k < kN; ++k) {
    const double t = 2.0 * std::numbers::pi * k / kN;
    b.Node(k == 0 ? 0 : 1, 1, k + 1, Vec3(std::cos(t), std::sin(t), 0.0));
  }
  b.Element(0, 1, testing::kPoint, {1});
  // Lines stored clockwise (1 -> 6 -> 5 ... -> 2 -> 1) and not in chain order.
  b.Element(1, 1, kLine, {4, 3});
  b.Element(1, 1, kLine, {1, 6});
  b.Element(1, 1, kLine, {2, 1});
  b.Element(1, 1, kLine, {6, 5});
  b.Element(1, 1, kLine, {3, 2});
  b.Element(1, 1, kLine, {5, 4});
  absl::StatusOr<Brep> brep = BuildBrep(b.Build(), kSource);
  ASSERT_TRUE(brep.ok()) << brep.status();
  const BrepCurve& circle = brep->curves[0];
  EXPECT_TRUE(circle.closed);
  EXPECT_EQ(circle.kind, CurveKind::kUnused);
  EXPECT_TRUE(circle.faces.empty());
  EXPECT_EQ(circle.start_vertex, 0);
  EXPECT_EQ(circle.end_vertex, 0);
  EXPECT_THAT(PolylineTags(*brep, 1), ElementsAre(1, 6, 5, 4, 3, 2, 1));
}

TEST(BuildBrepTest, DegenerateCurveHasNoPolylineButClosesTheLoop) {
  DocBuilder b = testing::SquareBuilder(2, /*quads=*/false);
  b.Curve(5, {1, -1});  // collapsed edge at point 1, no lines
  MshDocument doc = b.Build();
  doc.entities.surfaces[0].bounding_curves = {1, 2, 3, 4, 5};
  absl::StatusOr<Brep> brep = BuildBrep(doc, kSource);
  ASSERT_TRUE(brep.ok()) << brep.status();
  const BrepCurve& degenerate = brep->curves[brep->CurveIndex(5)];
  EXPECT_EQ(degenerate.kind, CurveKind::kDegenerate);
  EXPECT_TRUE(degenerate.polyline.empty());
  EXPECT_THAT(degenerate.faces, ElementsAre(0));
  ASSERT_EQ(brep->faces[0].loops.size(), 1u);
  EXPECT_EQ(brep->faces[0].loops[0].size(), 5u);
  ExpectLoopsChain(*brep);
}

TEST(BuildBrepTest, TwoLoopsOuterFirst) {
  // A square face with a square hole: outer loop 1..4, inner loop 11..14 given first.
  DocBuilder b;
  testing::AddSquareEntities(b);
  b.Point(11, {1.0 / 3, 1.0 / 3, 0});
  b.Point(12, {2.0 / 3, 1.0 / 3, 0});
  b.Point(13, {2.0 / 3, 2.0 / 3, 0});
  b.Point(14, {1.0 / 3, 2.0 / 3, 0});
  b.Curve(11, {11, -12});
  b.Curve(12, {12, -13});
  b.Curve(13, {13, -14});
  b.Curve(14, {14, -11});
  b.Surface(1, {-14, -13, -12, -11, 1, 2, 3, 4});
  testing::Grid g = testing::SquareGrid(3);
  const auto on = g.on;
  g.on = [on](int i, int j) -> EntityRef {
    if (i >= 1 && i <= 2 && j >= 1 && j <= 2) {
      if (i == 1 && j == 1) return {EntityDim::kVertex, 11};
      if (i == 2 && j == 1) return {EntityDim::kVertex, 12};
      if (i == 2 && j == 2) return {EntityDim::kVertex, 13};
      return {EntityDim::kVertex, 14};
    }
    return on(i, j);
  };
  testing::AddSquareLinesAndPoints(b, g);
  b.Lines(11, {g.tag(1, 1), g.tag(2, 1)});
  b.Lines(12, {g.tag(2, 1), g.tag(2, 2)});
  b.Lines(13, {g.tag(2, 2), g.tag(1, 2)});
  b.Lines(14, {g.tag(1, 2), g.tag(1, 1)});
  for (int j = 0; j < 3; ++j) {
    for (int i = 0; i < 3; ++i) {
      if (i == 1 && j == 1) continue;  // the hole
      const int64_t p = g.tag(i, j), q = g.tag(i + 1, j), r = g.tag(i + 1, j + 1),
                    s = g.tag(i, j + 1);
      for (int jj = 0; jj <= 1; ++jj) {
        for (int ii = 0; ii <= 1; ++ii) {
          const EntityRef ref = g.on(i + ii, j + jj);
          b.Node(static_cast<int>(ref.dim), ref.tag, g.tag(i + ii, j + jj),
                 g.xyz(i + ii, j + jj));
        }
      }
      b.Element(2, 1, kTri, {p, q, r});
      b.Element(2, 1, kTri, {p, r, s});
    }
  }
  absl::StatusOr<Brep> brep = BuildBrep(b.Build(), kSource);
  ASSERT_TRUE(brep.ok()) << brep.status();
  const BrepFace& face = brep->faces[0];
  ASSERT_EQ(face.loops.size(), 2u);
  ASSERT_EQ(face.loops[0].size(), 4u);
  EXPECT_EQ(brep->curves[face.loops[0][0].curve].tag, 1);
  EXPECT_EQ(brep->curves[face.loops[1][0].curve].tag, 14);
  EXPECT_TRUE(face.loops[1][0].reversed);
  ExpectLoopsChain(*brep);
}

// --- broken inputs -------------------------------------------------------------------------

MshDocument Square() { return testing::SquareBuilder(4, /*quads=*/false).Build(); }

TEST(BuildBrepErrorTest, CurveBranch) {
  DocBuilder b = testing::SquareBuilder(4, false);
  b.Element(1, 1, kLine, {3, 8});
  const std::string error = ErrorOf(b.Build());
  EXPECT_THAT(error, HasSubstr("curve 1"));
  EXPECT_THAT(error, HasSubstr("branch at node 3"));
}

TEST(BuildBrepErrorTest, CurveGap) {
  MshDocument doc = Square();
  MshElementBlock* lines = FindElementBlock(doc, 1, 1, kLine);
  ASSERT_NE(lines, nullptr);
  ASSERT_EQ(lines->node_tags[2], 2);  // the second line, 2 -> 3
  lines->tags.erase(lines->tags.begin() + 1);
  lines->node_tags.erase(lines->node_tags.begin() + 2, lines->node_tags.begin() + 4);
  const std::string error = ErrorOf(doc);
  EXPECT_THAT(error, HasSubstr("curve 1"));
  EXPECT_THAT(error, HasSubstr("gap or several pieces"));
  EXPECT_THAT(error, HasSubstr("loose end at node 2"));
}

TEST(BuildBrepErrorTest, CurveInSeveralPiecesWithARing) {
  // An open chain plus a separate closed triangle of lines on the same curve.
  DocBuilder b = testing::SquareBuilder(4, false);
  b.Lines(1, {7, 8, 13, 7});
  const std::string error = ErrorOf(b.Build());
  EXPECT_THAT(error, HasSubstr("curve 1"));
  EXPECT_THAT(error, HasSubstr("several pieces"));
  EXPECT_THAT(error, HasSubstr("node 7"));
}

TEST(BuildBrepErrorTest, ChainNotEndingOnDeclaredPoint) {
  MshDocument doc = Square();
  doc.entities.curves[0].bounding_points = {1, -3};  // point 3 is node 25, the chain ends at 5
  const std::string error = ErrorOf(doc);
  EXPECT_THAT(error, HasSubstr("curve 1"));
  EXPECT_THAT(error, HasSubstr("from node 1 to node 5"));
  EXPECT_THAT(error, HasSubstr("end point's node 25"));
}

TEST(BuildBrepErrorTest, OpenBoundary) {
  MshDocument doc = Square();
  doc.entities.surfaces[0].bounding_curves = {1, 2, 3};
  const std::string error = ErrorOf(doc);
  EXPECT_THAT(error, HasSubstr("surface 1"));
  EXPECT_THAT(error, HasSubstr("do not close into loops at vertex 1"));
}

TEST(BuildBrepErrorTest, WrongSignDoesNotClose) {
  MshDocument doc = Square();
  doc.entities.surfaces[0].bounding_curves = {1, -2, 3, 4};
  const std::string error = ErrorOf(doc);
  EXPECT_THAT(error, HasSubstr("surface 1"));
  EXPECT_THAT(error, HasSubstr("do not close into loops"));
}

TEST(BuildBrepErrorTest, HoleInFacetsIsAnOpenEdgeNotOnACurve) {
  MshDocument doc = Square();
  MshElementBlock* tris = FindElementBlock(doc, 2, 1, kTri);
  ASSERT_NE(tris, nullptr);
  // Cell (1, 1): first triangle (7, 8, 13) is element index 2 * (1 * 4 + 1) = 10.
  constexpr int kRemoved = 10;
  const std::vector<int64_t> removed(tris->node_tags.begin() + 3 * kRemoved,
                                     tris->node_tags.begin() + 3 * kRemoved + 3);
  ASSERT_THAT(removed, ElementsAre(7, 8, 13));
  tris->tags.erase(tris->tags.begin() + kRemoved);
  tris->node_tags.erase(tris->node_tags.begin() + 3 * kRemoved,
                        tris->node_tags.begin() + 3 * kRemoved + 3);
  const std::string error = ErrorOf(doc);
  EXPECT_THAT(error, HasSubstr("surface 1"));
  EXPECT_THAT(error, HasSubstr("open facet edge"));
  std::smatch m;
  ASSERT_TRUE(std::regex_search(error, m, std::regex(R"(edge \((\d+), (\d+)\))"))) << error;
  EXPECT_THAT(removed, ::testing::Contains(std::stoll(m[1])));
  EXPECT_THAT(removed, ::testing::Contains(std::stoll(m[2])));
}

TEST(BuildBrepErrorTest, CurveSegmentNotAFacetEdge) {
  MshDocument doc = Square();
  MshElementBlock* lines = FindElementBlock(doc, 1, 1, kLine);
  ASSERT_NE(lines, nullptr);
  // Curve 1 as 1-2, 2-4, 4-5: skips node 3, so (2, 4) is no facet edge.
  lines->tags = {lines->tags[0], lines->tags[1], lines->tags[3]};
  lines->node_tags = {1, 2, 2, 4, 4, 5};
  const std::string error = ErrorOf(doc);
  EXPECT_THAT(error, HasSubstr("surface 1"));
  EXPECT_THAT(error, HasSubstr("bounding curve 1"));
  EXPECT_THAT(error, HasSubstr("segment (2, 4) is not a facet edge"));
}

TEST(BuildBrepErrorTest, FacetsMissingAlongTheSeam) {
  MshDocument doc = testing::Cylinder(6, 1, false);
  MshElementBlock* tris = FindElementBlock(doc, 2, 1, kTri);
  ASSERT_NE(tris, nullptr);
  // Remove the last cell's two triangles (those using seam nodes from the i = 6 side).
  tris->tags.resize(tris->tags.size() - 2);
  tris->node_tags.resize(tris->node_tags.size() - 6);
  const std::string error = ErrorOf(doc);
  EXPECT_THAT(error, HasSubstr("surface 1: facets do not conform with bounding curve"));
}

TEST(BuildBrepErrorTest, InconsistentOrientation) {
  MshDocument doc = Square();
  MshElementBlock* tris = FindElementBlock(doc, 2, 1, kTri);
  ASSERT_NE(tris, nullptr);
  std::swap(tris->node_tags[3 * 10 + 1], tris->node_tags[3 * 10 + 2]);  // (7, 13, 8)
  const std::string error = ErrorOf(doc);
  EXPECT_THAT(error, HasSubstr("surface 1"));
  EXPECT_THAT(error, HasSubstr("not consistently oriented"));
  EXPECT_THAT(error, ::testing::ContainsRegex(R"(edge \((7|13|8), (7|13|8)\))"));
}

TEST(BuildBrepErrorTest, UndefinedNode) {
  DocBuilder b = testing::SquareBuilder(2, false);
  const int64_t element = b.Element(2, 1, kTri, {1, 2, 999});
  const std::string error = ErrorOf(b.Build());
  EXPECT_THAT(error, HasSubstr("element " + std::to_string(element)));
  EXPECT_THAT(error, HasSubstr("undefined node 999"));
}

TEST(BuildBrepErrorTest, QuadsInGeometry) {
  const std::string error = ErrorOf(testing::SquareBuilder(2, /*quads=*/true).Build());
  EXPECT_THAT(error, HasSubstr("surface 1"));
  EXPECT_THAT(error, HasSubstr("4-node quadrangle"));
}

TEST(BuildBrepErrorTest, SecondOrderTriangle) {
  DocBuilder b = testing::SquareBuilder(2, false);
  const int64_t element = b.Element(2, 1, 9, {1, 2, 5, 3, 4, 6});
  const std::string error = ErrorOf(b.Build());
  EXPECT_THAT(error, HasSubstr("element " + std::to_string(element) +
                               " on surface 1 has gmsh type 9 (6-node triangle)"));
}

TEST(BuildBrepErrorTest, LineOnASurface) {
  DocBuilder b = testing::SquareBuilder(2, false);
  b.Element(2, 1, kLine, {1, 2});
  const std::string error = ErrorOf(b.Build());
  EXPECT_THAT(error, HasSubstr("2-node line"));
  EXPECT_THAT(error, HasSubstr("surface 1"));
}

TEST(BuildBrepErrorTest, NodeDefinedTwice) {
  MshDocument doc = Square();
  MshNodeBlock extra;
  extra.entity_dim = 2;
  extra.entity_tag = 1;
  extra.tags = {7};
  extra.xyz = {Vec3(0.25, 0.25, 0.0)};  // node 7 is (0.25, 0.25, 0): same coordinates
  doc.node_blocks.push_back(extra);
  absl::StatusOr<Brep> same = BuildBrep(doc, kSource);
  ASSERT_TRUE(same.ok()) << same.status();
  EXPECT_EQ(same->points.size(), 25u);
  doc.node_blocks.back().xyz[0] = Vec3(0.25, 0.5, 0.0);
  const std::string error = ErrorOf(doc);
  EXPECT_THAT(error, HasSubstr("node 7 is defined twice with different coordinates"));
}

TEST(BuildBrepErrorTest, UndeclaredEntities) {
  {
    MshDocument doc = Square();
    MshNodeBlock extra;
    extra.entity_dim = 2;
    extra.entity_tag = 99;
    extra.tags = {100};
    extra.xyz = {Vec3(5, 5, 5)};
    doc.node_blocks.push_back(extra);
    const std::string error = ErrorOf(doc);
    EXPECT_THAT(error, HasSubstr("node block on surface 99, which is not declared"));
  }
  {
    DocBuilder b = testing::SquareBuilder(2, false);
    b.Element(1, 42, kLine, {1, 2});
    EXPECT_THAT(ErrorOf(b.Build()), HasSubstr("element block on curve 42, which is not declared"));
  }
  {
    MshDocument doc = Square();
    doc.entities.surfaces[0].bounding_curves = {1, 2, 3, 4, 77};
    EXPECT_THAT(ErrorOf(doc), HasSubstr("surface 1: bounding curve 77 is not declared"));
  }
  {
    MshDocument doc = Square();
    doc.entities.curves[0].bounding_points = {1, -88};
    EXPECT_THAT(ErrorOf(doc), HasSubstr("curve 1: bounding point 88 is not declared"));
  }
}

TEST(BuildBrepErrorTest, NanCoordinates) {
  MshDocument doc = Square();
  MshNodeBlock* block = nullptr;
  for (MshNodeBlock& b : doc.node_blocks) {
    if (b.entity_dim == 2) block = &b;
  }
  ASSERT_NE(block, nullptr);
  block->xyz[0].y() = std::numeric_limits<double>::quiet_NaN();
  const int64_t tag = block->tags[0];
  const std::string error = ErrorOf(doc);
  EXPECT_THAT(error, HasSubstr("node " + std::to_string(tag) + " on surface 1"));
  EXPECT_THAT(error, HasSubstr("non-finite"));
}

TEST(BuildBrepErrorTest, FacetUsingANodeTwice) {
  DocBuilder b = testing::SquareBuilder(2, false);
  b.Element(2, 1, kTri, {1, 2, 1});
  EXPECT_THAT(ErrorOf(b.Build()), HasSubstr("uses node 1 twice"));
}

}  // namespace
}  // namespace shellsmooth
