// quality::ComputeQualityFloors, FloorsOf, Meets and ExtremesNoWorse (quality_floors.h).
#include <array>

#include "core/mesh/shell_mesh.h"
#include "core/quality/metrics.h"
#include "core/quality/quality_floors.h"
#include "gtest/gtest.h"

namespace shellsmooth::quality {
namespace {

ExtremeMetrics Of(const std::array<Vec3, 4>& c) {
  return EvaluateExtremes(Corners(c.data(), 4), Vec3(0, 0, 1));
}

TEST(QualityFloors, EvaluateExtremesEqualsTheMetricFunctions) {
  const std::array<Vec3, 4> c = {Vec3(0, 0, 0), Vec3(2, 0.1, 0), Vec3(2.5, 1, 0.1),
                                 Vec3(-0.2, 0.8, 0)};
  const Corners p(c.data(), 4);
  const Vec3 n(0, 0, 1);
  const ExtremeMetrics m = EvaluateExtremes(p, n);
  EXPECT_EQ(m.scaled_jacobian, ScaledJacobian(p));
  EXPECT_EQ(m.distortion, Distortion(p, n));
  EXPECT_EQ(m.min_angle, MinAngle(p, n));
  EXPECT_EQ(m.max_angle, MaxAngle(p, n));
  EXPECT_EQ(m.aspect_ratio, AspectRatio(p));
  EXPECT_EQ(m.inverted, IsInverted(p, n));
}

TEST(QualityFloors, MeshExtremesOverAllElements) {
  ShellMesh mesh;
  mesh.xyz = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(1, 1, 0), Vec3(0, 1, 0), Vec3(3, 0, 0),
              Vec3(3, 0.2, 0)};
  mesh.element_nodes = {{0, 1, 2, 3}, {1, 4, 5, 2}};
  const std::vector<Vec3> normals(2, Vec3(0, 0, 1));
  const QualityFloors f = ComputeQualityFloors(mesh, normals);
  const ExtremeMetrics square = Of({mesh.xyz[0], mesh.xyz[1], mesh.xyz[2], mesh.xyz[3]});
  const ExtremeMetrics skewed = Of({mesh.xyz[1], mesh.xyz[4], mesh.xyz[5], mesh.xyz[2]});
  EXPECT_EQ(f.scaled_jacobian, std::min(square.scaled_jacobian, skewed.scaled_jacobian));
  EXPECT_EQ(f.min_angle, skewed.min_angle);
  EXPECT_EQ(f.max_angle, skewed.max_angle);
  EXPECT_EQ(f.aspect_ratio, skewed.aspect_ratio);
  EXPECT_EQ(f.distortion, skewed.distortion);
  EXPECT_TRUE(ExtremesNoWorse(f, f));
}

TEST(QualityFloors, ElementFloorsRelaxToTheElementAndProtectPointZeroFive) {
  QualityFloors mesh;
  mesh.scaled_jacobian = 0.01;
  mesh.distortion = 0.02;
  mesh.min_angle = 10.0;
  mesh.max_angle = 170.0;
  mesh.aspect_ratio = 8.0;
  ExtremeMetrics good{0.9, 0.9, 80.0, 100.0, 1.5, false};
  ElementFloors f = FloorsOf(mesh, good);
  EXPECT_EQ(f.scaled_jacobian, kProtectedScaledJacobian);  // >= 0.05: kept >= 0.05
  EXPECT_EQ(f.distortion, 0.02);
  EXPECT_EQ(f.min_angle, 10.0);
  EXPECT_EQ(f.max_angle, 170.0);
  EXPECT_EQ(f.aspect_ratio, 8.0);
  EXPECT_TRUE(Meets(f, good));
  ExtremeMetrics worse = good;
  worse.scaled_jacobian = 0.049;
  EXPECT_FALSE(Meets(f, worse));
  worse = good;
  worse.max_angle = 170.5;
  EXPECT_FALSE(Meets(f, worse));
  // An element already worse than the mesh floors may not get worse than it is.
  ExtremeMetrics bad{0.001, 0.005, 2.0, 178.0, 20.0, false};
  f = FloorsOf(mesh, bad);
  EXPECT_EQ(f.scaled_jacobian, 0.001);
  EXPECT_EQ(f.distortion, 0.005);
  EXPECT_EQ(f.min_angle, 2.0);
  EXPECT_EQ(f.max_angle, 178.0);
  EXPECT_EQ(f.aspect_ratio, 20.0);
  EXPECT_TRUE(Meets(f, bad));
  bad.min_angle = 1.999;
  EXPECT_FALSE(Meets(f, bad));
}

TEST(QualityFloors, ExtremesNoWorseTolerance) {
  QualityFloors floors;
  floors.scaled_jacobian = 0.1;
  floors.distortion = 0.1;
  floors.min_angle = 20.0;
  floors.max_angle = 160.0;
  floors.aspect_ratio = 4.0;
  QualityFloors after = floors;
  after.max_angle = 160.0 + 0.5 * kFloorTolerance * 160.0;
  EXPECT_TRUE(ExtremesNoWorse(after, floors));
  after.max_angle = 160.0 + 2.0 * kFloorTolerance * 160.0;
  EXPECT_FALSE(ExtremesNoWorse(after, floors));
  after = floors;
  after.scaled_jacobian = 0.1 - 2.0 * kFloorTolerance;
  EXPECT_FALSE(ExtremesNoWorse(after, floors));
}

}  // namespace
}  // namespace shellsmooth::quality
