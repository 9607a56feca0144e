// Local smoothing after global smoothing (SmoothMesh, stage global, default options), as issue
// #5 specifies its acceptance: every shared case but the large one (see
// local_after_global_large_test.cc) reaches >= 90 % fewer taper failures or zero.
#include "core/smooth/smoothing.h"
#include "gtest/gtest.h"
#include "tests/optimise/case_check.h"

namespace shellsmooth {
namespace {

void RunAfterGlobal(const std::string& name, double min_reduction) {
  SHELLSMOOTH_REQUIRE_CASE(dir, name);
  auto loaded = testing::LoadCase(dir);
  ASSERT_TRUE(loaded.ok()) << loaded.status();
  SmoothOptions so;
  so.stage = SmoothStage::kGlobal;
  auto global = SmoothMesh(loaded->mesh, loaded->geometry, so);
  ASSERT_TRUE(global.ok()) << global.status();
  testing::CheckLocalSmoothing(name + " (after global)", global->mesh, loaded->geometry,
                               min_reduction);
}

#ifndef SHELLSMOOTH_LARGE_CASE
TEST(LocalAfterGlobalTest, AllSharedCasesButTheLarge) {
  int ran = 0;
  for (const std::string& name : testing::AllCases()) {
    if (name == "casting_ribs_large") continue;
    SCOPED_TRACE(name);
    RunAfterGlobal(name, 0.9);
    ++ran;
  }
  if (ran == 0) GTEST_SKIP() << "no shared cases found under " << testing::SharedDataDir();
}
#else
// Measured after global smoothing: 678 -> 174 failing quads (-74 %, as the paper's 179 -> 47).
// The remaining ones are pinned by B-rep vertex nodes (see local_smoother_large_test.cc); the
// bound asserted is that measured reach with a margin (-70 %).
TEST(LocalAfterGlobalTest, CastingRibsLarge) { RunAfterGlobal("casting_ribs_large", 0.70); }
#endif

}  // namespace
}  // namespace shellsmooth
