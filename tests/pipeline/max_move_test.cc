// The move limit (SmoothOptions::max_move, core/geometry/move_limit.h) on every bundled case and
// stage with F = 0.2 and F = 0.5: every node ends within F × its local element size (the mean
// length of its distinct input element edges, computed here independently) of its input
// position — curve nodes along their curve (arc length between the input's and a fresh binding
// of the output's location), face nodes in a straight line; the report's max_move agrees;
// nothing inverted; nodes on their entities; vertex nodes unmoved; the quality still improves.
// Also: a limit that never binds (F = 1000) gives the bit-identical output of no limit.
// Built twice: SHELLSMOOTH_SLOW_CASES selects only the large case (ctest label "slow").
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "core/geometry/mesh_binding.h"
#include "core/pipeline/smooth_mesh.h"
#include "gtest/gtest.h"
#include "tests/common/case_loading.h"
#include "tests/common/pipeline_checks.h"
#include "tests/common/test_data.h"

namespace shellsmooth {
namespace {

constexpr const char* kLargeCase = "casting_ribs_large";
// Slack of the comparison with the limit (relative; the stages compare with 1e-9).
constexpr double kTolerance = 1e-7;

using Param = std::tuple<std::string, SmoothStage, double>;

using testing::StageName;

// Mean length of the distinct element edges at each node of `mesh` (0 for a node in none).
std::vector<double> MeanEdgeLengths(const ShellMesh& mesh) {
  std::vector<std::pair<int32_t, int32_t>> edges;
  for (int32_t e = 0; e < mesh.NumElements(); ++e) {
    const int k = mesh.NumCorners(e);
    for (int c = 0; c < k; ++c) {
      const int32_t a = mesh.element_nodes[e][c], b = mesh.element_nodes[e][(c + 1) % k];
      if (a != b) edges.emplace_back(std::min(a, b), std::max(a, b));
    }
  }
  std::sort(edges.begin(), edges.end());
  edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
  std::vector<double> sum(mesh.NumNodes(), 0.0);
  std::vector<int> count(mesh.NumNodes(), 0);
  for (const auto& [a, b] : edges) {
    const double len = (mesh.xyz[a] - mesh.xyz[b]).norm();
    sum[a] += len;
    sum[b] += len;
    ++count[a];
    ++count[b];
  }
  for (int32_t v = 0; v < mesh.NumNodes(); ++v) sum[v] = count[v] > 0 ? sum[v] / count[v] : 0.0;
  return sum;
}

const quality::MetricSummary& Summary(const quality::QualityReport& r, quality::Metric m) {
  return r.metrics[static_cast<size_t>(m)];
}

class MaxMoveCase : public ::testing::TestWithParam<Param> {};

TEST_P(MaxMoveCase, EveryNodeWithinItsLimit) {
  const auto& [name, stage, factor] = GetParam();
  auto loaded = testing::LoadCase(testing::CaseDir(name));
  ASSERT_TRUE(loaded.ok()) << loaded.status();
  const ShellMesh& in = loaded->mesh;
  SmoothOptions options;
  options.stage = stage;
  options.max_move = factor;
  auto result = SmoothMesh(in, loaded->geometry, options);
  ASSERT_TRUE(result.ok()) << result.status();
  const ShellMesh& out = result->mesh;
  const GeometryIndex& index = loaded->geometry->index;

  auto bind_in = MeshBinding::Bind(in, loaded->geometry);
  auto bind_out = MeshBinding::Bind(out, loaded->geometry);
  ASSERT_TRUE(bind_in.ok()) << bind_in.status();
  ASSERT_TRUE(bind_out.ok()) << bind_out.status();
  const std::vector<double> size = MeanEdgeLengths(in);
  double worst = 0.0, largest = 0.0;
  int moved = 0;
  for (int32_t v = 0; v < in.NumNodes(); ++v) {
    const NodeLocation& a = bind_in->locations()[v];
    const NodeLocation& b = bind_out->locations()[v];
    double d = (out.xyz[v] - in.xyz[v]).norm();
    if (a.dim == EntityDim::kCurve) {
      ASSERT_EQ(b.dim, EntityDim::kCurve) << "node " << in.node_tags[v];
      ASSERT_EQ(b.entity, a.entity) << "curve node " << in.node_tags[v] << " changed curves";
      const CurveLocator* curve = index.curve(a.entity);
      ASSERT_NE(curve, nullptr);
      d = std::abs(curve->ArcLength(b.segment, b.tau) - curve->ArcLength(a.segment, a.tau));
      if (curve->closed()) d = std::min(d, curve->Length() - d);
    }
    if (d > 0.0) ++moved;
    largest = std::max(largest, d);
    const double limit = factor * size[v];
    ASSERT_LE(d, limit * (1.0 + kTolerance) + 1e-12 * loaded->geometry->diagonal)
        << "node " << in.node_tags[v] << " moved " << d << " (limit " << limit << ", "
        << (a.dim == EntityDim::kCurve ? "along its curve" : "straight") << ")";
    if (limit > 0.0) worst = std::max(worst, d / limit);
  }
  EXPECT_GT(moved, 0) << "the limit froze the mesh";

  // The report's summary is the same measure.
  ASSERT_TRUE(result->max_move.has_value());
  EXPECT_EQ(result->max_move->factor, factor);
  EXPECT_LE(result->max_move->worst_ratio, 1.0 + kTolerance);
  EXPECT_NEAR(result->max_move->worst_ratio, worst, 1e-6);
  EXPECT_NEAR(result->max_move->max_distance, largest, 1e-9 * loaded->geometry->diagonal);

  // Nothing inverted.
  ASSERT_TRUE(result->before.inverted.has_value() && result->after.inverted.has_value());
  EXPECT_LE(*result->after.inverted, *result->before.inverted);
  if (*result->before.inverted == 0) {
    EXPECT_EQ(*result->after.inverted, 0);
  }

  // Nodes on their entities (curve nodes off their polylines by at most the Hermite lift),
  // vertex nodes unmoved.
  EXPECT_TRUE(testing::NodesOnTheirEntities(in, out, loaded->geometry, result->max_lift_deviation));

  // The quality still improves: the global stage raises the mean distortion, the local stage
  // lowers the count failing its target (taper).
  const auto& d_in = Summary(result->before, quality::Metric::kDistortion);
  const auto& d_out = Summary(result->after, quality::Metric::kDistortion);
  const auto& t_in = Summary(result->before, options.local.target.metric);
  const auto& t_out = Summary(result->after, options.local.target.metric);
  std::printf(
      "[ %s %s F=%g ] worst ratio %.9f, nodes at limit %lld, moved %d; mean distortion "
      "%.4f -> %.4f; %s failing %d -> %d\n",
      name.c_str(), StageName(stage).c_str(), factor, result->max_move->worst_ratio,
      static_cast<long long>(result->max_move->nodes_at_limit), moved, d_in.mean, d_out.mean,
      std::string(quality::MetricName(options.local.target.metric)).c_str(), t_in.failing,
      t_out.failing);
  if (stage == SmoothStage::kGlobal) {
    EXPECT_GT(d_out.mean, d_in.mean);
  } else {
    EXPECT_LE(t_out.failing, t_in.failing);
    if (t_in.failing > 0) {
      EXPECT_LT(t_out.failing, t_in.failing);
    }
  }
}

std::vector<Param> Params() {
  std::vector<Param> out;
  for (const std::string& name : testing::AllCases()) {
#ifdef SHELLSMOOTH_SLOW_CASES
    if (name != kLargeCase) continue;
#else
    if (name == kLargeCase) continue;
#endif
    for (SmoothStage s : {SmoothStage::kGlobal, SmoothStage::kLocal, SmoothStage::kBoth}) {
      for (double f : {0.2, 0.5}) out.emplace_back(name, s, f);
    }
  }
  return out;
}

std::string ParamName(const ::testing::TestParamInfo<Param>& info) {
  return std::get<0>(info.param) + "_" + StageName(std::get<1>(info.param)) + "_F" +
         (std::get<2>(info.param) == 0.2 ? "02" : "05");
}

INSTANTIATE_TEST_SUITE_P(Cases, MaxMoveCase, ::testing::ValuesIn(Params()), ParamName);
GTEST_ALLOW_UNINSTANTIATED_PARAMETERIZED_TEST(MaxMoveCase);

#ifndef SHELLSMOOTH_SLOW_CASES
// A limit no move reaches changes nothing: the same output, bit for bit, as no limit; and no
// report summary without a limit.
TEST(MaxMove, LimitThatNeverBindsChangesNothing) {
  SHELLSMOOTH_REQUIRE_CASE(dir, "smoke_bent_strip");
  auto loaded = testing::LoadCase(dir);
  ASSERT_TRUE(loaded.ok()) << loaded.status();
  SmoothOptions off;
  off.stage = SmoothStage::kBoth;
  SmoothOptions wide = off;
  wide.max_move = kMaxMoveFactor;
  auto a = SmoothMesh(loaded->mesh, loaded->geometry, off);
  auto b = SmoothMesh(loaded->mesh, loaded->geometry, wide);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_FALSE(a->max_move.has_value());
  ASSERT_TRUE(b->max_move.has_value());
  EXPECT_LT(b->max_move->worst_ratio, 0.01);
  EXPECT_EQ(a->mesh.xyz, b->mesh.xyz);
}

// A tighter limit moves the nodes less: the largest move never grows as F shrinks, and F = 0.05
// at least halves it.
TEST(MaxMove, TighterLimitMovesLess) {
  SHELLSMOOTH_REQUIRE_CASE(dir, "smoke_bent_strip");
  auto loaded = testing::LoadCase(dir);
  ASSERT_TRUE(loaded.ok()) << loaded.status();
  double previous = 1e300, unlimited = 0.0;
  for (double f : {0.0, 0.5, 0.2, 0.05}) {
    SmoothOptions o;
    o.stage = SmoothStage::kBoth;
    o.max_move = f;
    auto r = SmoothMesh(loaded->mesh, loaded->geometry, o);
    ASSERT_TRUE(r.ok()) << r.status();
    double largest = 0.0;
    for (int32_t v = 0; v < loaded->mesh.NumNodes(); ++v) {
      largest = std::max(largest, (r->mesh.xyz[v] - loaded->mesh.xyz[v]).norm());
    }
    EXPECT_LE(largest, previous) << "F = " << f;
    if (f == 0.0) unlimited = largest;
    previous = largest;
  }
  EXPECT_LT(previous, 0.5 * unlimited);
}
#endif

}  // namespace
}  // namespace shellsmooth
