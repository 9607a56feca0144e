// Extremes never worse (core/quality/quality_floors.h) on every bundled case and every stage
// (SmoothMesh, default options): the output's minimum scaled Jacobian, minimum distortion,
// minimum corner angle, maximum corner angle and maximum aspect ratio are no worse than the
// input's; no element with a scaled Jacobian >= 0.05 on input ends below 0.05; nothing
// inverted that was not; nodes on their entities; vertex nodes unmoved.
// Built twice: SHELLSMOOTH_SLOW_CASES selects only the large case (ctest label "slow").
#include <cstdio>
#include <string>
#include <tuple>
#include <vector>

#include "core/geometry/mesh_binding.h"
#include "core/pipeline/smooth_mesh.h"
#include "core/quality/metrics.h"
#include "core/quality/quality_floors.h"
#include "core/quality/reference_normals.h"
#include "gtest/gtest.h"
#include "tests/common/case_loading.h"
#include "tests/common/pipeline_checks.h"
#include "tests/common/test_data.h"

namespace shellsmooth {
namespace {

constexpr const char* kLargeCase = "casting_ribs_large";

using Param = std::tuple<std::string, SmoothStage>;

using testing::StageName;

double ScaledJacobianOf(const ShellMesh& m, int32_t e) {
  std::array<Vec3, 4> c;
  const int nc = m.NumCorners(e);
  for (int k = 0; k < nc; ++k) c[k] = m.xyz[m.element_nodes[e][k]];
  return quality::ScaledJacobian(quality::Corners(c.data(), static_cast<size_t>(nc)));
}

class ExtremesCase : public ::testing::TestWithParam<Param> {};

TEST_P(ExtremesCase, NeverWorse) {
  const auto& [name, stage] = GetParam();
  auto loaded = testing::LoadCase(testing::CaseDir(name));
  ASSERT_TRUE(loaded.ok()) << loaded.status();
  const ShellMesh& in = loaded->mesh;
  SmoothOptions options;
  options.stage = stage;
  auto result = SmoothMesh(in, loaded->geometry, options);
  ASSERT_TRUE(result.ok()) << result.status();
  const ShellMesh& out = result->mesh;
  const Brep& brep = loaded->geometry->brep;

  auto normals_in = quality::ComputeReferenceNormals(in, brep);
  auto normals_out = quality::ComputeReferenceNormals(out, brep);
  ASSERT_TRUE(normals_in.ok() && normals_out.ok());
  const quality::QualityFloors before = quality::ComputeQualityFloors(in, *normals_in);
  const quality::QualityFloors after = quality::ComputeQualityFloors(out, *normals_out);
  std::printf(
      "[ %s %s ] min SJ %.6g -> %.6g, min distortion %.6g -> %.6g, min angle %.6f -> "
      "%.6f, max angle %.6f -> %.6f, max aspect ratio %.6g -> %.6g\n",
      name.c_str(), StageName(stage).c_str(), before.scaled_jacobian, after.scaled_jacobian,
      before.distortion, after.distortion, before.min_angle, after.min_angle, before.max_angle,
      after.max_angle, before.aspect_ratio, after.aspect_ratio);
  const double tol = quality::kFloorTolerance;
  EXPECT_GE(after.scaled_jacobian, before.scaled_jacobian - tol);
  EXPECT_GE(after.distortion, before.distortion - tol);
  EXPECT_GE(after.min_angle, before.min_angle - tol * before.min_angle);
  EXPECT_LE(after.max_angle, before.max_angle + tol * before.max_angle);
  EXPECT_LE(after.aspect_ratio, before.aspect_ratio + tol * before.aspect_ratio);
  EXPECT_TRUE(quality::ExtremesNoWorse(after, before));
  // The report's figures are the same extremes.
  auto summary = [](const quality::QualityReport& r, quality::Metric m) {
    return r.metrics[static_cast<size_t>(m)];
  };
  EXPECT_EQ(summary(result->after, quality::Metric::kScaledJacobian).min, after.scaled_jacobian);
  EXPECT_EQ(summary(result->after, quality::Metric::kMaxAngle).max, after.max_angle);

  // The per-element 0.05 rule.
  int dropped = 0;
  for (int32_t e = 0; e < in.NumElements(); ++e) {
    if (ScaledJacobianOf(in, e) >= quality::kProtectedScaledJacobian &&
        ScaledJacobianOf(out, e) < quality::kProtectedScaledJacobian) {
      ++dropped;
    }
  }
  EXPECT_EQ(dropped, 0) << "elements whose scaled Jacobian fell below 0.05";

  // Nothing inverted.
  ASSERT_TRUE(result->before.inverted.has_value() && result->after.inverted.has_value());
  EXPECT_LE(*result->after.inverted, *result->before.inverted);
  if (*result->before.inverted == 0) {
    EXPECT_EQ(*result->after.inverted, 0);
  }

  // Nodes on their entities (a fresh binding; curve nodes off their polylines by at most the
  // Hermite lift), vertex nodes unmoved.
  EXPECT_TRUE(testing::NodesOnTheirEntities(in, out, loaded->geometry, result->max_lift_deviation));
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
      out.emplace_back(name, s);
    }
  }
  return out;
}

std::string ParamName(const ::testing::TestParamInfo<Param>& info) {
  return std::get<0>(info.param) + "_" + StageName(std::get<1>(info.param));
}

INSTANTIATE_TEST_SUITE_P(Cases, ExtremesCase, ::testing::ValuesIn(Params()), ParamName);
GTEST_ALLOW_UNINSTANTIATED_PARAMETERIZED_TEST(ExtremesCase);

}  // namespace
}  // namespace shellsmooth
