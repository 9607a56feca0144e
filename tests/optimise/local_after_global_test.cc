// Local smoothing after global smoothing (SmoothMesh, stage global, default options), the local
// stage's acceptance: every bundled case but the large one (the same file built with
// SHELLSMOOTH_LARGE_CASE, label slow) reaches >= 90 % fewer taper failures or zero; and the count
// objective with joint moves against single-node moves only.
#include <algorithm>
#include <cstdio>
#include <tuple>
#include <vector>

#include "core/optimise/locked_failures.h"
#include "core/quality/quality_floors.h"
#include "core/quality/reference_normals.h"
#include "core/pipeline/smooth_mesh.h"
#include "gtest/gtest.h"
#include "tests/optimise/case_check.h"
#include "tools/failure_classes/failure_classes.h"

namespace shellsmooth {
namespace {

absl::StatusOr<ShellMesh> GlobalSmoothed(const testing::LoadedCase& loaded,
                                         SmoothScheme scheme = SmoothScheme::kGlobal) {
  SmoothOptions so;
  so.stage = SmoothStage::kGlobal;
  so.global.scheme = scheme;
  auto global = SmoothMesh(loaded.mesh, loaded.geometry, so);
  if (!global.ok()) return global.status();
  return global->mesh;
}

void RunAfterGlobal(const std::string& name, double min_reduction) {
  SHELLSMOOTH_REQUIRE_CASE(dir, name);
  auto loaded = testing::LoadCase(dir);
  ASSERT_TRUE(loaded.ok()) << loaded.status();
  auto start = GlobalSmoothed(*loaded);
  ASSERT_TRUE(start.ok()) << start.status();
  testing::CheckLocalSmoothing(name + " (after global)", *start, loaded->geometry,
                               min_reduction);
}

// The count objective with joint moves against single-node moves only (Σ b² then eq. 17, the
// paper's scheme) on the same start: never more failures, and strictly fewer by at least
// `min_gain` elements; the joint run keeps every invariant of the local stage.
void CompareJointMoves(const std::string& name, bool after_global, int min_gain) {
  SHELLSMOOTH_REQUIRE_CASE(dir, name);
  auto loaded = testing::LoadCase(dir);
  ASSERT_TRUE(loaded.ok()) << loaded.status();
  auto start = after_global ? GlobalSmoothed(*loaded) : absl::StatusOr<ShellMesh>(loaded->mesh);
  ASSERT_TRUE(start.ok()) << start.status();
  auto run = [&](bool joint, ShellMesh& mesh) -> absl::StatusOr<LocalSmoothStats> {
    mesh = *start;
    auto binding = MeshBinding::Bind(mesh, loaded->geometry);
    if (!binding.ok()) return binding.status();
    LocalOptimiserSettings settings;
    settings.count_objective = joint;
    settings.joint_moves = joint;
    auto stats = RunLocalSmoothing(mesh, *binding, LocalSmoothOptions{}, quality::Thresholds{},
                                   {}, nullptr, settings);
    if (stats.ok() && joint) {
      auto normals = quality::ComputeReferenceNormals(*start, loaded->geometry->brep);
      EXPECT_TRUE(normals.ok());
      if (normals.ok()) {
        testing::ExpectLocalInvariants(*start, mesh, *binding, LocalSmoothOptions{},
                                       quality::Thresholds{}, *normals);
      }
    }
    return stats;
  };
  ShellMesh single_mesh, joint_mesh;
  auto single = run(false, single_mesh);
  auto joint = run(true, joint_mesh);
  ASSERT_TRUE(single.ok()) << single.status();
  ASSERT_TRUE(joint.ok()) << joint.status();
  std::printf("%s (%s): single-node moves %d -> %d; count objective + joint moves "
              "%d -> %d (%d joint optimisations, %d accepted)\n",
              name.c_str(), after_global ? "after global" : "input mesh", single->failing_before, single->failing_after,
              joint->failing_before, joint->failing_after, joint->joint_optimisations,
              joint->joint_moves);
  EXPECT_EQ(single->failing_before, joint->failing_before);
  EXPECT_EQ(single->joint_optimisations, 0);
  EXPECT_GT(joint->joint_optimisations, 0);
  EXPECT_GT(joint->joint_moves, 0);
  EXPECT_LE(joint->failing_after + min_gain, single->failing_after);
}

// Runs RunLocalSmoothing with `settings` on a copy of `start`; the local stage's invariants are
// checked on the result.
absl::StatusOr<LocalSmoothStats> RunWith(const testing::LoadedCase& loaded, const ShellMesh& start,
                                         const LocalOptimiserSettings& settings, ShellMesh& mesh) {
  mesh = start;
  auto binding = MeshBinding::Bind(mesh, loaded.geometry);
  if (!binding.ok()) return binding.status();
  auto stats = RunLocalSmoothing(mesh, *binding, LocalSmoothOptions{}, quality::Thresholds{}, {},
                                 nullptr, settings);
  if (stats.ok()) {
    auto normals = quality::ComputeReferenceNormals(start, loaded.geometry->brep);
    EXPECT_TRUE(normals.ok());
    if (normals.ok()) {
      testing::ExpectLocalInvariants(start, mesh, *binding, LocalSmoothOptions{},
                                     quality::Thresholds{}, *normals);
    }
  }
  return stats;
}

// The repair moves ("clear the blocker", LocalOptimiserSettings::repair_moves) against the same
// run without them: never more failures, at least `min_gain` fewer, and some accepted.
void CompareRepairMoves(const std::string& name, bool after_global, int min_gain) {
  SHELLSMOOTH_REQUIRE_CASE(dir, name);
  auto loaded = testing::LoadCase(dir);
  ASSERT_TRUE(loaded.ok()) << loaded.status();
  auto start = after_global ? GlobalSmoothed(*loaded) : absl::StatusOr<ShellMesh>(loaded->mesh);
  ASSERT_TRUE(start.ok()) << start.status();
  LocalOptimiserSettings with, without;
  without.repair_moves = false;
  ShellMesh mesh_with, mesh_without;
  auto a = RunWith(*loaded, *start, with, mesh_with);
  auto b = RunWith(*loaded, *start, without, mesh_without);
  ASSERT_TRUE(a.ok()) << a.status();
  ASSERT_TRUE(b.ok()) << b.status();
  std::printf(
      "%s (%s): without repair moves %d -> %d; with %d -> %d (%d repair optimisations, "
      "%d accepted)\n",
      name.c_str(), after_global ? "after global" : "input mesh", b->failing_before,
      b->failing_after, a->failing_before, a->failing_after, a->repair_optimisations,
      a->repair_moves);
  EXPECT_EQ(a->failing_before, b->failing_before);
  EXPECT_EQ(b->repair_optimisations, 0);
  EXPECT_GT(a->repair_moves, 0);
  EXPECT_LE(a->repair_optimisations, a->joint_optimisations);
  EXPECT_LE(a->failing_after + min_gain, b->failing_after);
}

// Skipping the joint moves around an element whose neighbourhood has not moved since they were
// all refused (LocalOptimiserSettings::skip_unchanged) changes nothing but the work: the same
// node positions, bit for bit, with fewer joint optimisations (`expect_fewer`).
void CompareSkipUnchanged(const std::string& name, bool after_global, bool expect_fewer) {
  SHELLSMOOTH_REQUIRE_CASE(dir, name);
  auto loaded = testing::LoadCase(dir);
  ASSERT_TRUE(loaded.ok()) << loaded.status();
  auto start = after_global ? GlobalSmoothed(*loaded) : absl::StatusOr<ShellMesh>(loaded->mesh);
  ASSERT_TRUE(start.ok()) << start.status();
  LocalOptimiserSettings skip, full;
  full.skip_unchanged = false;
  ShellMesh mesh_skip, mesh_full;
  auto a = RunWith(*loaded, *start, skip, mesh_skip);
  auto b = RunWith(*loaded, *start, full, mesh_full);
  ASSERT_TRUE(a.ok()) << a.status();
  ASSERT_TRUE(b.ok()) << b.status();
  std::printf("%s (%s): joint optimisations %d skipping unchanged, %d without; failing %d, %d\n",
              name.c_str(), after_global ? "after global" : "input mesh", a->joint_optimisations,
              b->joint_optimisations, a->failing_after, b->failing_after);
  EXPECT_EQ(a->failing_after, b->failing_after);
  EXPECT_EQ(a->joint_moves, b->joint_moves);
  ASSERT_EQ(mesh_skip.xyz.size(), mesh_full.xyz.size());
  int differing = 0;
  for (size_t i = 0; i < mesh_skip.xyz.size(); ++i)
    differing += mesh_skip.xyz[i] != mesh_full.xyz[i];
  EXPECT_EQ(differing, 0);
  if (expect_fewer) {
    EXPECT_LT(a->joint_optimisations, b->joint_optimisations);
  } else {
    EXPECT_LE(a->joint_optimisations, b->joint_optimisations);
  }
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
  ASSERT_GT(ran, 0) << "no cases under " << testing::BundledDataDir();
}

// On the input meshes (independent of the global smoother), measured: plate_hole_annuli
// single-node moves 187 -> 11, with the count objective and joint moves 187 -> 0; linkrods_fillets
// 207 -> 7 and 207 -> 2.
TEST(LocalAfterGlobalTest, JointMovesFixMoreOnPlateHoleAnnuli) {
  CompareJointMoves("plate_hole_annuli", false, 5);
}
TEST(LocalAfterGlobalTest, JointMovesFixMoreOnLinkrods) {
  CompareJointMoves("linkrods_fillets", false, 3);
}

// Measured on the input mesh: without repair moves 207 -> 2, with them 207 -> 1 (39 repair
// optimisations, 2 accepted). Skipping unchanged saves nothing on this case (333 joint
// optimisations either way; on casting_ribs_large after global smoothing 7251 instead of 11,329):
// the test checks that it changes nothing.
TEST(LocalAfterGlobalTest, RepairMovesFixMoreOnLinkrods) {
  CompareRepairMoves("linkrods_fillets", false, 1);
}

TEST(LocalAfterGlobalTest, SkippingUnchangedIsExactOnLinkrods) {
  CompareSkipUnchanged("linkrods_fillets", false, false);
}

// One SmoothMesh run with both stages equals a global run followed by a local run on its
// output, node for node: the local stage locates the nodes afresh either way. (Where the
// local stage's shortest-edge floor binds they may differ: one run refers it to the original
// input, the second of two runs to the global output. It does not bind on this case.) The
// extreme floors (quality_floors.h) refer to the original input in one run; the second run is
// given the same (without them, 49 nodes differ: the global output's extremes are better).
TEST(LocalAfterGlobalTest, BothStagesInOneRunEqualTwoRuns) {
  SHELLSMOOTH_REQUIRE_CASE(dir, "linkrods_fillets");
  auto loaded = testing::LoadCase(dir);
  ASSERT_TRUE(loaded.ok()) << loaded.status();
  auto global = GlobalSmoothed(*loaded);
  ASSERT_TRUE(global.ok()) << global.status();
  SmoothOptions local_only;
  local_only.stage = SmoothStage::kLocal;
  auto normals = quality::ComputeReferenceNormals(loaded->mesh, loaded->geometry->brep);
  ASSERT_TRUE(normals.ok()) << normals.status();
  local_only.local.floors = quality::ComputeQualityFloors(loaded->mesh, *normals);
  auto two_runs = SmoothMesh(*global, loaded->geometry, local_only);
  ASSERT_TRUE(two_runs.ok()) << two_runs.status();
  SmoothOptions both;
  both.stage = SmoothStage::kBoth;
  auto one_run = SmoothMesh(loaded->mesh, loaded->geometry, both);
  ASSERT_TRUE(one_run.ok()) << one_run.status();
  ASSERT_EQ(one_run->mesh.NumNodes(), two_runs->mesh.NumNodes());
  int differ = 0;
  for (int32_t i = 0; i < one_run->mesh.NumNodes(); ++i) {
    differ += one_run->mesh.xyz[i] != two_runs->mesh.xyz[i];
  }
  EXPECT_EQ(differ, 0) << "nodes placed differently by one run and by two";
  EXPECT_EQ(one_run->local.failing_elements, two_runs->local.failing_elements);
  // The local stage had work to do (measured: 53 failing after global smoothing).
  EXPECT_GT(two_runs->iterations.front().failing, 0);
}

// Repair settings at their limits (no grid to speak of, no candidates, no own-badness descent,
// budgets of 0, no levels, one node per move, a restart with no grid) are accepted and keep
// every invariant; the failing count never grows.
TEST(LocalAfterGlobalTest, RepairSettingsAtTheirLimitsKeepTheInvariants) {
  SHELLSMOOTH_REQUIRE_CASE(dir, "linkrods_fillets");
  auto loaded = testing::LoadCase(dir);
  ASSERT_TRUE(loaded.ok()) << loaded.status();
  LocalOptimiserSettings settings;
  settings.repair_samples = 0;
  settings.repair_samples_per_axis = 0;
  settings.repair_candidates = 0;
  settings.repair_own_evaluations = 0;
  settings.repair_sweeps = 1;
  settings.repair_block_evaluations = 0;
  settings.repair_polish_evaluations = 0;
  settings.repair_levels = 0;
  settings.repair_max_nodes = 1;
  settings.restart_repair_samples = 0;
  settings.restart_repair_reach = 0.0;
  ShellMesh mesh;
  auto stats = RunWith(*loaded, loaded->mesh, settings, mesh);
  ASSERT_TRUE(stats.ok()) << stats.status();
  EXPECT_GT(stats->repair_optimisations, 0);
  for (size_t i = 1; i < stats->iterations.size(); ++i) {
    EXPECT_LE(stats->iterations[i].failing, stats->iterations[i - 1].failing);
  }
  EXPECT_LE(stats->failing_after, stats->failing_before);
}
#else
// Measured after global smoothing (fan apexes held, curve spacing as a curve node's size):
// 674 -> 97 failing quads (-85.6 %; the paper: 179 -> 47, -74 %) with the count objective,
// joint and repair moves and the restart (before the re-binding rule and the shortest-edge
// floor: 90); 117 without the repair moves, 182 with single-node moves only. Short of the
// 90 % target (<= 67): 71 of the 97 are out of reach of any allowed move sequence (see
// CastingRibsLargeReachable), so at most 89.5 % is possible; the bound asserted is -85 %.
TEST(LocalAfterGlobalTest, CastingRibsLarge) { RunAfterGlobal("casting_ribs_large", 0.85); }

// Measured: single-node moves 182, count objective + joint + repair moves 97.
TEST(LocalAfterGlobalTest, JointMovesFixMoreOnCastingRibs) {
  CompareJointMoves("casting_ribs_large", true, 40);
}

// Measured: without repair moves 117, with them 97.
TEST(LocalAfterGlobalTest, RepairMovesFixMoreOnCastingRibs) {
  CompareRepairMoves("casting_ribs_large", true, 10);
}

// The output of a run with both stages can be smoothed again: every node lies within the
// default location tolerance of its entity, measured on the output's own element sizes. Before
// the local stage kept that (Smoother::KeepsEdges in local_smoother_state.h), 4 nodes of this case
// failed a fresh Bind: lifted off their curve by the global stage, next to an element edge the
// local stage had shortened.
TEST(LocalAfterGlobalTest, BothStagesOutputBindsAgainOnCastingRibs) {
  SHELLSMOOTH_REQUIRE_CASE(dir, "casting_ribs_large");
  auto loaded = testing::LoadCase(dir);
  ASSERT_TRUE(loaded.ok()) << loaded.status();
  SmoothOptions both;
  both.stage = SmoothStage::kBoth;
  auto result = SmoothMesh(loaded->mesh, loaded->geometry, both);
  ASSERT_TRUE(result.ok()) << result.status();
  auto again = MeshBinding::Bind(result->mesh, loaded->geometry);
  EXPECT_TRUE(again.ok()) << again.status();
}

// The schedule's restart (LocalOptimiserSettings::restarts: back to Σ b² once the count
// objective stalls, the repair search widened) fixes at least `min_gain` more than none, after
// the global smoothing `scheme`.
void CompareRestarts(const std::string& name, SmoothScheme scheme, int min_gain) {
  SHELLSMOOTH_REQUIRE_CASE(dir, name);
  auto loaded = testing::LoadCase(dir);
  ASSERT_TRUE(loaded.ok()) << loaded.status();
  auto start = GlobalSmoothed(*loaded, scheme);
  ASSERT_TRUE(start.ok()) << start.status();
  LocalOptimiserSettings with, without;
  without.restarts = 0;
  ShellMesh mesh_with, mesh_without;
  auto a = RunWith(*loaded, *start, with, mesh_with);
  auto b = RunWith(*loaded, *start, without, mesh_without);
  ASSERT_TRUE(a.ok()) << a.status();
  ASSERT_TRUE(b.ok()) << b.status();
  std::printf("%s (after global smoothing): without the restart %d -> %d; with %d -> %d\n",
              name.c_str(), b->failing_before, b->failing_after, a->failing_before,
              a->failing_after);
  EXPECT_LE(a->failing_after + min_gain, b->failing_after);
}

// Measured after the local-scheme global smoothing: without the restart 99, with it 96 (after
// the default global smoothing 98 -> 97, after 6 global iterations 97 -> 98; see
// LocalOptimiserSettings::restarts).
TEST(LocalAfterGlobalTest, RestartFixesMoreOnCastingRibs) {
  CompareRestarts("casting_ribs_large", SmoothScheme::kLocal, 2);
}

TEST(LocalAfterGlobalTest, SkippingUnchangedIsExactOnCastingRibs) {
  CompareSkipUnchanged("casting_ribs_large", true, true);
}

// The 90 % target measured against the failures within reach of an allowed node move
// (tools/failure_classes/failure_classes.h, with the constraints that held on the stage's input):
// measured 674 -> 97, of which 60 out of reach (5 with every node on a B-rep vertex; 36 that no
// searched joint position of their free nodes makes pass, 33 of them with three vertex corners
// and one curve node, searched along its whole curve; 8 only by breaking their own angle
// constraints that held on the input; 3 that can pass only by making a neighbour moved by the
// same nodes alone fail; 8 that can pass only by making fail a neighbour that curve nodes
// alone move, e.g. two quads V V C C sharing a curve node), so 577 of the 614 reachable are
// fixed (94.0 %). With face-node clusters too, 71 are out of reach: no allowed move sequence
// gets below 71 failing on this start (89.5 %), up to the search of that check, so the 90 % of
// the 90 % target cannot be met here. Each claim is also checked against three other searches
// (below): one refuted an earlier version of the classifier, whose face-node samples reached
// only ± 10 × the element's shortest edge. About 6 min.
TEST(LocalAfterGlobalTest, CastingRibsLargeReachable) {
  SHELLSMOOTH_REQUIRE_CASE(dir, "casting_ribs_large");
  auto loaded = testing::LoadCase(dir);
  ASSERT_TRUE(loaded.ok()) << loaded.status();
  auto start = GlobalSmoothed(*loaded);
  ASSERT_TRUE(start.ok()) << start.status();
  ShellMesh mesh = *start;
  auto binding = MeshBinding::Bind(mesh, loaded->geometry);
  ASSERT_TRUE(binding.ok()) << binding.status();
  auto normals = quality::ComputeReferenceNormals(mesh, loaded->geometry->brep);
  ASSERT_TRUE(normals.ok());
  const std::vector<uint32_t> held_at_start =
      testing::HeldConstraints(mesh, LocalSmoothOptions{}, quality::Thresholds{}, *normals);
  auto stats = RunLocalSmoothing(mesh, *binding, LocalSmoothOptions{}, quality::Thresholds{}, {},
                                 nullptr);
  ASSERT_TRUE(stats.ok()) << stats.status();
  const diagnostics::FailureClasses fc =
      diagnostics::ClassifyFailures(mesh, *binding, *normals, held_at_start);
  EXPECT_EQ(fc.failing, stats->failing_after);
  const int reachable = stats->failing_before - fc.out_of_reach;
  const int fixed = stats->failing_before - stats->failing_after;
  std::printf("casting_ribs_large (after global): %d -> %d, out of reach %d, fixed %d of %d "
              "reachable\n",
              stats->failing_before, stats->failing_after, fc.out_of_reach, fixed, reachable);
  for (const auto& [k, v] : fc.classes) std::printf("  %s %d\n", k.c_str(), v);
  EXPECT_GE(fixed, 0.93 * reachable);
  // What the report calls locked (LockedFailures, a separate implementation sampling fewer
  // positions) the classifier finds out of reach too. Measured: 41 locked, all among the 60.
  const std::vector<int32_t> locked =
      LockedFailures(mesh, *binding, LocalSmoothOptions{}.target, *normals,
                     FailingElements(mesh, LocalSmoothOptions{}.target, *normals));
  std::printf("  locked (report) %zu\n", locked.size());
  EXPECT_GE(locked.size(), 30u);
  for (int32_t e : locked) {
    EXPECT_TRUE(
        std::binary_search(fc.out_of_reach_elements.begin(), fc.out_of_reach_elements.end(), e))
        << "element index " << e << " is locked but the classifier finds it reachable";
  }
  // The same with face-node clusters (ClassifyOptions::face_node_clusters), their face nodes'
  // samples covering the whole face too: more claims, each depending more on the sampling
  // (measured: 71 out of reach; 69 at 2 x the samples per node). 674 - 71 = 603 < 90 % of
  // 674: the 90 % criterion on this start is out of reach of any allowed move sequence,
  // up to this search.
  diagnostics::ClassifyOptions with_faces;
  with_faces.face_node_clusters = true;
  with_faces.whole_face_samples = 400;
  const diagnostics::FailureClasses fc_faces =
      diagnostics::ClassifyFailures(mesh, *binding, *normals, held_at_start, with_faces);
  std::printf("  with face-node clusters: out of reach %d (%d clusters)\n", fc_faces.out_of_reach,
              fc_faces.classes.count("cluster_unreachable") != 0
                  ? fc_faces.classes.at("cluster_unreachable")
                  : 0);
  EXPECT_GE(fc_faces.out_of_reach, fc.out_of_reach);
  EXPECT_GT(fc_faces.out_of_reach, stats->failing_before / 10)
      << "fewer claims than the 90 % criterion needs to be out of reach";
  // Each claim says that every allowed state has a failing element in its set. Three other
  // searches try to refute them: a run without the restart from the same start, a second run
  // from this output with a wider repair search, and StrongRepair (a denser search of each
  // failing element's own nodes) from this output. Measured: no claim refuted (the wider run
  // takes 97 to 93, StrongRepair 97 to 96).
  EXPECT_EQ(static_cast<int>(fc.claims.size()), fc.out_of_reach);
  EXPECT_EQ(static_cast<int>(fc_faces.claims.size()), fc_faces.out_of_reach);
  auto expect_claims_hold = [&](const char* label, const ShellMesh& other) {
    const std::vector<int32_t> failing =
        FailingElements(other, LocalSmoothOptions{}.target, *normals);
    for (const auto* claims : {&fc.claims, &fc_faces.claims}) {
      for (const std::vector<int32_t>& claim : *claims) {
        bool one_fails = false;
        for (int32_t f : claim) {
          one_fails = one_fails || std::binary_search(failing.begin(), failing.end(), f);
        }
        EXPECT_TRUE(one_fails) << label << ": every element of the claim on element index "
                               << claim.front() << " (" << claim.size()
                               << " elements) passes, which the claim says cannot be";
      }
    }
  };
  LocalOptimiserSettings no_restart, wider;
  no_restart.restarts = 0;
  wider.repair_reach = 3.0;
  wider.repair_samples = 2000;
  for (const auto& [label, from, settings] :
       {std::tuple{"no restart, from the start", &*start, &no_restart},
        std::tuple{"wider search, from the output", &mesh, &wider}}) {
    ShellMesh other;
    auto s2 = RunWith(*loaded, *from, *settings, other);
    ASSERT_TRUE(s2.ok()) << s2.status();
    std::printf("  %s: %d -> %d\n", label, s2->failing_before, s2->failing_after);
    expect_claims_hold(label, other);
  }
  ShellMesh repaired = mesh;
  auto repairs = diagnostics::StrongRepair(repaired, loaded->geometry, *normals, {}, false);
  ASSERT_TRUE(repairs.ok()) << repairs.status();
  std::printf(
      "  strong repair from the output: %d -> %d\n", stats->failing_after,
      static_cast<int>(FailingElements(repaired, LocalSmoothOptions{}.target, *normals).size()));
  expect_claims_hold("strong repair, from the output", repaired);
}
#endif

}  // namespace
}  // namespace shellsmooth
