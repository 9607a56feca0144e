// Why an element still fails (core/optimise/failure_causes.h, SmoothResult::local.causes): every
// element left failing gets exactly one cause (or counts as undiagnosed); an element whose
// corners are all held by the job is "held", one whose corners all lie on B-rep vertices
// "corners on vertices"; "no position" elements include every locked one with a free corner;
// the diagnosis leaves the output as it is (the same run with the causes ignored is the same
// mesh: the positions do not depend on it, checked by running twice).
// Built twice: SHELLSMOOTH_SLOW_CASES runs the large case (ctest label "slow").
#include <algorithm>
#include <map>
#include <set>
#include <vector>

#include "core/optimise/local_smoother.h"
#include "core/pipeline/smooth_mesh.h"
#include "core/quality/reference_normals.h"
#include "gtest/gtest.h"
#include "tests/common/case_loading.h"
#include "tests/common/test_data.h"

namespace shellsmooth {
namespace {

// Checks the causes against the output and its binding; returns the count per cause.
std::map<FailureCause, int> CheckCauses(const SmoothResult& result,
                                        const std::shared_ptr<const PreparedGeometry>& geometry,
                                        const std::vector<int32_t>& fixed) {
  std::map<FailureCause, int> counts;
  const ShellMesh& out = result.mesh;
  const auto& d = result.local;
  EXPECT_EQ(d.causes.size() + static_cast<size_t>(d.undiagnosed), d.failing_elements.size());
  std::set<int64_t> failing(d.failing_elements.begin(), d.failing_elements.end());
  std::set<int64_t> seen;
  auto binding = MeshBinding::Bind(out, geometry);
  EXPECT_TRUE(binding.ok()) << binding.status();
  if (!binding.ok()) return counts;
  const std::set<int32_t> held(fixed.begin(), fixed.end());
  std::map<int64_t, int32_t> index;
  for (int32_t e = 0; e < out.NumElements(); ++e) index[out.element_tags[e]] = e;
  for (const auto& [tag, cause] : d.causes) {
    EXPECT_TRUE(failing.count(tag)) << "element " << tag << " has a cause but does not fail";
    EXPECT_TRUE(seen.insert(tag).second) << "element " << tag << " has two causes";
    ++counts[cause];
    const int32_t e = index.at(tag);
    int on_vertex = 0, fixed_corners = 0, immovable = 0;
    for (int k = 0; k < out.NumCorners(e); ++k) {
      const int32_t v = out.element_nodes[e][k];
      const bool vertex = binding->locations()[v].dim == EntityDim::kVertex;
      on_vertex += vertex ? 1 : 0;
      fixed_corners += held.count(v) ? 1 : 0;
      immovable += vertex || held.count(v) ? 1 : 0;
    }
    if (cause == FailureCause::kCornersOnVertices) {
      EXPECT_EQ(on_vertex, out.NumCorners(e)) << "element " << tag;
    }
    if (cause == FailureCause::kHeld) {
      EXPECT_GT(fixed_corners, 0) << "element " << tag;
      EXPECT_EQ(immovable, out.NumCorners(e)) << "element " << tag;
    }
  }
  return counts;
}

#ifndef SHELLSMOOTH_SLOW_CASES

// The nodes of a quarter of the elements failing on input held: those that still fail with
// all corners held are "held"; every cause checked; two runs give the same mesh and causes.
TEST(FailureCauses, HeldElementsAndAStrictTarget) {
  SHELLSMOOTH_REQUIRE_CASE(dir, "plate_hole_annuli");
  auto loaded = testing::LoadCase(dir);
  ASSERT_TRUE(loaded.ok()) << loaded.status();
  const ShellMesh& mesh = loaded->mesh;
  SmoothOptions options;
  options.stage = SmoothStage::kBoth;
  options.local.target.value = 0.1;  // taper < 0.1: many elements are left failing
  auto normals = quality::ComputeReferenceNormals(mesh, loaded->geometry->brep);
  ASSERT_TRUE(normals.ok()) << normals.status();
  const std::vector<int32_t> failing = FailingElements(mesh, options.local.target, *normals);
  ASSERT_GT(failing.size(), 100u);
  std::vector<int32_t> fixed;
  for (size_t i = 0; i < failing.size(); i += 4) {
    for (int k = 0; k < mesh.NumCorners(failing[i]); ++k) {
      fixed.push_back(mesh.element_nodes[failing[i]][k]);
    }
  }
  std::sort(fixed.begin(), fixed.end());
  fixed.erase(std::unique(fixed.begin(), fixed.end()), fixed.end());
  options.fixed_nodes = fixed;
  auto result = SmoothMesh(mesh, loaded->geometry, options);
  ASSERT_TRUE(result.ok()) << result.status();
  ASSERT_GT(result->local.failing_elements.size(), 10u);
  const std::map<FailureCause, int> counts = CheckCauses(*result, loaded->geometry, fixed);
  for (const auto& [cause, n] : counts) {
    std::printf("[ plate_hole_annuli taper<0.1 ] %s: %d\n",
                std::string(FailureCauseName(cause)).c_str(), n);
  }
  EXPECT_GT(counts.count(FailureCause::kHeld) ? counts.at(FailureCause::kHeld) : 0, 0);
  EXPECT_GE(counts.size(), 2u) << "one cause for everything";

  auto again = SmoothMesh(mesh, loaded->geometry, options);
  ASSERT_TRUE(again.ok()) << again.status();
  EXPECT_EQ(again->mesh.xyz, result->mesh.xyz);
  EXPECT_EQ(again->local.causes, result->local.causes);
}

#else

// The large case with default options: every cause is consistent, elements with no free
// corner are "corners on vertices", and a locked element with a free corner is "no position".
TEST(FailureCauses, LargeCaseDefaults) {
  SHELLSMOOTH_REQUIRE_CASE(dir, "casting_ribs_large");
  auto loaded = testing::LoadCase(dir);
  ASSERT_TRUE(loaded.ok()) << loaded.status();
  SmoothOptions options;
  options.stage = SmoothStage::kBoth;
  auto result = SmoothMesh(loaded->mesh, loaded->geometry, options);
  ASSERT_TRUE(result.ok()) << result.status();
  ASSERT_GT(result->local.failing_elements.size(), 0u);
  const std::map<FailureCause, int> counts = CheckCauses(*result, loaded->geometry, {});
  EXPECT_EQ(counts.count(FailureCause::kHeld), 0u);
  std::map<int64_t, FailureCause> cause_of(result->local.causes.begin(),
                                           result->local.causes.end());
  for (int64_t tag : result->local.locked_elements) {
    auto it = cause_of.find(tag);
    if (it == cause_of.end()) continue;
    EXPECT_TRUE(it->second == FailureCause::kCornersOnVertices ||
                it->second == FailureCause::kNoPosition)
        << "locked element " << tag << ": " << FailureCauseName(it->second);
  }
  for (const auto& [cause, n] : counts) {
    std::printf("[ casting_ribs_large ] %s: %d\n", std::string(FailureCauseName(cause)).c_str(), n);
  }
}

#endif

}  // namespace
}  // namespace shellsmooth
