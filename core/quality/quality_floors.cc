#include "core/quality/quality_floors.h"

#include <algorithm>
#include <array>
#include <cmath>

#include "core/mesh/shell_mesh.h"

namespace shellsmooth::quality {

QualityFloors ComputeQualityFloors(const ShellMesh& mesh, std::span<const Vec3> normals) {
  QualityFloors f;
  if (mesh.NumElements() == 0) return f;
  f.scaled_jacobian = f.distortion = f.min_angle = std::numeric_limits<double>::infinity();
  f.max_angle = f.aspect_ratio = -std::numeric_limits<double>::infinity();
  for (int32_t e = 0; e < mesh.NumElements(); ++e) {
    const int nc = mesh.NumCorners(e);
    std::array<Vec3, 4> c;
    for (int k = 0; k < nc; ++k) c[k] = mesh.xyz[mesh.element_nodes[e][k]];
    const Corners p(c.data(), static_cast<size_t>(nc));
    const Vec3 n = static_cast<size_t>(e) < normals.size() ? normals[e] : DefaultReferenceNormal(p);
    const ExtremeMetrics m = EvaluateExtremes(p, n);
    f.scaled_jacobian = std::min(f.scaled_jacobian, m.scaled_jacobian);
    f.distortion = std::min(f.distortion, m.distortion);
    f.min_angle = std::min(f.min_angle, m.min_angle);
    f.max_angle = std::max(f.max_angle, m.max_angle);
    f.aspect_ratio = std::max(f.aspect_ratio, m.aspect_ratio);
  }
  return f;
}

ElementFloors FloorsOf(const QualityFloors& floors, const ExtremeMetrics& now) {
  ElementFloors f;
  f.scaled_jacobian = std::min(floors.scaled_jacobian, now.scaled_jacobian);
  if (now.scaled_jacobian >= kProtectedScaledJacobian) {
    f.scaled_jacobian = std::max(f.scaled_jacobian, kProtectedScaledJacobian);
  }
  f.distortion = std::min(floors.distortion, now.distortion);
  f.min_angle = std::min(floors.min_angle, now.min_angle);
  f.max_angle = std::max(floors.max_angle, now.max_angle);
  f.aspect_ratio = std::max(floors.aspect_ratio, now.aspect_ratio);
  return f;
}

bool ExtremesNoWorse(const QualityFloors& after, const QualityFloors& floors) {
  auto tol = [](double floor) { return kFloorTolerance * std::max(1.0, std::abs(floor)); };
  return after.scaled_jacobian >= floors.scaled_jacobian - tol(floors.scaled_jacobian) &&
         after.distortion >= floors.distortion - tol(floors.distortion) &&
         after.min_angle >= floors.min_angle - tol(floors.min_angle) &&
         after.max_angle <= floors.max_angle + tol(floors.max_angle) &&
         after.aspect_ratio <= floors.aspect_ratio + tol(floors.aspect_ratio);
}

}  // namespace shellsmooth::quality
