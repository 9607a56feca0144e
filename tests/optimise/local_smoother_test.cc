// RunLocalSmoothing (paper §5, Algorithms 2–3): a constructed Fig. 11 case across a geometry
// edge, and every shared case (on the input meshes) with the default target and constraints.
#include <cstdio>
#include <string>

#include "core/optimise/local_smoother.h"
#include "gtest/gtest.h"
#include "tests/common/test_data.h"
#include "tests/optimise/case_check.h"

namespace shellsmooth {
namespace {

// Paper Fig. 11: quads failing taper on both sides of a geometry edge between two planar faces
// at an angle. Built from the bundled bent strip (three planar faces meeting at two straight
// vertical edges): an edge node is pushed 0.6 of the spacing along the edge towards its next
// node and its face neighbours 0.4 of the spacing the other way, which makes trapezoids with
// taper ≈ 0.56 on both faces. The local smoother must fix them by moving the edge node along
// the edge and the face nodes across the faces.
TEST(LocalSmootherTest, Fig11TaperAcrossGeometryEdge) {
  auto loaded = testing::LoadCase(testing::BundledSampleDir());
  ASSERT_TRUE(loaded.ok()) << loaded.status();
  ShellMesh mesh = loaded->mesh;
  const Brep& brep = loaded->geometry->brep;
  // A curve shared by two faces, with a chain of at least 5 nodes.
  const CurveNodeChain* chain = nullptr;
  for (const CurveNodeChain& c : mesh.curve_chains) {
    const int ci = brep.CurveIndex(c.curve_tag);
    if (ci >= 0 && brep.curves[ci].faces.size() == 2 && c.nodes.size() >= 5 && !c.closed) {
      chain = &c;
      break;
    }
  }
  ASSERT_NE(chain, nullptr) << "no inner curve shared by two faces in the sample";
  const size_t mid = chain->nodes.size() / 2;
  const int32_t e_i = chain->nodes[mid], e_next = chain->nodes[mid + 1];
  const Vec3 step = mesh.xyz[e_next] - mesh.xyz[e_i];
  // Face neighbours of e_i (sharing an element edge).
  std::vector<int32_t> neighbours;
  for (int32_t e = 0; e < mesh.NumElements(); ++e) {
    const auto& en = mesh.element_nodes[e];
    const int nc = mesh.NumCorners(e);
    for (int k = 0; k < nc; ++k) {
      if (en[k] != e_i) continue;
      for (int32_t nb : {en[(k + 1) % nc], en[(k + nc - 1) % nc]}) {
        if (mesh.classification[nb].dim == EntityDim::kFace) neighbours.push_back(nb);
      }
    }
  }
  std::sort(neighbours.begin(), neighbours.end());
  neighbours.erase(std::unique(neighbours.begin(), neighbours.end()), neighbours.end());
  ASSERT_EQ(neighbours.size(), 2u) << "expected one face neighbour on each side of the edge";
  mesh.xyz[e_i] += 0.6 * step;
  for (int32_t nb : neighbours) mesh.xyz[nb] -= 0.4 * step;
  const ShellMesh perturbed = mesh;

  auto binding = MeshBinding::Bind(mesh, loaded->geometry);
  ASSERT_TRUE(binding.ok()) << binding.status();
  LocalSmoothOptions options;
  const quality::Thresholds thresholds;
  auto normals = quality::ComputeReferenceNormals(mesh, brep);
  ASSERT_TRUE(normals.ok());
  const int failing0 = CountFailing(mesh, options.target, *normals);
  ASSERT_GE(failing0, 2) << "the construction must make quads on both faces fail taper";
  std::vector<ProgressEvent> events;
  auto stats = RunLocalSmoothing(mesh, *binding, options, thresholds,
                                 [&](const ProgressEvent& ev) { events.push_back(ev); }, nullptr);
  ASSERT_TRUE(stats.ok()) << stats.status();
  EXPECT_EQ(stats->failing_before, failing0);
  EXPECT_EQ(stats->failing_after, 0);
  EXPECT_EQ(CountFailing(mesh, options.target, *normals), 0);
  EXPECT_EQ(stats->stop_reason, "no_failures");
  EXPECT_GT(stats->edge_moves, 0);
  EXPECT_GT(stats->face_moves, 0);
  // The edge node moved along the edge (back towards its original place), the face nodes across
  // their faces.
  EXPECT_GT((mesh.xyz[e_i] - perturbed.xyz[e_i]).norm(), 0.05 * step.norm());
  for (int32_t nb : neighbours) EXPECT_NE(mesh.xyz[nb], perturbed.xyz[nb]);
  EXPECT_EQ(binding->locations()[e_i].dim, EntityDim::kCurve);
  // Progress: stage "local", iteration 0 = before, the last = after.
  ASSERT_GE(events.size(), 2u);
  EXPECT_EQ(events.front().stage, "local");
  EXPECT_EQ(events.front().failing, failing0);
  EXPECT_EQ(events.back().failing, 0);
  EXPECT_EQ(stats->iterations.size(), events.size());
  testing::ExpectLocalInvariants(perturbed, mesh, *binding, options, thresholds, *normals);
}

TEST(LocalSmootherTest, CancelledBeforeStart) {
  auto loaded = testing::LoadCase(testing::BundledSampleDir());
  ASSERT_TRUE(loaded.ok()) << loaded.status();
  ShellMesh mesh = loaded->mesh;
  auto binding = MeshBinding::Bind(mesh, loaded->geometry);
  ASSERT_TRUE(binding.ok());
  CancellationToken token;
  token.Cancel();
  LocalSmoothOptions options;
  options.target.value = 0.01;  // make sure something fails
  auto stats = RunLocalSmoothing(mesh, *binding, options, {}, {}, &token);
  EXPECT_EQ(stats.status().code(), absl::StatusCode::kCancelled);
}

TEST(LocalSmootherTest, MismatchedBindingIsAnError) {
  auto loaded = testing::LoadCase(testing::BundledSampleDir());
  ASSERT_TRUE(loaded.ok()) << loaded.status();
  ShellMesh mesh = loaded->mesh;
  auto binding = MeshBinding::Bind(mesh, loaded->geometry);
  ASSERT_TRUE(binding.ok());
  mesh.xyz.push_back(Vec3::Zero());
  auto stats = RunLocalSmoothing(mesh, *binding, {}, {}, {}, nullptr);
  EXPECT_EQ(stats.status().code(), absl::StatusCode::kInvalidArgument);
}

TEST(LocalSmootherCasesTest, AllSharedCasesButTheLarge) {
  int ran = 0;
  for (const std::string& name : testing::AllCases()) {
    if (name == "casting_ribs_large") continue;  // local_smoother_large_test (LABELS slow)
    SCOPED_TRACE(name);
    testing::RunLocalCase(name);
    ++ran;
  }
  if (ran == 0) GTEST_SKIP() << "no shared cases found under " << testing::SharedDataDir();
}

}  // namespace
}  // namespace shellsmooth
