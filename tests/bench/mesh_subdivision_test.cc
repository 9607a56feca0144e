// The scale cases' subdivision (tests/bench/mesh_subdivision.h) on two bundled cases: 4× the
// elements, 2× the mesh lines; the result writes as MSH and reads back as a valid mesh of the
// same geometry; every node on its entity; nothing inverted; the displacement moves most nodes,
// inverts nothing and is the same on every run.
#include "tests/bench/mesh_subdivision.h"

#include <string>

#include "core/geometry/mesh_binding.h"
#include "core/mesh/mesh_builder.h"
#include "core/quality/quality_report.h"
#include "core/quality/reference_normals.h"
#include "gtest/gtest.h"
#include "tests/common/case_loading.h"

namespace shellsmooth {
namespace {

int Inverted(const ShellMesh& mesh, const Brep& brep) {
  auto normals = quality::ComputeReferenceNormals(mesh, brep);
  EXPECT_TRUE(normals.ok()) << normals.status();
  if (!normals.ok()) return -1;
  int count = 0;
  for (int32_t e = 0; e < mesh.NumElements(); ++e) {
    std::array<Vec3, 4> c;
    const int nc = mesh.NumCorners(e);
    for (int k = 0; k < nc; ++k) c[k] = mesh.xyz[mesh.element_nodes[e][k]];
    count += quality::IsInverted(quality::Corners(c.data(), static_cast<size_t>(nc)), (*normals)[e])
                 ? 1
                 : 0;
  }
  return count;
}

void ExpectOnGeometry(const ShellMesh& mesh, const std::shared_ptr<const PreparedGeometry>& g) {
  auto binding = MeshBinding::Bind(mesh, g);
  ASSERT_TRUE(binding.ok()) << binding.status();
  const double tolerance = 1e-9 * g->diagonal;
  for (int32_t i = 0; i < mesh.NumNodes(); ++i) {
    ASSERT_LE(binding->locations()[i].distance, tolerance) << "node " << mesh.node_tags[i];
  }
}

class Subdivision : public ::testing::TestWithParam<std::string> {};

TEST_P(Subdivision, FourTimesTheElementsOnTheSameGeometry) {
  auto loaded = testing::LoadCase(testing::CaseDir(GetParam()));
  ASSERT_TRUE(loaded.ok()) << loaded.status();
  const ShellMesh& in = loaded->mesh;
  const Brep& brep = loaded->geometry->brep;
  const int inverted_in = Inverted(in, brep);

  auto finer = bench::SubdivideMesh(in, *loaded->geometry);
  ASSERT_TRUE(finer.ok()) << finer.status();
  EXPECT_EQ(finer->NumElements(), 4 * in.NumElements());
  EXPECT_EQ(finer->lines.size(), 2 * in.lines.size());
  EXPECT_EQ(finer->points.size(), in.points.size());
  // Euler: every element edge and line gets one node, every quad one more.
  int quads = 0;
  for (int32_t e = 0; e < in.NumElements(); ++e) quads += in.IsQuad(e) ? 1 : 0;
  EXPECT_GT(finer->NumNodes(), in.NumNodes() + quads);
  // The input's nodes are kept where they were.
  for (int32_t i = 0; i < in.NumNodes(); ++i) {
    ASSERT_EQ(finer->node_tags[i], in.node_tags[i]);
    ASSERT_EQ(finer->xyz[i], in.xyz[i]);
  }
  // Written and read back: a valid mesh (chains, classification) of the same geometry.
  auto reread = BuildShellMesh(ShellMeshToMsh(*finer), "subdivided");
  ASSERT_TRUE(reread.ok()) << reread.status();
  ASSERT_TRUE(CheckMeshAgainstBrep(*reread, brep).ok());
  EXPECT_EQ(reread->curve_chains.size(), finer->curve_chains.size());
  ExpectOnGeometry(*finer, loaded->geometry);
  EXPECT_EQ(Inverted(*finer, brep), inverted_in);

  ShellMesh displaced = *finer;
  auto moved = bench::DisplaceMesh(displaced, *loaded->geometry, 0.3, 7);
  ASSERT_TRUE(moved.ok()) << moved.status();
  EXPECT_GT(2 * *moved, displaced.NumNodes());
  ExpectOnGeometry(displaced, loaded->geometry);
  EXPECT_EQ(Inverted(displaced, brep), inverted_in);
  ShellMesh again = *finer;
  ASSERT_TRUE(bench::DisplaceMesh(again, *loaded->geometry, 0.3, 7).ok());
  EXPECT_EQ(again.xyz, displaced.xyz);
}

INSTANTIATE_TEST_SUITE_P(Cases, Subdivision,
                         ::testing::Values("smoke_bent_strip", "plate_hole_annuli", "pipe_seam"));

}  // namespace
}  // namespace shellsmooth
