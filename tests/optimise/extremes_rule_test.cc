// The local stage's extreme floors (core/quality/quality_floors.h) on a mesh built in code:
// 2 × 2 quads on the square [0,2]², the boundary nodes fixed, the centre node free, no
// constraints. Minimising Σ taper² over the centre node's one-ring slides it towards the
// bottom-left, where one quad's corner opens to ~163° and the mesh's minimum scaled Jacobian
// falls from 0.79 to ~0.29 (without the rule, checked below so that the test shows the rule is
// what stops it). With the rule the extremes stay no worse than the input's.
#include <array>
#include <utility>

#include "core/brep/brep_builder.h"
#include "core/geometry/mesh_binding.h"
#include "core/geometry/prepared_geometry.h"
#include "core/mesh/mesh_builder.h"
#include "core/optimise/local_smoother.h"
#include "core/quality/quality_floors.h"
#include "core/quality/reference_normals.h"
#include "gtest/gtest.h"
#include "tests/model_builder/msh_fixtures.h"

namespace shellsmooth {
namespace {

using testing::FourSidedDocument;
using testing::FourSidedGrid;

struct Model {
  std::shared_ptr<const PreparedGeometry> geometry;
  ShellMesh mesh;
};

// Geometry: [0,2]² as a 20 × 20 grid, triangulated. Mesh: 2 × 2 quads whose boundary nodes
// sit at bottom x = 0.3, top x = 1.1, left y = 1.6, right y = 0.3 and the centre at (1, 0.9).
Model Build() {
  Model m;
  auto plane = [](int I, int J) { return Vec3(0.1 * I, 0.1 * J, 0.0); };
  auto brep = BuildBrep(FourSidedDocument(FourSidedGrid(20, 20, plane), false), "geometry");
  EXPECT_TRUE(brep.ok()) << brep.status();
  if (!brep.ok()) return m;
  auto geometry = PrepareGeometry(std::move(*brep));
  EXPECT_TRUE(geometry.ok()) << geometry.status();
  if (!geometry.ok()) return m;
  m.geometry = *geometry;
  const std::array<std::array<std::pair<int, int>, 3>, 3> place = {{
      {{{0, 0}, {0, 16}, {0, 20}}},    // i = 0: (j = 0, 1, 2)
      {{{3, 0}, {10, 9}, {11, 20}}},   // i = 1
      {{{20, 0}, {20, 3}, {20, 20}}},  // i = 2
  }};
  auto mesh = BuildShellMesh(FourSidedDocument(FourSidedGrid(2, 2,
                                                [&](int i, int j) {
                                                  const auto [I, J] = place[i][j];
                                                  return plane(I, J);
                                                }),
                                      true),
                             "mesh");
  EXPECT_TRUE(mesh.ok()) << mesh.status();
  if (mesh.ok()) m.mesh = std::move(*mesh);
  return m;
}

// The local stage (target taper < 0.5, no constraints, every node but the centre fixed) with
// the rule on or off; returns the extremes before and after.
std::pair<quality::QualityFloors, quality::QualityFloors> RunLocal(bool keep_extremes) {
  Model m = Build();
  EXPECT_NE(m.geometry, nullptr);
  if (m.geometry == nullptr) return {};
  const ShellMesh input = m.mesh;
  auto binding = MeshBinding::Bind(m.mesh, m.geometry);
  EXPECT_TRUE(binding.ok()) << binding.status();
  if (!binding.ok()) return {};
  LocalSmoothOptions options;
  options.constraints.clear();
  options.keep_extremes = keep_extremes;
  const int32_t centre = m.mesh.node_index.at(5);
  for (int32_t v = 0; v < m.mesh.NumNodes(); ++v) {
    if (v != centre) options.fixed_nodes.push_back(v);
  }
  auto stats = RunLocalSmoothing(m.mesh, *binding, options, quality::Thresholds{}, {}, nullptr);
  EXPECT_TRUE(stats.ok()) << stats.status();
  EXPECT_GT(stats->failing_before, 0);
  auto normals = quality::ComputeReferenceNormals(input, m.geometry->brep);
  EXPECT_TRUE(normals.ok());
  return {quality::ComputeQualityFloors(input, *normals),
          quality::ComputeQualityFloors(m.mesh, *normals)};
}

TEST(LocalExtremes, WithoutTheRuleTheWorstElementGetsWorse) {
  const auto [before, after] = RunLocal(false);
  EXPECT_GT(before.scaled_jacobian, 0.75);
  EXPECT_LT(after.scaled_jacobian, 0.5 * before.scaled_jacobian);
  EXPECT_GT(after.max_angle, before.max_angle + 10.0);
  EXPECT_FALSE(quality::ExtremesNoWorse(after, before));
}

TEST(LocalExtremes, TheRuleKeepsTheExtremes) {
  const auto [before, after] = RunLocal(true);
  EXPECT_GE(after.scaled_jacobian, before.scaled_jacobian);
  EXPECT_GE(after.distortion, before.distortion);
  EXPECT_GE(after.min_angle, before.min_angle);
  EXPECT_LE(after.max_angle, before.max_angle);
  EXPECT_LE(after.aspect_ratio, before.aspect_ratio);
  EXPECT_TRUE(quality::ExtremesNoWorse(after, before));
}

}  // namespace
}  // namespace shellsmooth
