// Classification by projection (core/geometry/classify_by_projection.h) on every bundled case:
// the mesh goes out as Nastran bulk data (no classification, PID = face tag), comes back, is
// classified on the geometry, and must match the .msh file's own classification node by node,
// element by element and chain by chain. Plus the errors, and SmoothMesh on a Nastran mesh.
#include "core/geometry/classify_by_projection.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <sstream>

#include "core/geometry/prepared_geometry.h"
#include "core/io/mesh_files.h"
#include "core/io/nastran_reader.h"
#include "core/pipeline/smooth_mesh.h"
#include "tests/common/test_data.h"

namespace shellsmooth {
namespace {

struct Loaded {
  ShellMesh msh;      // as read from mesh.msh (classified)
  ShellMesh nastran;  // the same mesh after a Nastran round trip (unclassified)
  std::shared_ptr<const PreparedGeometry> geometry;
};

Loaded Load(const std::filesystem::path& dir) {
  Loaded out;
  auto brep = ReadGeometryFile(testing::CaseGeometry(dir));
  EXPECT_TRUE(brep.ok()) << brep.status();
  auto mesh = ReadMeshFile(testing::CaseMesh(dir));
  EXPECT_TRUE(mesh.ok()) << mesh.status();
  if (!brep.ok() || !mesh.ok()) return out;
  std::ostringstream bdf;
  EXPECT_TRUE(WriteMesh(*mesh, MeshFileFormat::kNastran, bdf).ok());
  auto nastran = ReadNastran(bdf.str(), "round trip");
  EXPECT_TRUE(nastran.ok()) << nastran.status();
  auto geometry = PrepareGeometry(std::move(*brep));
  EXPECT_TRUE(geometry.ok()) << geometry.status();
  if (!nastran.ok() || !geometry.ok()) return out;
  out.msh = std::move(*mesh);
  out.nastran = std::move(*nastran);
  out.geometry = *geometry;
  return out;
}

class ClassifyOnCase : public ::testing::TestWithParam<std::string> {};

TEST_P(ClassifyOnCase, MatchesTheMshClassification) {
  SHELLSMOOTH_REQUIRE_CASE(dir, GetParam());
  Loaded c = Load(dir);
  ASSERT_FALSE(::testing::Test::HasFailure());
  ShellMesh& m = c.nastran;
  ASSERT_TRUE(IsUnclassified(m));
  ASSERT_FALSE(IsUnclassified(c.msh));
  auto r = ClassifyByProjection(m, *c.geometry);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(r->vertex_nodes + r->curve_nodes + r->face_nodes, m.NumNodes());
  // Nodes, by tag.
  int wrong = 0;
  for (int32_t i = 0; i < c.msh.NumNodes(); ++i) {
    const int32_t j = m.NodeIndex(c.msh.node_tags[i]);
    ASSERT_GE(j, 0);
    if (!(m.classification[j] == c.msh.classification[i]) && ++wrong <= 5) {
      ADD_FAILURE() << "node " << c.msh.node_tags[i] << ": projected on dim "
                    << static_cast<int>(m.classification[j].dim) << " tag "
                    << m.classification[j].tag << ", the file says dim "
                    << static_cast<int>(c.msh.classification[i].dim) << " tag "
                    << c.msh.classification[i].tag;
    }
  }
  EXPECT_EQ(wrong, 0);
  // Elements (same order: the Nastran writer keeps it) and their faces.
  ASSERT_EQ(m.NumElements(), c.msh.NumElements());
  for (int32_t e = 0; e < m.NumElements(); ++e) {
    ASSERT_EQ(m.element_tags[e], c.msh.element_tags[e]);
    EXPECT_EQ(m.element_face[e], c.msh.element_face[e]) << "element " << m.element_tags[e];
  }
  // Curve chains: the same node sequences (as tags) per curve.
  auto tags_of = [](const ShellMesh& mesh, const CurveNodeChain& chain) {
    std::vector<int64_t> t;
    for (int32_t v : chain.nodes) t.push_back(mesh.node_tags[v]);
    return t;
  };
  int chains_with_interior = 0;
  for (const CurveNodeChain& want : c.msh.curve_chains) {
    if (want.nodes.size() <= 2 && !want.closed) continue;  // no interior node: not projected
    ++chains_with_interior;
    const CurveNodeChain* got = nullptr;
    for (const CurveNodeChain& g : m.curve_chains) {
      if (g.curve_tag == want.curve_tag) got = &g;
    }
    ASSERT_NE(got, nullptr) << "curve " << want.curve_tag;
    EXPECT_EQ(got->closed, want.closed) << "curve " << want.curve_tag;
    std::vector<int64_t> a = tags_of(m, *got), b = tags_of(c.msh, want);
    if (want.closed && a != b) {
      // A closed chain may start at another node; compare as cycles.
      ASSERT_EQ(a.size(), b.size()) << "curve " << want.curve_tag;
      a.pop_back();
      b.pop_back();
      const auto it = std::find(a.begin(), a.end(), b.front());
      ASSERT_NE(it, a.end()) << "curve " << want.curve_tag;
      std::rotate(a.begin(), it, a.end());
    }
    EXPECT_EQ(a, b) << "curve " << want.curve_tag;
  }
  EXPECT_EQ(static_cast<int>(m.curve_chains.size()), chains_with_interior);
  std::printf(
      "[ %s ] %d vertex, %d curve, %d face nodes; largest distance %.3g (%.3g of the "
      "diagonal)\n",
      GetParam().c_str(), r->vertex_nodes, r->curve_nodes, r->face_nodes, r->max_distance,
      r->max_distance / c.geometry->diagonal);
}

INSTANTIATE_TEST_SUITE_P(Cases, ClassifyOnCase, ::testing::ValuesIn(testing::AllCases()),
                         [](const auto& param_info) { return param_info.param; });
GTEST_ALLOW_UNINSTANTIATED_PARAMETERIZED_TEST(ClassifyOnCase);

TEST(ClassifyByProjection, NodeOffTheGeometryIsNamed) {
  Loaded c = Load(testing::BundledSampleDir());
  ASSERT_FALSE(::testing::Test::HasFailure());
  ShellMesh m = c.nastran;
  const int32_t v = m.NumNodes() / 2;
  m.xyz[v] += Vec3(0.0, 0.0, c.geometry->diagonal);  // outside the model's bounding box
  const ShellMesh before = m;
  auto r = ClassifyByProjection(m, *c.geometry);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), absl::StatusCode::kInvalidArgument);
  const std::string msg(r.status().message());
  EXPECT_NE(msg.find("mesh node " + std::to_string(m.node_tags[v]) + " lies"), std::string::npos)
      << msg;
  EXPECT_NE(msg.find("0 more node(s)"), std::string::npos) << msg;
  EXPECT_TRUE(IsUnclassified(m));  // unchanged on error
  EXPECT_EQ(m.element_face, before.element_face);
}

TEST(ClassifyByProjection, ClassifiedMeshIsRefused) {
  Loaded c = Load(testing::BundledSampleDir());
  ASSERT_FALSE(::testing::Test::HasFailure());
  auto r = ClassifyByProjection(c.msh, *c.geometry);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(std::string(r.status().message()).find("already classified"), std::string::npos);
}

// SmoothMesh on the Nastran mesh gives the .msh result, and keeps the Nastran mesh's own
// (absent) classification and its PIDs.
TEST(ClassifyByProjection, SmoothingANastranMeshMatchesTheMshMesh) {
  Loaded c = Load(testing::BundledSampleDir());
  ASSERT_FALSE(::testing::Test::HasFailure());
  for (int32_t e = 0; e < c.nastran.NumElements(); ++e) c.nastran.element_face[e] = 7;  // PIDs
  SmoothOptions options;
  auto a = SmoothMesh(c.msh, c.geometry, options);
  auto b = SmoothMesh(c.nastran, c.geometry, options);
  ASSERT_TRUE(a.ok()) << a.status();
  ASSERT_TRUE(b.ok()) << b.status();
  EXPECT_FALSE(a->projection.has_value());
  ASSERT_TRUE(b->projection.has_value());
  double worst = 0.0, moved = 0.0;
  for (int32_t i = 0; i < c.msh.NumNodes(); ++i) {
    const int32_t j = c.nastran.NodeIndex(c.msh.node_tags[i]);
    worst = std::max(worst, (a->mesh.xyz[i] - b->mesh.xyz[j]).norm());
    moved = std::max(moved, (a->mesh.xyz[i] - c.msh.xyz[i]).norm());
  }
  EXPECT_GT(moved, 1e-3 * c.geometry->diagonal);
  // The Nastran round trip keeps 16 significant digits (large field).
  EXPECT_LT(worst, 1e-9 * c.geometry->diagonal);
  EXPECT_TRUE(IsUnclassified(b->mesh));
  EXPECT_EQ(b->mesh.element_face, c.nastran.element_face);
  EXPECT_EQ(b->after.inverted, a->after.inverted);
}

}  // namespace
}  // namespace shellsmooth
