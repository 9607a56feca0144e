#include "core/deck/coordinate_system.h"

#include <cmath>
#include <numbers>

#include "absl/status/status.h"

namespace shellsmooth::deck {
namespace {

constexpr double kDegree = std::numbers::pi / 180.0;

// `angle` (degrees) shifted by whole turns to lie within 180 degrees of `hint`.
double NearAngle(double angle, double hint) {
  if (!std::isfinite(hint)) return angle;
  const double turns = std::round((hint - angle) / 360.0);
  return angle + 360.0 * turns;
}

}  // namespace

Vec3 CoordinateSystem::ToBasic(const Vec3& v) const {
  Vec3 local = v;
  switch (type) {
    case SystemType::kRectangular:
      local = v;
      break;
    case SystemType::kCylindrical:
      local = Vec3(v.x() * std::cos(v.y() * kDegree), v.x() * std::sin(v.y() * kDegree), v.z());
      break;
    case SystemType::kSpherical: {
      const double theta = v.y() * kDegree, phi = v.z() * kDegree;
      local = Vec3(v.x() * std::sin(theta) * std::cos(phi), v.x() * std::sin(theta) * std::sin(phi),
                   v.x() * std::cos(theta));
      break;
    }
  }
  return origin + axes * local;
}

Vec3 CoordinateSystem::FromBasic(const Vec3& basic, const Vec3& hint) const {
  const Vec3 local = axes.transpose() * (basic - origin);
  switch (type) {
    case SystemType::kRectangular:
      return local;
    case SystemType::kCylindrical: {
      const double r = std::hypot(local.x(), local.y());
      const double theta =
          r > 0.0 ? NearAngle(std::atan2(local.y(), local.x()) / kDegree, hint.y()) : hint.y();
      return Vec3(r, theta, local.z());
    }
    case SystemType::kSpherical: {
      const double r = local.norm();
      const double rho = std::hypot(local.x(), local.y());
      const double theta = r > 0.0 ? std::atan2(rho, local.z()) / kDegree : hint.y();
      const double phi =
          rho > 0.0 ? NearAngle(std::atan2(local.y(), local.x()) / kDegree, hint.z()) : hint.z();
      return Vec3(r, theta, phi);
    }
  }
  return local;
}

absl::StatusOr<CoordinateSystem> SystemFromPoints(SystemType type, const Vec3& a, const Vec3& b,
                                                  const Vec3& c) {
  const Vec3 z = b - a;
  const double scale = std::max({a.norm(), b.norm(), c.norm(), 1e-300});
  if (z.norm() <= 1e-12 * scale) {
    return absl::InvalidArgumentError("points A and B coincide");
  }
  const Vec3 ez = z.normalized();
  const Vec3 y = ez.cross(c - a);
  if (y.norm() <= 1e-12 * scale * z.norm()) {
    return absl::InvalidArgumentError("points A, B and C are collinear");
  }
  const Vec3 ey = y.normalized();
  CoordinateSystem system;
  system.type = type;
  system.origin = a;
  system.axes.col(0) = ey.cross(ez);
  system.axes.col(1) = ey;
  system.axes.col(2) = ez;
  return system;
}

}  // namespace shellsmooth::deck
