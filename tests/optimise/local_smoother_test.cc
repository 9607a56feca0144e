// RunLocalSmoothing (paper §5, Algorithms 2–3): a constructed Fig. 11 case across a geometry
// edge, and every bundled case (on the input meshes) with the default target and constraints.
#include "core/optimise/local_smoother.h"

#include <algorithm>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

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

TEST(LocalSmootherTest, BadShortestEdgeFloorIsAnError) {
  auto loaded = testing::LoadCase(testing::BundledSampleDir());
  ASSERT_TRUE(loaded.ok()) << loaded.status();
  ShellMesh mesh = loaded->mesh;
  auto binding = MeshBinding::Bind(mesh, loaded->geometry);
  ASSERT_TRUE(binding.ok());
  LocalSmoothOptions ratio_one;
  ratio_one.min_edge_ratio = 1.0;
  auto a = RunLocalSmoothing(mesh, *binding, ratio_one, {}, {}, nullptr);
  EXPECT_EQ(a.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(a.status().message().find("min_edge_ratio"), std::string::npos) << a.status();
  LocalSmoothOptions short_reference;
  short_reference.reference_min_edge.assign(3, 1.0);
  auto b = RunLocalSmoothing(mesh, *binding, short_reference, {}, {}, nullptr);
  EXPECT_EQ(b.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(b.status().message().find("reference_min_edge has 3 values"), std::string::npos)
      << b.status();
}

// Shortest edge of every element of `mesh`.
std::vector<double> ShortestEdges(const ShellMesh& mesh) {
  std::vector<double> out(mesh.NumElements(), 0.0);
  for (int32_t e = 0; e < mesh.NumElements(); ++e) {
    const int nc = mesh.NumCorners(e);
    double shortest = std::numeric_limits<double>::infinity();
    for (int k = 0; k < nc; ++k) {
      shortest = std::min(shortest, (mesh.xyz[mesh.element_nodes[e][(k + 1) % nc]] -
                                     mesh.xyz[mesh.element_nodes[e][k]])
                                        .norm());
    }
    out[e] = shortest;
  }
  return out;
}

// LocalSmoothOptions::min_edge_ratio: with a target nearly every quad fails (taper < 0.01; 3
// iterations), no element's shortest edge ends below the ratio × its reference (the input's, or
// the one given), while without the floor some do.
TEST(LocalSmootherTest, ShortestEdgeFloorHolds) {
  auto loaded = testing::LoadCase(testing::BundledSampleDir());
  ASSERT_TRUE(loaded.ok()) << loaded.status();
  const std::vector<double> before = ShortestEdges(loaded->mesh);
  auto run = [&](double ratio, std::vector<double> reference) {
    ShellMesh mesh = loaded->mesh;
    auto binding = MeshBinding::Bind(mesh, loaded->geometry);
    EXPECT_TRUE(binding.ok()) << binding.status();
    LocalSmoothOptions options;
    options.target.value = 0.01;
    options.iterations = 3;
    options.min_edge_ratio = ratio;
    options.reference_min_edge = std::move(reference);
    auto stats = RunLocalSmoothing(mesh, *binding, options, {}, {}, nullptr);
    EXPECT_TRUE(stats.ok()) << stats.status();
    return ShortestEdges(mesh);
  };
  auto below = [&](const std::vector<double>& after, const std::vector<double>& reference,
                   double ratio) {
    int count = 0;
    for (size_t e = 0; e < after.size(); ++e) count += after[e] < ratio * reference[e] - 1e-12;
    return count;
  };
  const std::vector<double> free_run = run(0.0, {});
  EXPECT_GT(below(free_run, before, 0.9), 0) << "no edge shrank: the test shows nothing";
  EXPECT_EQ(below(run(0.9, {}), before, 0.9), 0);
  // A reference of its own (as SmoothMesh passes the input's): twice the input lengths.
  std::vector<double> doubled = before;
  for (double& v : doubled) v *= 2.0;
  const std::vector<double> after = run(0.45, doubled);
  EXPECT_EQ(below(after, doubled, 0.45), 0);
}

// LocalSmoothOptions::constraints_never_worse: with a target nearly every quad fails (taper <
// 0.01; 3 iterations) and angle constraints many quads fail from the start (min angle > 85, max
// angle < 95), no element ends worse (beyond a relative 1e-9) in a constraint it failed, while
// without the option some do; either way no constraint that held fails.
TEST(LocalSmootherTest, ConstraintsNeverWorseHolds) {
  auto loaded = testing::LoadCase(testing::BundledSampleDir());
  ASSERT_TRUE(loaded.ok()) << loaded.status();
  const ShellMesh& input = loaded->mesh;
  auto normals = quality::ComputeReferenceNormals(input, loaded->geometry->brep);
  ASSERT_TRUE(normals.ok()) << normals.status();
  LocalSmoothOptions options;
  options.target.value = 0.01;
  options.iterations = 3;
  options.constraints = {{quality::Metric::kMinAngle, MetricBound::Comparison::kGreater, 85.0},
                         {quality::Metric::kMaxAngle, MetricBound::Comparison::kLess, 95.0}};
  const quality::Thresholds thresholds;
  auto value = [&](const ShellMesh& m, int32_t e, const MetricBound& b) {
    std::array<Vec3, 4> c;
    for (int k = 0; k < m.NumCorners(e); ++k) c[k] = m.xyz[m.element_nodes[e][k]];
    return MetricValue(b.metric, quality::Corners(c.data(), m.NumCorners(e)), (*normals)[e]);
  };
  int failing_at_start = 0;
  auto worsened = [&](const ShellMesh& after) {
    int count = 0;
    failing_at_start = 0;
    for (int32_t e = 0; e < input.NumElements(); ++e) {
      if (input.NumCorners(e) != 4) continue;
      for (const MetricBound& b : options.constraints) {
        const double v0 = value(input, e, b), v1 = value(after, e, b);
        if (b.Holds(v0)) continue;
        ++failing_at_start;
        const double tol = 1e-9 * std::max(1.0, std::abs(v0));
        count += b.comparison == MetricBound::Comparison::kLess ? v1 > v0 + tol : v1 < v0 - tol;
      }
    }
    return count;
  };
  for (const bool never_worse : {false, true}) {
    SCOPED_TRACE(never_worse ? "never worse" : "default");
    ShellMesh mesh = input;
    auto binding = MeshBinding::Bind(mesh, loaded->geometry);
    ASSERT_TRUE(binding.ok()) << binding.status();
    options.constraints_never_worse = never_worse;
    auto stats = RunLocalSmoothing(mesh, *binding, options, thresholds, {}, nullptr);
    ASSERT_TRUE(stats.ok()) << stats.status();
    EXPECT_GT(stats->face_moves + stats->edge_moves, 0);
    const int count = worsened(mesh);
    EXPECT_GT(failing_at_start, 0) << "no constraint fails at the start: the test shows nothing";
    if (never_worse) {
      EXPECT_EQ(count, 0);
    } else {
      EXPECT_GT(count, 0) << "nothing got worse without the option: the test shows nothing";
    }
    testing::ExpectLocalInvariants(input, mesh, *binding, options, thresholds, *normals);
  }
}

TEST(LocalSmootherCasesTest, AllSharedCasesButTheLarge) {
  int ran = 0;
  for (const std::string& name : testing::AllCases()) {
    if (name == "casting_ribs_large") continue;  // local_smoother_large_test (LABELS slow)
    SCOPED_TRACE(name);
    testing::RunLocalCase(name);
    ++ran;
  }
  ASSERT_GT(ran, 0) << "no cases under " << testing::BundledDataDir();
}

}  // namespace
}  // namespace shellsmooth
