// Quality criteria sets in the pipeline (LocalSmoothOptions::criteria, SmoothResult::criteria):
// with the NX Nastran preset and stage both on every bundled case, the local stage makes no
// element fail a criterion it met (compared with the global stage's output), nothing is inverted, and the elements failing any criterion fall by ≥ 85 % —
// or every one left is proven locked or has no position (docs/algorithms.md §7.9–7.10); the
// report's counts are those of the meshes.
// Built twice: SHELLSMOOTH_SLOW_CASES runs the large case (ctest label "slow").
#include <cstdio>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "core/optimise/local_smoother.h"
#include "core/pipeline/smooth_mesh.h"
#include "core/quality/criteria.h"
#include "core/quality/reference_normals.h"
#include "gtest/gtest.h"
#include "tests/common/case_loading.h"
#include "tests/common/test_data.h"

namespace shellsmooth {
namespace {


// Per element and criterion: the element meets it (criteria that do not apply count as met).
std::vector<std::vector<bool>> Meets(const ShellMesh& mesh, const std::vector<Vec3>& normals,
                                     const quality::CriteriaSet& set) {
  std::vector<std::vector<bool>> out(mesh.NumElements());
  for (int32_t e = 0; e < mesh.NumElements(); ++e) {
    const int nc = mesh.NumCorners(e);
    std::array<Vec3, 4> c;
    for (int k = 0; k < nc; ++k) c[k] = mesh.xyz[mesh.element_nodes[e][k]];
    const quality::Corners p(c.data(), static_cast<size_t>(nc));
    for (const quality::Criterion& cr : set.criteria) {
      out[e].push_back(!cr.Applies(nc) || cr.Holds(MetricValue(cr.metric, p, normals[e])));
    }
  }
  return out;
}

class CriteriaCase : public ::testing::TestWithParam<std::string> {};

TEST_P(CriteriaCase, NxNastranPreset) {
  const std::string& name = GetParam();
  auto loaded = testing::LoadCase(testing::CaseDir(name));
  ASSERT_TRUE(loaded.ok()) << loaded.status();
  const ShellMesh& in = loaded->mesh;
  auto preset = quality::CriteriaPreset("nx-nastran");
  ASSERT_TRUE(preset.ok());
  const quality::CriteriaSet& set = *preset;
  SmoothOptions options;
  options.stage = SmoothStage::kBoth;
  options.local.criteria = set;
  options.local.constraints.clear();
  std::vector<ProgressEvent> local_events;
  auto result = SmoothMesh(in, loaded->geometry, options, [&](const ProgressEvent& ev) {
    if (ev.stage == "local") local_events.push_back(ev);
  });
  ASSERT_TRUE(result.ok()) << result.status();
  const ShellMesh& out = result->mesh;
  const Brep& brep = loaded->geometry->brep;
  auto normals_in = quality::ComputeReferenceNormals(in, brep);
  auto normals_out = quality::ComputeReferenceNormals(out, brep);
  ASSERT_TRUE(normals_in.ok() && normals_out.ok());

  // No element fails a criterion it met before the local stage (the global stage's output: a
  // global run alone is the same computation); against the job's input, counted for the record
  // (the global stage does not know the criteria).
  SmoothOptions global_only = options;
  global_only.stage = SmoothStage::kGlobal;
  auto global = SmoothMesh(in, loaded->geometry, global_only);
  ASSERT_TRUE(global.ok()) << global.status();
  auto normals_mid = quality::ComputeReferenceNormals(global->mesh, brep);
  ASSERT_TRUE(normals_mid.ok());
  const auto met_in = Meets(in, *normals_in, set);
  const auto met_mid = Meets(global->mesh, *normals_mid, set);
  const auto met_out = Meets(out, *normals_out, set);
  std::vector<int> newly(set.criteria.size(), 0), newly_from_input(set.criteria.size(), 0);
  for (int32_t e = 0; e < in.NumElements(); ++e) {
    for (size_t i = 0; i < set.criteria.size(); ++i) {
      newly[i] += met_mid[e][i] && !met_out[e][i];
      newly_from_input[i] += met_in[e][i] && !met_out[e][i];
    }
  }
  for (size_t i = 0; i < set.criteria.size(); ++i) {
    EXPECT_EQ(newly[i], 0) << name << ": elements the local stage made fail "
                           << quality::CriterionText(set.criteria[i]);
    if (newly_from_input[i] > 0) {
      std::printf("[ %s nx-nastran ] %d element(s) meeting %s on input fail it on output\n",
                  name.c_str(), newly_from_input[i],
                  quality::CriterionText(set.criteria[i]).c_str());
    }
  }

  // Nothing inverted.
  ASSERT_TRUE(result->before.inverted.has_value() && result->after.inverted.has_value());
  EXPECT_EQ(*result->after.inverted, 0) << name;

  // The report's counts are those of the meshes, and the local stage's list.
  ASSERT_TRUE(result->criteria.has_value());
  const quality::CriteriaSummary& before = result->criteria->before;
  const quality::CriteriaSummary& after = result->criteria->after;
  EXPECT_EQ(before.failing_any,
            static_cast<int>(quality::FailingAnyCriterion(in, *normals_in, set).size()));
  EXPECT_EQ(after.failing_any, static_cast<int>(result->local.failing_elements.size()));
  ASSERT_EQ(after.failing.size(), set.criteria.size());
  for (size_t i = 0; i < set.criteria.size(); ++i) {
    int failing = 0;
    for (int32_t e = 0; e < out.NumElements(); ++e) failing += !met_out[e][i];
    EXPECT_EQ(after.failing[i], failing) << quality::CriterionText(set.criteria[i]);
  }
  EXPECT_LE(after.quality_index, before.quality_index) << name;
  // Progress: per-criterion counts each local iteration, `failing` = failing any.
  ASSERT_FALSE(local_events.empty());
  for (const ProgressEvent& ev : local_events) {
    ASSERT_EQ(ev.criteria_failing.size(), set.criteria.size());
    for (int n : ev.criteria_failing) EXPECT_LE(n, ev.failing);
  }
  for (size_t k = 1; k < local_events.size(); ++k) {
    EXPECT_LE(local_events[k].failing, local_events[k - 1].failing);
  }

  // Acceptance: ≥ 85 % fewer failing any criterion, or every one left proven out of reach.
  std::printf("[ %s nx-nastran ] failing any %d -> %d, QI %.4f -> %.4f, locked %zu\n", name.c_str(),
              before.failing_any, after.failing_any, before.quality_index, after.quality_index,
              result->local.locked_elements.size());
  if (after.failing_any * 100 > before.failing_any * 15) {
    const std::set<int64_t> locked(result->local.locked_elements.begin(),
                                   result->local.locked_elements.end());
    std::map<int64_t, FailureCause> cause(result->local.causes.begin(), result->local.causes.end());
    for (int64_t tag : result->local.failing_elements) {
      const bool proven =
          locked.count(tag) > 0 ||
          (cause.count(tag) > 0 && (cause.at(tag) == FailureCause::kNoPosition ||
                                    cause.at(tag) == FailureCause::kCornersOnVertices));
      EXPECT_TRUE(proven) << name << ": element " << tag
                          << " still fails and is neither locked nor without a position";
    }
  }
}

std::vector<std::string> Cases() { return testing::SweepCases(); }

INSTANTIATE_TEST_SUITE_P(Cases, CriteriaCase, ::testing::ValuesIn(Cases()),
                         [](const ::testing::TestParamInfo<std::string>& info) {
                           return info.param;
                         });
GTEST_ALLOW_UNINSTANTIATED_PARAMETERIZED_TEST(CriteriaCase);

// A single criterion set behaves as the target it states: the same failing elements on output
// as `--target` with the same bound and no constraints (the badness differs, the rule does not:
// both leave no new failure and count the same elements).
TEST(CriteriaSets, OneCriterionCountsAsItsTarget) {
  SHELLSMOOTH_REQUIRE_CASE(dir, "smoke_bent_strip");
  auto loaded = testing::LoadCase(dir);
  ASSERT_TRUE(loaded.ok()) << loaded.status();
  quality::Criterion taper;
  taper.metric = quality::Metric::kTaper;
  taper.fail = 0.5;
  SmoothOptions options;
  options.stage = SmoothStage::kLocal;
  options.local.criteria = quality::CriteriaSet{"taper", {taper}};
  auto result = SmoothMesh(loaded->mesh, loaded->geometry, options);
  ASSERT_TRUE(result.ok()) << result.status();
  ASSERT_TRUE(result->criteria.has_value());
  auto normals = quality::ComputeReferenceNormals(result->mesh, loaded->geometry->brep);
  ASSERT_TRUE(normals.ok());
  EXPECT_EQ(result->criteria->after.failing[0],
            CountFailing(result->mesh, options.local.target, *normals));
  EXPECT_EQ(result->criteria->before.failing[0],
            CountFailing(loaded->mesh, options.local.target,
                         *quality::ComputeReferenceNormals(loaded->mesh, loaded->geometry->brep)));
  // An invalid set is refused by the options' validation.
  options.local.criteria->criteria[0].good = 0.9;
  auto refused = SmoothMesh(loaded->mesh, loaded->geometry, options);
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.status().message().find("criteria[0] (taper)"), std::string::npos);
}

}  // namespace
}  // namespace shellsmooth
