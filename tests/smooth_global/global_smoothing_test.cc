// Global smoothing (Algorithm 1) on the real cases of tests/data, both schemes: valid in,
// valid out; nodes on their entities; vertex nodes unmoved; tags and connectivity unchanged;
// quality improved; convergence within 10 iterations; scale invariance.
// Built twice: SHELLSMOOTH_SLOW_CASES selects only the large case (ctest label "slow").
#include <algorithm>
#include <cstdio>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/geometry/mesh_binding.h"
#include "core/geometry/prepared_geometry.h"
#include "core/io/mesh_files.h"
#include "core/quality/reference_normals.h"
#include "core/smooth/global_smoother.h"
#include "core/pipeline/smooth_mesh.h"
#include "gtest/gtest.h"
#include "tests/common/case_loading.h"
#include "tests/common/test_data.h"

namespace shellsmooth {
namespace {

using testing::kLargeCase;

std::vector<std::string> SelectedCases() { return testing::SweepCases(); }

struct Loaded {
  Brep brep;
  ShellMesh mesh;
};

Loaded Load(const std::string& name) {
  const auto dir = testing::CaseDir(name);
  auto brep = ReadGeometryFile(testing::CaseGeometry(dir));
  EXPECT_TRUE(brep.ok()) << brep.status();
  auto mesh = ReadMeshFile(testing::CaseMesh(dir));
  EXPECT_TRUE(mesh.ok()) << mesh.status();
  return {std::move(*brep), std::move(*mesh)};
}

const quality::MetricSummary& Distortion(const quality::QualityReport& r) {
  return r.metrics[static_cast<size_t>(quality::Metric::kDistortion)];
}

double ShortestEdge(const ShellMesh& m, int32_t e) {
  double shortest = std::numeric_limits<double>::infinity();
  const int k = m.NumCorners(e);
  for (int c = 0; c < k; ++c) {
    shortest = std::min(
        shortest, (m.xyz[m.element_nodes[e][(c + 1) % k]] - m.xyz[m.element_nodes[e][c]]).norm());
  }
  return shortest;
}

// Smallest ratio over the elements of their shortest edge in `out` to that in `in`.
double SmallestShortestEdgeRatio(const ShellMesh& in, const ShellMesh& out) {
  double r = std::numeric_limits<double>::infinity();
  for (int32_t e = 0; e < in.NumElements(); ++e) {
    r = std::min(r, ShortestEdge(out, e) / ShortestEdge(in, e));
  }
  return r;
}

using Param = std::tuple<std::string, SmoothScheme, bool>;  // case, scheme, lift

class GlobalSmoothingCase : public ::testing::TestWithParam<Param> {};

TEST_P(GlobalSmoothingCase, ValidInValidOutAndImproved) {
  const auto& [name, scheme, lift] = GetParam();
  Loaded in = Load(name);
  ASSERT_FALSE(::testing::Test::HasFailure());
  auto geometry = PrepareGeometry(in.brep);
  ASSERT_TRUE(geometry.ok()) << geometry.status();
  SmoothOptions options;
  options.global.scheme = scheme;
  options.global.hermite_lift = lift;
  // casting_ribs_large, local scheme: 11 iterations since the extreme floors
  // (quality_floors.h) hold back some face nodes (measured; 10 before them).
  const size_t max_iterations = name == kLargeCase && scheme == SmoothScheme::kLocal ? 11 : 10;
  options.global.iterations = static_cast<int>(max_iterations);
  int events = 0;
  auto result = SmoothMesh(in.mesh, *geometry, options,
                           [&](const ProgressEvent&) { ++events; });
  ASSERT_TRUE(result.ok()) << result.status();
  const ShellMesh& out = result->mesh;

  // Tags, connectivity, classification, 1D/0D elements unchanged.
  EXPECT_EQ(out.node_tags, in.mesh.node_tags);
  EXPECT_EQ(out.element_tags, in.mesh.element_tags);
  EXPECT_EQ(out.element_nodes, in.mesh.element_nodes);
  EXPECT_EQ(out.element_face, in.mesh.element_face);
  ASSERT_EQ(out.classification.size(), in.mesh.classification.size());
  for (size_t i = 0; i < out.classification.size(); ++i) {
    ASSERT_EQ(out.classification[i].dim, in.mesh.classification[i].dim) << i;
    ASSERT_EQ(out.classification[i].tag, in.mesh.classification[i].tag) << i;
    if (in.mesh.classification[i].dim == EntityDim::kVertex) {
      ASSERT_EQ(out.xyz[i], in.mesh.xyz[i]) << "vertex node " << in.mesh.node_tags[i] << " moved";
    }
  }
  EXPECT_EQ(out.lines.size(), in.mesh.lines.size());
  EXPECT_EQ(out.points.size(), in.mesh.points.size());

  // Valid out: nothing inverted in 3D or uv that was valid on input.
  auto bind_in = MeshBinding::Bind(in.mesh, *geometry);
  ASSERT_TRUE(bind_in.ok()) << bind_in.status();
  auto normals = quality::ComputeReferenceNormals(in.mesh, (*geometry)->brep);
  ASSERT_TRUE(normals.ok());
  const std::vector<int32_t> bad_in = InvalidElements(in.mesh, *bind_in, *normals);
  auto bind_out = MeshBinding::Bind(out, *geometry);
  ASSERT_TRUE(bind_out.ok()) << bind_out.status();
  const std::vector<int32_t> bad_out = InvalidElements(out, *bind_out, *normals);
  std::vector<int32_t> new_bad;
  std::set_difference(bad_out.begin(), bad_out.end(), bad_in.begin(), bad_in.end(),
                      std::back_inserter(new_bad));
  EXPECT_TRUE(new_bad.empty()) << new_bad.size() << " elements became invalid, first "
                               << (new_bad.empty() ? 0 : out.element_tags[new_bad[0]]);
  ASSERT_TRUE(result->before.inverted.has_value() && result->after.inverted.has_value());
  // Zero inverted after when none came in; never more than came in.
  EXPECT_LE(*result->after.inverted, *result->before.inverted);
  if (*result->before.inverted == 0) {
    EXPECT_EQ(*result->after.inverted, 0);
  }

  // No element's shortest edge shrank below min_edge_ratio of its input shortest edge.
  const auto shortest_edge = ShortestEdge;
  int shrunk = 0;  // shortest edge below 20 % of the input's: nodes clustered
  for (int32_t e = 0; e < out.NumElements(); ++e) {
    // The Hermite lift moves edge nodes by ≤ 0.5 % of their shortest edge after the checks.
    ASSERT_GE(shortest_edge(out, e),
              options.min_edge_ratio * shortest_edge(in.mesh, e) * (1.0 - 0.011))
        << "element " << out.element_tags[e];
    if (shortest_edge(out, e) < 0.2 * shortest_edge(in.mesh, e)) ++shrunk;
  }
  // The floor above is a last resort, not the result: on casting_ribs_large α = 1 edge weights
  // clustered the nodes between fan faces, 127 elements (0.26 %) below 20 %; the capped
  // default leaves 16–18 (0.04 %), the other cases none.
  EXPECT_LE(shrunk, out.NumElements() / 1000) << shrunk << " elements shrank below 20 %";

  // Nodes on their entities.
  const double diag = (*geometry)->diagonal;
  const double tol = 1e-6 * diag;
  const double curve_tol = tol + (lift ? result->max_lift_deviation : 0.0);
  for (size_t i = 0; i < out.xyz.size(); ++i) {
    const NodeLocation& loc = bind_out->locations()[i];
    if (loc.dim == EntityDim::kFace) {
      ASSERT_LE(loc.distance, tol) << "face node " << out.node_tags[i];
    } else if (loc.dim == EntityDim::kCurve) {
      ASSERT_LE(loc.distance, curve_tol) << "curve node " << out.node_tags[i];
    }
  }
  if (!lift) {
    EXPECT_EQ(result->max_lift_deviation, 0.0);
  }

  // Quality and convergence.
  const auto& b = Distortion(result->before);
  const auto& a = Distortion(result->after);
  EXPECT_GE(a.min, b.min);
  EXPECT_GT(a.mean, b.mean);
  EXPECT_LT(a.failing, b.failing);
  EXPECT_EQ(result->stop_reason, "converged");
  // Within the default 10 iterations (11 above). casting_ribs_large takes exactly 10 in both
  // schemes before the extreme floors, 10 / 11 (global / local scheme) with them (18 /
  // 18 with its fan apexes free, 12 / 11 with a curve node's size taken from all its element
  // edges, 10 / 11 with the local face stage's former SOR factor 1.6), sweep_channel 9 / 10.
  EXPECT_LE(result->iterations.size(), max_iterations);
  EXPECT_EQ(events, static_cast<int>(result->iterations.size()) + 2);  // init + iterations + done
  std::printf("[ %s %s lift=%d ] distortion min %.4f -> %.4f, mean %.4f -> %.4f, below 0.3: "
              "%d -> %d (%+d), iterations %zu, max lift deviation %.3g (%.3g of diagonal), "
              "inverted %d -> %d\n",
              name.c_str(), scheme == SmoothScheme::kLocal ? "local" : "global", lift ? 1 : 0,
              b.min, a.min, b.mean, a.mean, b.failing, a.failing, a.failing - b.failing,
              result->iterations.size(), result->max_lift_deviation,
              result->max_lift_deviation / diag, *result->before.inverted,
              *result->after.inverted);
}

TEST_P(GlobalSmoothingCase, ScaleInvariant) {
  const auto& [name, scheme, lift] = GetParam();
  Loaded in = Load(name);
  ASSERT_FALSE(::testing::Test::HasFailure());
  constexpr double kScale = 1000.0;
  Loaded scaled = in;
  for (Vec3& p : scaled.brep.points) p *= kScale;
  for (Vec3& p : scaled.mesh.xyz) p *= kScale;
  SmoothOptions options;
  options.global.scheme = scheme;
  options.global.hermite_lift = lift;
  auto g1 = PrepareGeometry(in.brep);
  auto g2 = PrepareGeometry(scaled.brep);
  ASSERT_TRUE(g1.ok() && g2.ok());
  auto r1 = SmoothMesh(in.mesh, *g1, options);
  auto r2 = SmoothMesh(scaled.mesh, *g2, options);
  ASSERT_TRUE(r1.ok()) << r1.status();
  ASSERT_TRUE(r2.ok()) << r2.status();
  const double diag = (*g1)->diagonal;
  double worst = 0.0;
  for (size_t i = 0; i < r1->mesh.xyz.size(); ++i) {
    worst = std::max(worst, (r2->mesh.xyz[i] / kScale - r1->mesh.xyz[i]).norm() / diag);
  }
  // casting_ribs_large, local scheme, differed by 1.07e-4 of the diagonal until the face
  // smoother stopped testing corners of three fixed nodes (a straight boundary's collinear
  // corner, whose sign rounding decided); now 7e-10 mm here as well.
  EXPECT_LE(worst, 1e-9);
  EXPECT_EQ(r1->iterations.size(), r2->iterations.size());
}

std::vector<Param> Params() {
  std::vector<Param> out;
  for (const std::string& name : SelectedCases()) {
    for (SmoothScheme s : {SmoothScheme::kLocal, SmoothScheme::kGlobal}) {
      out.emplace_back(name, s, true);
      out.emplace_back(name, s, false);
    }
  }
  return out;
}

std::string ParamName(const ::testing::TestParamInfo<Param>& info) {
  const auto& [name, scheme, lift] = info.param;
  return name + (scheme == SmoothScheme::kLocal ? "_local" : "_global") +
         (lift ? "_lift" : "_nolift");
}

INSTANTIATE_TEST_SUITE_P(Cases, GlobalSmoothingCase, ::testing::ValuesIn(Params()), ParamName);
GTEST_ALLOW_UNINSTANTIATED_PARAMETERIZED_TEST(GlobalSmoothingCase);

// The bundled sample, read and prepared; nullopt (with a test failure) on error.
std::optional<testing::LoadedCase> LoadBundledSample() {
  absl::StatusOr<testing::LoadedCase> loaded = testing::LoadCase(testing::BundledSampleDir());
  EXPECT_TRUE(loaded.ok()) << loaded.status();
  if (!loaded.ok()) return std::nullopt;
  return *std::move(loaded);
}

TEST(GlobalSmoothing, BothStagesKeepTheMeshValid) {
  auto sample = LoadBundledSample();
  ASSERT_TRUE(sample.has_value());
  SmoothOptions options;
  options.stage = SmoothStage::kBoth;
  auto result = SmoothMesh(sample->mesh, sample->geometry, options);
  ASSERT_TRUE(result.ok()) << result.status();
  ASSERT_TRUE(result->after.inverted.has_value());
  EXPECT_EQ(*result->after.inverted, 0);
  EXPECT_FALSE(result->local_stop_reason.empty());
  EXPECT_FALSE(result->stop_reason.empty());
}

// SmoothOptions::min_edge_ratio floors every element's shortest edge (e.g. 0.3 for an
// explicit crash analysis, whose time step follows the smallest element).
TEST(GlobalSmoothing, MinEdgeRatioFloorsEveryShortestEdge) {
  auto sample = LoadBundledSample();
  ASSERT_TRUE(sample.has_value());
  for (SmoothScheme scheme : {SmoothScheme::kLocal, SmoothScheme::kGlobal}) {
    SmoothOptions options;
    options.global.scheme = scheme;
    options.global.hermite_lift = false;
    auto plain = SmoothMesh(sample->mesh, sample->geometry, options);
    ASSERT_TRUE(plain.ok()) << plain.status();
    EXPECT_LT(SmallestShortestEdgeRatio(sample->mesh, plain->mesh), 0.8);  // the floor below binds
    options.min_edge_ratio = 0.9;
    auto floored = SmoothMesh(sample->mesh, sample->geometry, options);
    ASSERT_TRUE(floored.ok()) << floored.status();
    EXPECT_GE(SmallestShortestEdgeRatio(sample->mesh, floored->mesh), 0.9 * (1.0 - 1e-12));
    ASSERT_TRUE(floored->after.inverted.has_value());
    EXPECT_EQ(*floored->after.inverted, 0);
  }
}

TEST(GlobalSmoothing, CancelledTokenGivesCancelled) {
  auto sample = LoadBundledSample();
  ASSERT_TRUE(sample.has_value());
  CancellationToken token;
  token.Cancel();
  EXPECT_EQ(SmoothMesh(sample->mesh, sample->geometry, SmoothOptions{}, {}, &token).status().code(),
            absl::StatusCode::kCancelled);
}

}  // namespace
}  // namespace shellsmooth
