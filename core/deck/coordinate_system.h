// Local coordinate systems of analysis decks (Nastran CORD1R/C/S and CORD2R/C/S, Abaqus
// `*NODE, SYSTEM=C|S`): node coordinates written in a system are converted to basic (global)
// coordinates on reading and back on writing.
//
// A system is an origin and three orthonormal axes in basic coordinates. Values are
// rectangular (x, y, z), cylindrical (R, theta, z) or spherical (R, theta, phi), angles in
// degrees (MSC / NX Nastran Quick Reference Guide, CORD2C / CORD2S):
//   cylindrical: x = R cos(theta), y = R sin(theta), z = z
//   spherical:   x = R sin(theta) cos(phi), y = R sin(theta) sin(phi), z = R cos(theta)
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "absl/status/statusor.h"
#include "core/common/types.h"

namespace shellsmooth::deck {

enum class SystemType : uint8_t { kRectangular, kCylindrical, kSpherical };

struct CoordinateSystem {
  SystemType type = SystemType::kRectangular;
  Vec3 origin = Vec3::Zero();
  Eigen::Matrix3d axes = Eigen::Matrix3d::Identity();  // columns: unit x, y, z axes in basic

  // Basic coordinates of the point whose values in this system are `values`.
  Vec3 ToBasic(const Vec3& values) const;
  // Values in this system of the basic point `basic`. Angles are put within 180 degrees of
  // those of `hint` (the values as read), so that a node written at theta = 350 stays near 350
  // rather than jumping to -10. On the axis (R = 0) theta keeps its hint, likewise phi at a pole.
  Vec3 FromBasic(const Vec3& basic, const Vec3& hint) const;
};

// The system of Nastran CORD2x / CORD1x: origin `a`, z axis through `b`, x-z plane through `c`
// (all basic). InvalidArgumentError when the points do not define a system (coincident or
// collinear).
absl::StatusOr<CoordinateSystem> SystemFromPoints(SystemType type, const Vec3& a, const Vec3& b,
                                                  const Vec3& c);

}  // namespace shellsmooth::deck
