// A graded mesh through the global stage with each size field (GlobalSmoothOptions::size_field;
// docs/algorithms.md §2.6): a plate with a hole meshed by gmsh (graded_plate.py: python3-gmsh,
// /usr/bin/python3) with 4:1 refinement toward the hole and every 20th interior node distorted.
// Both size fields: nothing inverted, every node on its entity, the distortion failures at
// least halved (the uniform cases: 90–100 %). The share of elements whose area stays within
// 0.8–1.25× the input's is printed for both and must reach 93 % with `input`, and be no lower
// than with `uniform` (docs/benchmarks.md "Size field": this radial grading is nearly
// conformal, which uniform keeps too).
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include <Eigen/Geometry>

#include "core/pipeline/smooth_mesh.h"
#include "core/quality/metrics.h"
#include "gtest/gtest.h"
#include "tests/common/case_loading.h"
#include "tests/common/pipeline_checks.h"

namespace shellsmooth {
namespace {

namespace fs = std::filesystem;

int Failing(const quality::QualityReport& report, quality::Metric metric) {
  return report.metrics[static_cast<size_t>(metric)].failing;
}

double Area(const ShellMesh& m, int32_t e) {
  const auto& n = m.element_nodes[e];
  const int k = n[3] < 0 ? 3 : 4;
  Vec3 a = Vec3::Zero();
  for (int c = 0; c < k; ++c) a += m.xyz[n[c]].cross(m.xyz[n[(c + 1) % k]]);
  return 0.5 * a.norm();
}

// Share of elements whose area in `out` is within [0.8, 1.25] × their area in `in`.
double AreaKept(const ShellMesh& in, const ShellMesh& out) {
  int kept = 0;
  for (int32_t e = 0; e < in.NumElements(); ++e) {
    const double r = Area(out, e) / Area(in, e);
    if (r >= 0.8 && r <= 1.25) ++kept;
  }
  return static_cast<double>(kept) / in.NumElements();
}

TEST(GradedPlate, InputSizeFieldKeepsTheGradingAndRepairs) {
  std::string pattern = (fs::temp_directory_path() / "shellsmooth-graded.XXXXXX").string();
  ASSERT_NE(mkdtemp(pattern.data()), nullptr);
  const fs::path dir = pattern;
  const std::string command =
      "/usr/bin/python3 " SHELLSMOOTH_GLOBAL_TEST_DIR "/graded_plate.py " + dir.string();
  ASSERT_EQ(std::system(command.c_str()), 0) << command;
  auto loaded = testing::LoadCase(dir);
  std::error_code ec;
  fs::remove_all(dir, ec);
  ASSERT_TRUE(loaded.ok()) << loaded.status();
  const ShellMesh& in = loaded->mesh;

  double kept[2] = {0.0, 0.0};
  for (SizeField sf : {SizeField::kInput, SizeField::kUniform}) {
    const char* name = sf == SizeField::kInput ? "input" : "uniform";
    SmoothOptions options;
    options.global.size_field = sf;
    auto result = SmoothMesh(in, loaded->geometry, options);
    ASSERT_TRUE(result.ok()) << name << ": " << result.status();
    const ShellMesh& out = result->mesh;
    ASSERT_TRUE(result->after.inverted.has_value());
    EXPECT_EQ(*result->after.inverted, 0) << name;
    const int before = Failing(result->before, quality::Metric::kDistortion);
    const int after = Failing(result->after, quality::Metric::kDistortion);
    kept[sf == SizeField::kInput ? 0 : 1] = AreaKept(in, out);
    std::printf("[ %s ] %d elements; distortion failing %d -> %d; area kept %.3f\n", name,
                in.NumElements(), before, after, AreaKept(in, out));
    EXPECT_GT(before, 0) << "the mesh gives the smoother nothing to do";
    EXPECT_LE(2 * after, before) << name;
    EXPECT_TRUE(
        testing::NodesOnTheirEntities(in, out, loaded->geometry, result->max_lift_deviation))
        << name;
  }
  EXPECT_GE(kept[0], 0.93);
  EXPECT_GE(kept[0], kept[1]);
}

}  // namespace
}  // namespace shellsmooth
