// Local coordinate systems: values to basic and back, for every system type, with the angles kept
// near the values read.
#include "core/deck/coordinate_system.h"

#include <gtest/gtest.h>

#include <random>

namespace shellsmooth::deck {
namespace {

TEST(CoordinateSystem, RoundTripsEveryType) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-10.0, 10.0);
  for (SystemType type :
       {SystemType::kRectangular, SystemType::kCylindrical, SystemType::kSpherical}) {
    absl::StatusOr<CoordinateSystem> system = SystemFromPoints(
        type, Vec3(1, 2, 3), Vec3(1, 2, 3) + Vec3(1, 1, 0), Vec3(1, 2, 3) + Vec3(0, 0, 5));
    ASSERT_TRUE(system.ok()) << system.status();
    EXPECT_LT((system->axes.transpose() * system->axes - Eigen::Matrix3d::Identity()).norm(),
              1e-12);
    for (int i = 0; i < 200; ++i) {
      const Vec3 basic(u(rng), u(rng), u(rng));
      const Vec3 values = system->FromBasic(basic, Vec3(0, 0, 0));
      EXPECT_LT((system->ToBasic(values) - basic).norm(), 1e-12);
      // A hint a few turns away keeps the angle near it.
      if (type != SystemType::kRectangular) {
        const Vec3 hint = values + Vec3(0, 720.0, type == SystemType::kSpherical ? -360.0 : 0.0);
        const Vec3 near = system->FromBasic(basic, hint);
        EXPECT_NEAR(near.y(), type == SystemType::kCylindrical ? hint.y() : values.y(), 1e-9);
        EXPECT_LT((system->ToBasic(near) - basic).norm(), 1e-12);
      }
    }
  }
}

TEST(CoordinateSystem, CylindricalAndSphericalValues) {
  CoordinateSystem cylindrical;
  cylindrical.type = SystemType::kCylindrical;
  EXPECT_LT((cylindrical.ToBasic(Vec3(2, 90, 5)) - Vec3(0, 2, 5)).norm(), 1e-12);
  CoordinateSystem spherical;
  spherical.type = SystemType::kSpherical;
  EXPECT_LT((spherical.ToBasic(Vec3(2, 90, 90)) - Vec3(0, 2, 0)).norm(), 1e-12);
  EXPECT_LT((spherical.ToBasic(Vec3(2, 0, 45)) - Vec3(0, 0, 2)).norm(), 1e-12);
  // On the axis / at the pole the angles keep their hint.
  EXPECT_EQ(cylindrical.FromBasic(Vec3(0, 0, 3), Vec3(0, 37, 0)), Vec3(0, 37, 3));
  EXPECT_EQ(spherical.FromBasic(Vec3(0, 0, 3), Vec3(1, 0, 12)), Vec3(3, 0, 12));
}

TEST(CoordinateSystem, DegeneratePointsAreErrors) {
  EXPECT_FALSE(
      SystemFromPoints(SystemType::kRectangular, Vec3(0, 0, 0), Vec3(0, 0, 0), Vec3(1, 0, 0)).ok());
  EXPECT_FALSE(
      SystemFromPoints(SystemType::kRectangular, Vec3(0, 0, 0), Vec3(0, 0, 1), Vec3(0, 0, 2)).ok());
}

}  // namespace
}  // namespace shellsmooth::deck
