// Periodic faces of every topology, built with gmsh's OpenCASCADE kernel (periodic_faces.py:
// python3-gmsh, /usr/bin/python3): a whole torus (two seams crossing at one point, written by
// gmsh without signs), half a torus, a torus drilled through its seams' crossing, a cylinder
// whose seam a hole splits, a hole that also cuts the end circle, a hole whose corner touches
// the seam, and two holes touching the seam and each other at one point. Each initialises (every face parametrised), smooths in both stages with
// nothing inverted, every node on its entity and vertex nodes unmoved, and the distortion
// failures at least halved.
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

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

class PeriodicFace : public ::testing::TestWithParam<std::string> {
 protected:
  void SetUp() override {
    std::string pattern = (fs::temp_directory_path() / "shellsmooth-periodic.XXXXXX").string();
    ASSERT_NE(mkdtemp(pattern.data()), nullptr);
    dir_ = pattern;
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  fs::path dir_;
};

TEST_P(PeriodicFace, InitialisesAndSmooths) {
  const std::string shape = GetParam();
  const std::string command = "/usr/bin/python3 " SHELLSMOOTH_PARAM_TEST_DIR "/periodic_faces.py " +
                              shape + " " + dir_.string();
  ASSERT_EQ(std::system(command.c_str()), 0) << command;

  auto loaded = testing::LoadCase(dir_);
  ASSERT_TRUE(loaded.ok()) << loaded.status();
  const ShellMesh& in = loaded->mesh;
  SmoothOptions options;
  options.stage = SmoothStage::kBoth;
  auto result = SmoothMesh(in, loaded->geometry, options);
  ASSERT_TRUE(result.ok()) << result.status();
  const ShellMesh& out = result->mesh;

  ASSERT_TRUE(result->after.inverted.has_value());
  EXPECT_EQ(*result->after.inverted, 0);
  const int before = Failing(result->before, quality::Metric::kDistortion);
  const int after = Failing(result->after, quality::Metric::kDistortion);
  std::printf("[ %s ] %d elements, %d faces; distortion failing %d -> %d\n", shape.c_str(),
              in.NumElements(), static_cast<int>(loaded->geometry->brep.faces.size()), before,
              after);
  EXPECT_GT(before, 0) << "the mesh gives the smoother nothing to do";
  EXPECT_LE(2 * after, before);

  EXPECT_TRUE(testing::NodesOnTheirEntities(in, out, loaded->geometry, result->max_lift_deviation));
}

INSTANTIATE_TEST_SUITE_P(Shapes, PeriodicFace,
                         ::testing::Values("torus", "torus_half", "torus_hole", "cylinder_split",
                                           "cylinder_end", "cylinder_touch",
                                           "cylinder_touch2"));

}  // namespace
}  // namespace shellsmooth
