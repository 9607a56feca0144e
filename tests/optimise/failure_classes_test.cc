// The diagnostics of tools/failure_classes/failure_classes.h on the bundled sample's input mesh,
// whose four quads failing taper RunLocalSmoothing fixes: ClassifyFailures must claim none of them
// out of reach, and StrongRepair must only ever fix failures, keeping the local stage's invariants.
#include "tools/failure_classes/failure_classes.h"

#include <numeric>
#include <vector>

#include "gtest/gtest.h"
#include "tests/common/test_data.h"
#include "tests/optimise/case_check.h"

namespace shellsmooth {
namespace {

struct Sample {
  testing::LoadedCase loaded;
  std::vector<Vec3> normals;
};

Sample LoadSample() {
  auto loaded = testing::LoadCase(testing::BundledSampleDir());
  EXPECT_TRUE(loaded.ok()) << loaded.status();
  if (!loaded.ok()) return {};
  auto normals = quality::ComputeReferenceNormals(loaded->mesh, loaded->geometry->brep);
  EXPECT_TRUE(normals.ok()) << normals.status();
  if (!normals.ok()) return {};
  return {*std::move(loaded), *std::move(normals)};
}

TEST(FailureClassesTest, NothingClaimedWhereTheSmootherFixesAll) {
  const Sample s = LoadSample();
  ASSERT_FALSE(s.normals.empty());
  const ShellMesh& mesh = s.loaded.mesh;
  auto binding = MeshBinding::Bind(mesh, s.loaded.geometry);
  ASSERT_TRUE(binding.ok()) << binding.status();
  const LocalSmoothOptions options;
  const quality::Thresholds thresholds;
  const int failing0 = CountFailing(mesh, options.target, s.normals);
  ASSERT_GE(failing0, 1) << "the sample's input mesh has quads failing taper";

  const diagnostics::FailureClasses fc = diagnostics::ClassifyFailures(
      mesh, *binding, s.normals, testing::HeldConstraints(mesh, options, thresholds, s.normals));
  EXPECT_EQ(fc.failing, failing0);
  EXPECT_EQ(fc.out_of_reach, 0);
  EXPECT_TRUE(fc.claims.empty());
  // The claim-free verdict agrees with the smoother.
  ShellMesh smoothed = mesh;
  auto stats = RunLocalSmoothing(smoothed, *binding, options, thresholds, {}, nullptr);
  ASSERT_TRUE(stats.ok()) << stats.status();
  EXPECT_EQ(stats->failing_after, 0);
}

TEST(FailureClassesTest, StrongRepairOnlyFixes) {
  const Sample s = LoadSample();
  ASSERT_FALSE(s.normals.empty());
  ShellMesh mesh = s.loaded.mesh;
  const ShellMesh input = mesh;
  const LocalSmoothOptions options;
  const quality::Thresholds thresholds;
  const int failing0 = CountFailing(mesh, options.target, s.normals);
  ASSERT_GE(failing0, 1);

  auto fixed = diagnostics::StrongRepair(mesh, s.loaded.geometry, s.normals, {}, false);
  ASSERT_TRUE(fixed.ok()) << fixed.status();
  const int total = std::accumulate(fixed->begin(), fixed->end(), 0);
  EXPECT_GE(total, 1);
  // Each fix keeps every passing element of the moved nodes' one-rings passing.
  EXPECT_EQ(CountFailing(mesh, options.target, s.normals), failing0 - total);
  auto rebound = MeshBinding::Bind(mesh, s.loaded.geometry);
  ASSERT_TRUE(rebound.ok()) << rebound.status();
  testing::ExpectLocalInvariants(input, mesh, *rebound, options, thresholds, s.normals);
}

}  // namespace
}  // namespace shellsmooth
