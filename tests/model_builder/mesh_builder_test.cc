// BuildShellMesh, CheckMeshAgainstBrep and ShellMeshToMsh on MSH documents built in code.
#include "core/mesh/mesh_builder.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <limits>
#include <map>
#include <string>
#include <tuple>
#include <vector>

#include "core/brep/brep_builder.h"
#include "tests/model_builder/build_checks.h"
#include "tests/model_builder/msh_fixtures.h"

namespace shellsmooth {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;
using testing::ExpectSameBlocks;
using testing::ExpectSameMesh;
using testing::DocBuilder;
using testing::FindElementBlock;
using testing::kLine;
using testing::kPoint;
using testing::kQuad;
using testing::kTri;

constexpr char kSource[] = "mesh.msh";

std::vector<int64_t> ChainTags(const ShellMesh& mesh, int curve_tag) {
  for (const CurveNodeChain& chain : mesh.curve_chains) {
    if (chain.curve_tag != curve_tag) continue;
    std::vector<int64_t> tags;
    for (int32_t n : chain.nodes) tags.push_back(mesh.node_tags[n]);
    return tags;
  }
  return {};
}

std::string ErrorOf(const MshDocument& doc) {
  absl::StatusOr<ShellMesh> mesh = BuildShellMesh(doc, kSource);
  EXPECT_FALSE(mesh.ok());
  if (mesh.ok()) return "";
  EXPECT_EQ(mesh.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(std::string(mesh.status().message()), HasSubstr(kSource));
  return std::string(mesh.status().message());
}

// The quads of surface `surface` split into triangles (new tags from `first_tag`).
void SplitQuads(MshDocument& doc, int surface, int64_t first_tag) {
  MshElementBlock* quads = FindElementBlock(doc, 2, surface, kQuad);
  ASSERT_NE(quads, nullptr);
  MshElementBlock tris;
  tris.entity_dim = 2;
  tris.entity_tag = surface;
  tris.element_type = kTri;
  tris.nodes_per_element = 3;
  for (size_t e = 0; e < quads->tags.size(); ++e) {
    const int64_t* q = &quads->node_tags[4 * e];
    tris.tags.push_back(first_tag++);
    tris.node_tags.insert(tris.node_tags.end(), {q[0], q[1], q[2]});
    tris.tags.push_back(first_tag++);
    tris.node_tags.insert(tris.node_tags.end(), {q[0], q[2], q[3]});
  }
  *quads = tris;
}

TEST(BuildShellMeshTest, SquareQuadsClassificationAndChains) {
  absl::StatusOr<ShellMesh> mesh =
      BuildShellMesh(testing::SquareBuilder(2, /*quads=*/true).Build(), kSource);
  ASSERT_TRUE(mesh.ok()) << mesh.status();
  EXPECT_EQ(mesh->NumNodes(), 9);
  ASSERT_EQ(mesh->NumElements(), 4);
  for (int32_t e = 0; e < 4; ++e) {
    EXPECT_TRUE(mesh->IsQuad(e));
    EXPECT_EQ(mesh->element_face[e], 1);
  }
  EXPECT_EQ(mesh->element_tags[0], 13);  // 4 points + 8 lines come first
  EXPECT_EQ(mesh->node_tags[mesh->element_nodes[0][2]], 5);
  EXPECT_EQ(mesh->classification[mesh->NodeIndex(5)], (EntityRef{EntityDim::kFace, 1}));
  EXPECT_EQ(mesh->classification[mesh->NodeIndex(1)], (EntityRef{EntityDim::kVertex, 1}));
  EXPECT_EQ(mesh->classification[mesh->NodeIndex(8)], (EntityRef{EntityDim::kCurve, 3}));
  EXPECT_EQ(mesh->lines.size(), 8u);
  EXPECT_EQ(mesh->points.size(), 4u);
  ASSERT_EQ(mesh->curve_chains.size(), 4u);
  EXPECT_THAT(ChainTags(*mesh, 1), ElementsAre(1, 2, 3));
  EXPECT_THAT(ChainTags(*mesh, 2), ElementsAre(3, 6, 9));
  EXPECT_THAT(ChainTags(*mesh, 3), ElementsAre(9, 8, 7));
  EXPECT_THAT(ChainTags(*mesh, 4), ElementsAre(7, 4, 1));
  for (const CurveNodeChain& chain : mesh->curve_chains) EXPECT_FALSE(chain.closed);
}

TEST(BuildShellMeshTest, CylinderChainsClosedCirclesAndSeam) {
  constexpr int kNx = 6, kNy = 3;
  absl::StatusOr<ShellMesh> mesh =
      BuildShellMesh(testing::Cylinder(kNx, kNy, /*quads=*/true), kSource);
  ASSERT_TRUE(mesh.ok()) << mesh.status();
  EXPECT_EQ(mesh->NumElements(), kNx * kNy);
  EXPECT_THAT(ChainTags(*mesh, 1), ElementsAre(1, 2, 3, 4, 5, 6, 1));
  EXPECT_THAT(ChainTags(*mesh, 2), ElementsAre(19, 20, 21, 22, 23, 24, 19));
  EXPECT_THAT(ChainTags(*mesh, 3), ElementsAre(1, 7, 13, 19));
  for (const CurveNodeChain& chain : mesh->curve_chains) {
    EXPECT_EQ(chain.closed, chain.curve_tag != 3) << "curve " << chain.curve_tag;
  }
}

TEST(ShellMeshToMshTest, RoundTripKeepsTagsClassificationAndConnectivity) {
  MshDocument mixed = testing::TwoSquares(3, /*quads=*/true);
  SplitQuads(mixed, 2, 5000);
  const std::vector<MshDocument> docs = {testing::SquareBuilder(3, true).Build(),
                                         testing::Cylinder(5, 2, true), mixed};
  for (const MshDocument& doc : docs) {
    absl::StatusOr<ShellMesh> mesh = BuildShellMesh(doc, kSource);
    ASSERT_TRUE(mesh.ok()) << mesh.status();
    const MshDocument out = ShellMeshToMsh(*mesh);
    ExpectSameBlocks(doc, out);
    absl::StatusOr<ShellMesh> again = BuildShellMesh(out, kSource);
    ASSERT_TRUE(again.ok()) << again.status();
    ExpectSameMesh(*mesh, *again);
  }
  absl::StatusOr<ShellMesh> mesh = BuildShellMesh(mixed, kSource);
  ASSERT_TRUE(mesh.ok());
  int tris = 0;
  for (int32_t e = 0; e < mesh->NumElements(); ++e) tris += mesh->IsQuad(e) ? 0 : 1;
  EXPECT_EQ(tris, 18);
}

TEST(ShellMeshToMshTest, UnclassifiedNodesGoToTheirElementsSurface) {
  absl::StatusOr<ShellMesh> mesh = BuildShellMesh(testing::SquareBuilder(2, true).Build(), kSource);
  ASSERT_TRUE(mesh.ok());
  mesh->classification[mesh->NodeIndex(5)] = EntityRef{};
  const MshDocument out = ShellMeshToMsh(*mesh);
  absl::StatusOr<ShellMesh> again = BuildShellMesh(out, kSource);
  ASSERT_TRUE(again.ok()) << again.status();
  EXPECT_EQ(again->classification[again->NodeIndex(5)], (EntityRef{EntityDim::kFace, 1}));
}

// --- broken inputs -------------------------------------------------------------------------

MshDocument Square() { return testing::SquareBuilder(2, /*quads=*/true).Build(); }

TEST(BuildShellMeshErrorTest, SecondOrderTriangle) {
  DocBuilder b = testing::SquareBuilder(2, true);
  const int64_t element = b.Element(2, 1, 9, {1, 2, 5, 3, 4, 6});
  EXPECT_THAT(ErrorOf(b.Build()),
              HasSubstr("element " + std::to_string(element) +
                        " has gmsh type 9 (6-node triangle); only 3-node triangles and 4-node "
                        "quads are supported"));
}

TEST(BuildShellMeshErrorTest, NineNodeQuadAndTetrahedron) {
  {
    DocBuilder b = testing::SquareBuilder(2, true);
    const int64_t element = b.Element(2, 1, 10, {1, 2, 3, 4, 5, 6, 7, 8, 9});
    EXPECT_THAT(ErrorOf(b.Build()), HasSubstr("element " + std::to_string(element) +
                                              " has gmsh type 10 (9-node quadrangle)"));
  }
  {
    DocBuilder b = testing::SquareBuilder(2, true);
    const int64_t element = b.Element(2, 1, 4, {1, 2, 4, 5});
    EXPECT_THAT(ErrorOf(b.Build()), HasSubstr("element " + std::to_string(element) +
                                              " has gmsh type 4 (4-node tetrahedron)"));
  }
}

TEST(BuildShellMeshErrorTest, ShellOnACurve) {
  DocBuilder b = testing::SquareBuilder(2, true);
  const int64_t element = b.Element(1, 1, kTri, {1, 2, 5});
  const std::string error = ErrorOf(b.Build());
  EXPECT_THAT(error, HasSubstr("element " + std::to_string(element) + " (3-node triangle)"));
  EXPECT_THAT(error, HasSubstr("is on curve 1; shell elements must be on a surface"));
}

TEST(BuildShellMeshErrorTest, DuplicateNodeTag) {
  MshDocument doc = Square();
  MshNodeBlock extra;
  extra.entity_dim = 2;
  extra.entity_tag = 1;
  extra.tags = {2};
  extra.xyz = {Vec3(0.5, 0.0, 0.0)};
  doc.node_blocks.push_back(extra);
  EXPECT_THAT(ErrorOf(doc), HasSubstr("duplicate node tag 2 (on curve 1 and on surface 1)"));
}

TEST(BuildShellMeshErrorTest, DuplicateElementTag) {
  MshDocument doc = Square();
  MshElementBlock* quads = FindElementBlock(doc, 2, 1, kQuad);
  ASSERT_NE(quads, nullptr);
  quads->tags[1] = 3;  // a point element's tag
  EXPECT_THAT(ErrorOf(doc), HasSubstr("duplicate element tag 3"));
}

TEST(BuildShellMeshErrorTest, UndefinedNode) {
  DocBuilder b = testing::SquareBuilder(2, true);
  const int64_t element = b.Element(2, 1, kQuad, {1, 2, 999, 4});
  EXPECT_THAT(ErrorOf(b.Build()), HasSubstr("element " + std::to_string(element) +
                                            " on surface 1 references undefined node 999"));
}

TEST(BuildShellMeshErrorTest, RepeatedNodeInElement) {
  DocBuilder b = testing::SquareBuilder(2, true);
  const int64_t element = b.Element(2, 1, kQuad, {1, 2, 2, 4});
  EXPECT_THAT(ErrorOf(b.Build()),
              HasSubstr("element " + std::to_string(element) + " on surface 1 uses node 2 twice"));
}

TEST(BuildShellMeshErrorTest, UndeclaredEntity) {
  {
    MshDocument doc = Square();
    doc.node_blocks[0].entity_tag = 77;
    EXPECT_THAT(ErrorOf(doc), HasSubstr("node block on point 77, which is not declared"));
  }
  {
    DocBuilder b = testing::SquareBuilder(2, true);
    b.Element(2, 9, kQuad, {1, 2, 5, 4});
    EXPECT_THAT(ErrorOf(b.Build()), HasSubstr("element block on surface 9, which is not declared"));
  }
}

TEST(BuildShellMeshErrorTest, EmptyMesh) {
  MshDocument doc = Square();
  std::erase_if(doc.element_blocks, [](const MshElementBlock& b) { return b.entity_dim == 2; });
  EXPECT_THAT(ErrorOf(doc), HasSubstr("no shell elements"));
  EXPECT_THAT(ErrorOf(MshDocument{}), HasSubstr("no shell elements"));
}

TEST(BuildShellMeshErrorTest, MeshLinesBranch) {
  DocBuilder b = testing::SquareBuilder(2, true);
  b.Element(1, 1, kLine, {2, 5});
  const std::string error = ErrorOf(b.Build());
  EXPECT_THAT(error, HasSubstr("curve 1 (mesh lines)"));
  EXPECT_THAT(error, HasSubstr("branch at node 2"));
}

TEST(BuildShellMeshErrorTest, ChainNodeClassifiedElsewhere) {
  MshDocument doc = Square();
  for (MshNodeBlock& block : doc.node_blocks) {
    if (block.entity_dim == 1 && block.entity_tag == 1) block.entity_tag = 2;  // node 2
  }
  EXPECT_THAT(ErrorOf(doc),
              HasSubstr("curve 1: node 2 inside the chain of its lines is classified on curve 2"));
}

TEST(BuildShellMeshErrorTest, CurveNodeOutsideItsChain) {
  MshDocument doc = Square();
  MshElementBlock* lines = FindElementBlock(doc, 1, 2, kLine);
  ASSERT_NE(lines, nullptr);
  doc.element_blocks.erase(doc.element_blocks.begin() + (lines - doc.element_blocks.data()));
  EXPECT_THAT(ErrorOf(doc), HasSubstr("node 6 is classified on curve 2 but is not an interior "
                                      "node of that curve's chain of lines"));
}

TEST(BuildShellMeshErrorTest, NanCoordinates) {
  MshDocument doc = Square();
  doc.node_blocks[0].xyz[0].x() = std::numeric_limits<double>::infinity();
  EXPECT_THAT(ErrorOf(doc), HasSubstr("node 1 on point 1 has non-finite coordinates"));
}

// --- against the geometry ------------------------------------------------------------------

TEST(CheckMeshAgainstBrepTest, SquareMeshOnSquareGeometry) {
  absl::StatusOr<Brep> brep = BuildBrep(testing::SquareBuilder(4, false).Build(), "geometry.msh");
  ASSERT_TRUE(brep.ok()) << brep.status();
  absl::StatusOr<ShellMesh> mesh = BuildShellMesh(Square(), kSource);
  ASSERT_TRUE(mesh.ok()) << mesh.status();
  EXPECT_TRUE(CheckMeshAgainstBrep(*mesh, *brep).ok());

  // Within the tolerance (1e-9 of the diagonal sqrt 2).
  mesh->xyz[mesh->NodeIndex(9)].y() += 1e-12;
  EXPECT_TRUE(CheckMeshAgainstBrep(*mesh, *brep).ok());
  mesh->xyz[mesh->NodeIndex(9)].y() += 1e-6;
  const absl::Status moved = CheckMeshAgainstBrep(*mesh, *brep);
  EXPECT_EQ(moved.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(std::string(moved.message()),
              HasSubstr("mesh node 9 on point 3 lies 1e-06 from the geometry point (node 25)"));
}

TEST(CheckMeshAgainstBrepTest, EntitiesMissingFromTheGeometry) {
  absl::StatusOr<Brep> brep = BuildBrep(testing::SquareBuilder(4, false).Build(), "geometry.msh");
  ASSERT_TRUE(brep.ok()) << brep.status();
  absl::StatusOr<ShellMesh> mesh = BuildShellMesh(testing::TwoSquares(2, true), kSource);
  ASSERT_TRUE(mesh.ok()) << mesh.status();
  const absl::Status status = CheckMeshAgainstBrep(*mesh, *brep);
  EXPECT_EQ(status.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(std::string(status.message()), HasSubstr("which the geometry does not have"));

  // Only the element face is wrong.
  absl::StatusOr<ShellMesh> square = BuildShellMesh(Square(), kSource);
  ASSERT_TRUE(square.ok());
  square->element_face[2] = 2;
  EXPECT_THAT(std::string(CheckMeshAgainstBrep(*square, *brep).message()),
              HasSubstr("mesh element " + std::to_string(square->element_tags[2]) +
                        " is on surface 2"));
}

}  // namespace
}  // namespace shellsmooth
