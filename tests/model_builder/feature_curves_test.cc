// ClassifyFeatureCurves (core/brep/feature_curves.h): two unit squares sharing curve 2, the
// second folded about it by a known angle, measure that angle as the curve's dihedral; the
// shared curve is a non-feature curve below the feature angle and a feature at or above it,
// between faces of different parts, and whatever the second face's orientation; free curves
// are always features; a vertex is a non-feature vertex only when all its curves are. Then the
// bundled casting: tangent fillet edges exist, and the classification grows with the angle.
#include "core/brep/feature_curves.h"

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <numbers>

#include "core/brep/brep_builder.h"
#include "core/io/mesh_files.h"
#include "tests/common/test_data.h"
#include "tests/model_builder/msh_fixtures.h"

namespace shellsmooth {
namespace {

constexpr int kShared = 2;  // the curve tag the two squares share (x = 1)

// TwoSquares with every node of the second square (x > 1) turned about the line x = 1, z = 0
// by `fold_deg` out of the plane.
MshDocument Folded(double fold_deg) {
  MshDocument doc = testing::TwoSquares(4, /*quads=*/false);
  const double a = fold_deg * std::numbers::pi / 180.0;
  for (MshNodeBlock& block : doc.node_blocks) {
    for (Vec3& p : block.xyz) {
      if (p.x() > 1.0 + 1e-12) {
        const double d = p.x() - 1.0;
        p = Vec3(1.0 + d * std::cos(a), p.y(), d * std::sin(a));
      }
    }
  }
  return doc;
}

const CurveFeature& Shared(const Brep& brep, const FeatureClassification& c) {
  return c.curves[static_cast<size_t>(brep.CurveIndex(kShared))];
}

TEST(FeatureCurvesTest, FoldAngleIsTheDihedralAndDecidesTheFeature) {
  for (double fold : {0.0, 10.0, 29.0, 45.0, 90.0}) {
    absl::StatusOr<Brep> brep = BuildBrep(Folded(fold), "folded.msh");
    ASSERT_TRUE(brep.ok()) << brep.status();
    const FeatureClassification c = ClassifyFeatureCurves(*brep, 30.0);
    const CurveFeature& shared = Shared(*brep, c);
    EXPECT_NEAR(shared.max_dihedral_deg, fold, 1e-9) << fold;
    EXPECT_TRUE(shared.same_part);
    EXPECT_EQ(shared.feature, fold >= 30.0) << fold;
    EXPECT_EQ(c.non_feature_curves, fold < 30.0 ? 1 : 0) << fold;
    // The six other curves bound one face each: free edges, features at any angle.
    for (size_t i = 0; i < brep->curves.size(); ++i) {
      if (brep->curves[i].tag == kShared) continue;
      EXPECT_TRUE(c.curves[i].feature) << "curve tag " << brep->curves[i].tag;
      EXPECT_TRUE(std::isnan(c.curves[i].max_dihedral_deg));
    }
    // Vertices 2 and 3 end the shared curve but also free curves: features.
    EXPECT_EQ(c.non_feature_vertices, 0);
    EXPECT_EQ(c.vertex_feature.size(), brep->vertices.size());
  }
}

TEST(FeatureCurvesTest, OppositeOrientationOfOneFaceMeasuresTheSameAngle) {
  MshDocument doc = Folded(20.0);
  for (MshElementBlock& block : doc.element_blocks) {
    if (block.entity_dim != 2 || block.entity_tag != 2) continue;
    for (size_t e = 0; e < block.tags.size(); ++e) {
      std::swap(block.node_tags[e * 3 + 1], block.node_tags[e * 3 + 2]);
    }
  }
  absl::StatusOr<Brep> brep = BuildBrep(doc, "flipped.msh");
  ASSERT_TRUE(brep.ok()) << brep.status();
  const CurveFeature& shared = Shared(*brep, ClassifyFeatureCurves(*brep, 30.0));
  EXPECT_NEAR(shared.max_dihedral_deg, 20.0, 1e-9);
  EXPECT_FALSE(shared.feature);
}

TEST(FeatureCurvesTest, FacesOfDifferentPartsAreSeparatedByAFeature) {
  MshDocument doc = Folded(0.0);
  for (SurfaceEntity& s : doc.entities.surfaces) s.physical_tags = {s.tag == 1 ? 7 : 8};
  absl::StatusOr<Brep> brep = BuildBrep(doc, "parts.msh");
  ASSERT_TRUE(brep.ok()) << brep.status();
  const CurveFeature& shared = Shared(*brep, ClassifyFeatureCurves(*brep, 30.0));
  EXPECT_NEAR(shared.max_dihedral_deg, 0.0, 1e-9);
  EXPECT_FALSE(shared.same_part);
  EXPECT_TRUE(shared.feature);
}

TEST(FeatureCurvesTest, CastingHasTangentEdgesAndMoreNonFeaturesAtLargerAngles) {
  absl::StatusOr<Brep> read =
      ReadGeometryFile(testing::CaseGeometry(testing::CaseDir("casting_ribs_large")));
  ASSERT_TRUE(read.ok()) << read.status();
  const Brep& brep = *read;
  int previous = -1;
  for (double angle : {1.0, 10.0, 20.0, 30.0, 45.0}) {
    const FeatureClassification c = ClassifyFeatureCurves(brep, angle);
    int manifold = 0, below = 0;
    for (size_t i = 0; i < brep.curves.size(); ++i) {
      if (brep.curves[i].kind != CurveKind::kManifold) {
        EXPECT_TRUE(c.curves[i].feature);
        continue;
      }
      ++manifold;
      const double d = c.curves[i].max_dihedral_deg;
      ASSERT_FALSE(std::isnan(d)) << "curve tag " << brep.curves[i].tag;
      EXPECT_GE(d, 0.0);
      EXPECT_LE(d, 180.0);
      below += d < angle ? 1 : 0;
    }
    EXPECT_EQ(c.non_feature_curves, below) << angle;  // one part: no physical tags
    EXPECT_GE(c.non_feature_curves, previous) << angle;
    EXPECT_LT(c.non_feature_curves, manifold) << angle;
    previous = c.non_feature_curves;
    std::cout << "[ casting ] feature angle " << angle << " deg: " << c.non_feature_curves
              << " of " << manifold << " two-face curves and " << c.non_feature_vertices << " of "
              << brep.vertices.size() << " vertices are non-features\n";
  }
  EXPECT_GT(previous, 0);
}

}  // namespace
}  // namespace shellsmooth
