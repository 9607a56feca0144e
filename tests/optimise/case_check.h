// Helpers for the local-smoothing tests on real cases: load + bind a case, and check the
// the local stage's invariants after RunLocalSmoothing.
#pragma once

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "core/geometry/mesh_binding.h"
#include "core/geometry/prepared_geometry.h"
#include "core/io/mesh_files.h"
#include "core/mesh/shell_mesh.h"
#include "core/optimise/local_smoother.h"
#include "core/quality/metrics.h"
#include "core/quality/reference_normals.h"
#include "gtest/gtest.h"
#include "tests/common/case_loading.h"
#include "tests/common/test_data.h"
#include "tools/failure_classes/failure_classes.h"

namespace shellsmooth::testing {

using diagnostics::HeldConstraints;

// Checks the invariants of a smoothed mesh against its input: no constraint that held on an
// element fails after, zero inverted elements (reference normals of the input), every face /
// curve node the smoother moved within 1e-6 × diagonal of its entity and at its stored
// location, vertex nodes unmoved.
inline void ExpectLocalInvariants(const ShellMesh& before, const ShellMesh& after,
                                  const MeshBinding& binding, const LocalSmoothOptions& options,
                                  const quality::Thresholds& thresholds,
                                  const std::vector<Vec3>& normals) {
  const std::vector<uint32_t> held_before = HeldConstraints(before, options, thresholds, normals);
  const std::vector<uint32_t> held_after = HeldConstraints(after, options, thresholds, normals);
  int regressed = 0, inverted_before = 0, inverted = 0, newly_inverted = 0;
  auto is_inverted = [&](const ShellMesh& m, int32_t e) {
    const int nc = m.NumCorners(e);
    std::array<Vec3, 4> c;
    for (int k = 0; k < nc; ++k) c[k] = m.xyz[m.element_nodes[e][k]];
    return quality::IsInverted(quality::Corners(c.data(), nc), normals[e]);
  };
  for (int32_t e = 0; e < after.NumElements(); ++e) {
    if ((held_before[e] & ~held_after[e]) != 0) ++regressed;
    const bool was = is_inverted(before, e), is = is_inverted(after, e);
    inverted_before += was;
    inverted += is;
    newly_inverted += is && !was;
  }
  EXPECT_EQ(regressed, 0) << "elements with a constraint that held before and fails after";
  // Zero inverted when the start is valid; a start with inverted elements (the global smoother's
  // output can have one, see the report) must not get worse.
  EXPECT_EQ(newly_inverted, 0);
  EXPECT_LE(inverted, inverted_before);
  if (inverted_before == 0) {
    EXPECT_EQ(inverted, 0);
  }
  if (inverted_before > 0) {
    std::printf("  note: %d element(s) inverted already in the start mesh, %d after\n",
                inverted_before, inverted);
  }
  const PreparedGeometry& g = binding.geometry();
  const double tol = 1e-6 * g.diagonal;
  int off = 0, vertex_moved = 0, inconsistent = 0;
  for (int32_t i = 0; i < after.NumNodes(); ++i) {
    const NodeLocation& loc = binding.locations()[i];
    const Vec3& x = after.xyz[i];
    if (loc.dim == EntityDim::kVertex && x != before.xyz[i]) ++vertex_moved;
    // Nodes the local smoother did not move keep the start mesh's positions (after global
    // smoothing, Hermite-lifted curve nodes lie slightly off their polylines by design).
    if (x == before.xyz[i]) continue;
    if ((binding.PointOf(i) - x).norm() > tol) ++inconsistent;
    if (loc.dim == EntityDim::kFace) {
      if (g.index.face(loc.entity)->Closest(x).distance > tol) ++off;
    } else if (loc.dim == EntityDim::kCurve) {
      if (g.index.curve(loc.entity)->Closest(x).distance > tol) ++off;
    }
  }
  EXPECT_EQ(off, 0) << "nodes off their geometry entity";
  EXPECT_EQ(vertex_moved, 0);
  EXPECT_EQ(inconsistent, 0) << "nodes whose xyz differs from their stored location";
}

// RunLocalSmoothing on `start` (a mesh of case `name` on `geometry`) with the default target
// taper < 0.5 and default constraints: failures reduced by >= min_reduction or to zero, the
// failing count never grows, and the invariants of ExpectLocalInvariants.
inline void CheckLocalSmoothing(const std::string& name, const ShellMesh& start,
                                std::shared_ptr<const PreparedGeometry> geometry,
                                double min_reduction) {
  ShellMesh mesh = start;
  const ShellMesh& input = start;
  auto binding = MeshBinding::Bind(mesh, geometry);
  ASSERT_TRUE(binding.ok()) << binding.status();
  const LocalSmoothOptions options;
  const quality::Thresholds thresholds;
  auto normals = quality::ComputeReferenceNormals(mesh, geometry->brep);
  ASSERT_TRUE(normals.ok());
  auto stats = RunLocalSmoothing(mesh, *binding, options, thresholds, {}, nullptr);
  ASSERT_TRUE(stats.ok()) << stats.status();
  const int ops =
      stats->edge_optimisations + stats->face_optimisations + stats->joint_optimisations;
  const double t_opt = stats->t_edge_optimisation + stats->t_face_optimisation +
                       stats->t_joint_optimisation;
  std::printf("%s: failing %d -> %d, %d face + %d edge + %d joint optimisations, %.3f s "
              "(%.4f ms each), stop %s\n",
              name.c_str(), stats->failing_before, stats->failing_after,
              stats->face_optimisations, stats->edge_optimisations,
              stats->joint_optimisations, t_opt, ops > 0 ? 1e3 * t_opt / ops : 0.0,
              stats->stop_reason.c_str());
  EXPECT_EQ(stats->failing_before, CountFailing(input, options.target, *normals));
  EXPECT_EQ(stats->failing_after, CountFailing(mesh, options.target, *normals));
  EXPECT_LE(stats->failing_after, stats->failing_before);
  // The worst target value agrees with the counts: it passes exactly when nothing fails (NaN
  // when the target applies to no element).
  const double worst_before = WorstTargetValue(input, options.target, *normals);
  const double worst_after = WorstTargetValue(mesh, options.target, *normals);
  EXPECT_EQ(std::isnan(worst_before), std::isnan(worst_after));
  if (!std::isnan(worst_before)) {
    EXPECT_EQ(options.target.Holds(worst_before), stats->failing_before == 0)
        << name << ": worst before " << worst_before;
    EXPECT_EQ(options.target.Holds(worst_after), stats->failing_after == 0)
        << name << ": worst after " << worst_after;
  }
  for (size_t i = 1; i < stats->iterations.size(); ++i) {
    EXPECT_EQ(stats->iterations[i].stage, "local");
    EXPECT_EQ(stats->iterations[i].iteration, static_cast<int>(i));
    EXPECT_LE(stats->iterations[i].failing, stats->iterations[i - 1].failing)
        << "failing count grew in iteration " << i;
  }
  EXPECT_TRUE(stats->failing_after == 0 ||
              stats->failing_after <= (1.0 - min_reduction) * stats->failing_before)
      << name << ": " << stats->failing_before << " -> " << stats->failing_after;
  testing::ExpectLocalInvariants(input, mesh, *binding, options, thresholds, *normals);
}

// One bundled case on its input mesh (see CheckLocalSmoothing); default min_reduction 90 %.
inline void RunLocalCase(const std::string& name, double min_reduction = 0.9) {
  SHELLSMOOTH_REQUIRE_CASE(dir, name);
  auto loaded = LoadCase(dir);
  ASSERT_TRUE(loaded.ok()) << loaded.status();
  CheckLocalSmoothing(name, loaded->mesh, loaded->geometry, min_reduction);
}

}  // namespace shellsmooth::testing
