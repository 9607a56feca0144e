// SmoothOptions::fixed_nodes through SmoothMesh (stage both): a few hundred face and curve nodes
// of elements that fail the local target on input stay bit-identical, nothing inverts, and the
// same nodes do move when they are not fixed (so the check can fail).
#include <algorithm>
#include <cstdio>
#include <memory>
#include <vector>

#include "core/io/mesh_files.h"
#include "core/optimise/local_smoother.h"
#include "core/pipeline/smooth_mesh.h"
#include "core/quality/reference_normals.h"
#include "gtest/gtest.h"
#include "tests/common/test_data.h"

namespace shellsmooth {
namespace {

struct Loaded {
  ShellMesh mesh;
  std::shared_ptr<const PreparedGeometry> geometry;
};

absl::StatusOr<Loaded> Load(const std::filesystem::path& dir) {
  absl::StatusOr<Brep> brep = ReadGeometryFile(testing::CaseGeometry(dir));
  if (!brep.ok()) return brep.status();
  absl::StatusOr<ShellMesh> mesh = ReadMeshFile(testing::CaseMesh(dir));
  if (!mesh.ok()) return mesh.status();
  auto geometry = PrepareGeometry(*std::move(brep));
  if (!geometry.ok()) return geometry.status();
  return Loaded{*std::move(mesh), *std::move(geometry)};
}

TEST(FixedNodes, StageBothKeepsFixedNodesBitIdentical) {
  SHELLSMOOTH_REQUIRE_CASE(dir, "plate_hole_annuli");
  auto loaded = Load(dir);
  ASSERT_TRUE(loaded.ok()) << loaded.status();
  const ShellMesh& mesh = loaded->mesh;
  SmoothOptions options;
  options.stage = SmoothStage::kBoth;

  // The nodes of every second element failing the local target on input, plus those of the
  // elements sharing a node with them (face nodes and curve nodes next to failing elements).
  auto normals = quality::ComputeReferenceNormals(mesh, loaded->geometry->brep);
  ASSERT_TRUE(normals.ok()) << normals.status();
  const std::vector<int32_t> failing = FailingElements(mesh, options.local.target, *normals);
  ASSERT_GT(failing.size(), 50u);
  std::vector<int32_t> fixed;
  for (size_t i = 0; i < failing.size(); i += 2) {
    const auto& en = mesh.element_nodes[failing[i]];
    for (int k = 0; k < mesh.NumCorners(failing[i]); ++k) fixed.push_back(en[k]);
  }
  std::sort(fixed.begin(), fixed.end());
  fixed.erase(std::unique(fixed.begin(), fixed.end()), fixed.end());
  options.fixed_nodes = fixed;

  SmoothOptions free_options = options;
  free_options.fixed_nodes.clear();
  auto free_run = SmoothMesh(mesh, loaded->geometry, free_options);
  ASSERT_TRUE(free_run.ok()) << free_run.status();
  auto fixed_run = SmoothMesh(mesh, loaded->geometry, options);
  ASSERT_TRUE(fixed_run.ok()) << fixed_run.status();

  auto binding = MeshBinding::Bind(mesh, loaded->geometry);
  ASSERT_TRUE(binding.ok()) << binding.status();
  int on_face = 0, on_curve = 0, moved_when_free = 0, kept = 0;
  for (int32_t v : fixed) {
    const EntityDim dim = binding->locations()[v].dim;
    on_face += dim == EntityDim::kFace;
    on_curve += dim == EntityDim::kCurve;
    moved_when_free += !(free_run->mesh.xyz[v] == mesh.xyz[v]);
    const bool same = fixed_run->mesh.xyz[v].x() == mesh.xyz[v].x() &&
                      fixed_run->mesh.xyz[v].y() == mesh.xyz[v].y() &&
                      fixed_run->mesh.xyz[v].z() == mesh.xyz[v].z();
    kept += same;
    EXPECT_TRUE(same) << "fixed node " << mesh.node_tags[v] << " moved";
  }
  int moved_other = 0;
  for (int32_t v = 0; v < mesh.NumNodes(); ++v) {
    moved_other += !std::binary_search(fixed.begin(), fixed.end(), v) &&
                   !(fixed_run->mesh.xyz[v] == mesh.xyz[v]);
  }
  std::printf("plate_hole_annuli: %zu fixed (%d face, %d curve); %d of them move when free; "
              "%d other nodes moved; failing %d -> %d (free run %d), inverted %d\n",
              fixed.size(), on_face, on_curve, moved_when_free, moved_other,
              static_cast<int>(failing.size()),
              static_cast<int>(fixed_run->local.failing_elements.size()),
              static_cast<int>(free_run->local.failing_elements.size()),
              fixed_run->after.inverted.value_or(-1));
  EXPECT_GE(fixed.size(), 200u);
  EXPECT_GT(on_face, 50);
  EXPECT_GT(on_curve, 10);
  EXPECT_EQ(kept, static_cast<int>(fixed.size()));
  EXPECT_GT(moved_when_free, static_cast<int>(fixed.size()) / 2);
  EXPECT_GT(moved_other, 500);
  ASSERT_TRUE(fixed_run->after.inverted.has_value());
  EXPECT_EQ(*fixed_run->after.inverted, 0);
  EXPECT_EQ(*fixed_run->before.inverted, 0);
}

TEST(FixedNodes, IndexOutOfRangeIsAnError) {
  SHELLSMOOTH_REQUIRE_CASE(dir, "smoke_bent_strip");
  auto loaded = Load(dir);
  ASSERT_TRUE(loaded.ok()) << loaded.status();
  for (SmoothStage stage : {SmoothStage::kGlobal, SmoothStage::kLocal}) {
    SmoothOptions options;
    options.stage = stage;
    options.fixed_nodes = {0, loaded->mesh.NumNodes()};
    auto run = SmoothMesh(loaded->mesh, loaded->geometry, options);
    ASSERT_FALSE(run.ok());
    EXPECT_EQ(run.status().code(), absl::StatusCode::kInvalidArgument);
    EXPECT_NE(run.status().message().find("fixed node index"), std::string::npos)
        << run.status();
  }
}

}  // namespace
}  // namespace shellsmooth
