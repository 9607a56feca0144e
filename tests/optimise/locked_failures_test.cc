// LockedFailures (core/optimise/locked_failures.h) on linkrods_fillets, whose one-element-wide
// fillet strips have 102 elements without a face node, 18 of them with at most two curve
// corners.
#include "core/optimise/locked_failures.h"

#include <algorithm>
#include <memory>
#include <optional>
#include <utility>
#include <vector>

#include "core/optimise/local_smoother.h"
#include "core/quality/reference_normals.h"
#include "gtest/gtest.h"
#include "tests/common/test_data.h"
#include "tests/optimise/case_check.h"

namespace shellsmooth {
namespace {

// Elements with no face-node corner and at most two curve-node corners.
std::vector<int32_t> CurveOrVertexOnly(const ShellMesh& mesh, const MeshBinding& binding) {
  std::vector<int32_t> out;
  for (int32_t e = 0; e < mesh.NumElements(); ++e) {
    int curve = 0, face = 0;
    for (int k = 0; k < mesh.NumCorners(e); ++k) {
      const EntityDim d = binding.locations()[mesh.element_nodes[e][k]].dim;
      curve += d == EntityDim::kCurve;
      face += d == EntityDim::kFace;
    }
    if (face == 0 && curve <= 2) out.push_back(e);
  }
  return out;
}

// linkrods_fillets on its input mesh, bound, with its reference normals.
class LockedFailuresTest : public ::testing::Test {
 protected:
  void SetUp() override {
    SHELLSMOOTH_REQUIRE_CASE(dir, "linkrods_fillets");
    auto loaded = testing::LoadCase(dir);
    ASSERT_TRUE(loaded.ok()) << loaded.status();
    mesh_ = loaded->mesh;
    geometry_ = loaded->geometry;
    auto binding = MeshBinding::Bind(mesh_, geometry_);
    ASSERT_TRUE(binding.ok()) << binding.status();
    binding_.emplace(std::move(*binding));
    auto normals = quality::ComputeReferenceNormals(mesh_, geometry_->brep);
    ASSERT_TRUE(normals.ok());
    normals_ = std::move(*normals);
  }
  ShellMesh mesh_;
  std::shared_ptr<const PreparedGeometry> geometry_;
  std::optional<MeshBinding> binding_;
  std::vector<Vec3> normals_;
};

TEST_F(LockedFailuresTest, AnUnreachableTargetLocksExactlyTheElementsWithoutAFaceNode) {
  const MetricBound never{quality::Metric::kMinEdgeLength, MetricBound::Comparison::kGreater, 1e9};
  const std::vector<int32_t> failing = FailingElements(mesh_, never, normals_);
  ASSERT_EQ(failing.size(), static_cast<size_t>(mesh_.NumElements()));
  const std::vector<int32_t> expected = CurveOrVertexOnly(mesh_, *binding_);
  // Measured: 18 (of the 102 without a face node, the others have three or four curve corners).
  ASSERT_GE(expected.size(), 10u) << "linkrods_fillets has one-element-wide fillet strips";
  EXPECT_EQ(LockedFailures(mesh_, *binding_, never, normals_, failing), expected);
}

// A target every element meets wherever its nodes are near their current positions: nothing is
// locked, whichever elements are passed in (the function samples, it does not trust `failing`).
TEST_F(LockedFailuresTest, AReachableTargetLocksNothing) {
  // Half the mesh's shortest element edge: every element passes where it is and nearby.
  const MetricBound shortest{quality::Metric::kMinEdgeLength, MetricBound::Comparison::kGreater,
                             0.0};
  const double h_min = WorstTargetValue(mesh_, shortest, normals_);
  ASSERT_GT(h_min, 0.0);
  const MetricBound easy{quality::Metric::kMinEdgeLength, MetricBound::Comparison::kGreater,
                         0.5 * h_min};
  EXPECT_TRUE(FailingElements(mesh_, easy, normals_).empty());
  const std::vector<int32_t> candidates = CurveOrVertexOnly(mesh_, *binding_);
  EXPECT_TRUE(LockedFailures(mesh_, *binding_, easy, normals_, candidates).empty());
}

}  // namespace
}  // namespace shellsmooth
