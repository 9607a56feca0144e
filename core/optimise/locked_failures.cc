#include "core/optimise/locked_failures.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>

#include "core/optimise/local_smoother.h"
#include "core/quality/metrics.h"
#include "core/spatial/curve_locator.h"

namespace shellsmooth {
namespace {

struct CurveCorner {
  int corner = 0;            // corner index in the element
  int32_t curve = -1;        // curve index
  bool open = true;          // the curve is open (order matters)
  double s0 = 0.0;           // arc position now
  std::vector<Vec3> points;  // sampled positions along the whole curve
  std::vector<double> arc;   // their arc positions
};

// True when some sampled position of the curve corners makes element e pass, not inverted.
// Each corner carries per_axis samples.
// `holds(p, n)`: corners p (reference normal n) meet the target.
using TargetHolds = std::function<bool(const quality::Corners&, const Vec3&)>;

bool CanPass(const ShellMesh& mesh, const TargetHolds& holds, const Vec3& normal, int32_t e,
             const std::vector<CurveCorner>& corners, int per_axis) {
  const int nc = mesh.NumCorners(e);
  std::array<Vec3, 4> c;
  for (int k = 0; k < nc; ++k) c[k] = mesh.xyz[mesh.element_nodes[e][k]];
  auto passes = [&] {
    const quality::Corners p(c.data(), nc);
    return !quality::IsInverted(p, normal) && holds(p, normal);
  };
  if (corners.empty()) return passes();
  std::vector<size_t> at(corners.size(), 0);
  while (true) {
    bool ordered = true;
    for (size_t i = 0; i < corners.size() && ordered; ++i) {
      c[corners[i].corner] = corners[i].points[at[i]];
      for (size_t j = 0; j < i && ordered; ++j) {
        if (corners[i].open && corners[i].curve == corners[j].curve) {
          ordered = (corners[i].arc[at[i]] - corners[j].arc[at[j]]) *
                        (corners[i].s0 - corners[j].s0) >
                    0.0;
        }
      }
    }
    if (ordered && passes()) return true;
    size_t i = 0;
    while (i < corners.size() && ++at[i] == static_cast<size_t>(per_axis)) at[i++] = 0;
    if (i == corners.size()) return false;
  }
}

std::vector<int32_t> LockedFailuresWith(const ShellMesh& mesh, const MeshBinding& binding,
                                        const TargetHolds& target,
                                        const std::vector<Vec3>& reference_normals,
                                        const std::vector<int32_t>& failing, int max_samples) {
  std::vector<int32_t> locked;
  const GeometryIndex& index = binding.geometry().index;
  for (int32_t e : failing) {
    const int nc = mesh.NumCorners(e);
    std::vector<CurveCorner> corners;
    bool face_node = false;
    for (int k = 0; k < nc && !face_node; ++k) {
      const NodeLocation& l = binding.locations()[mesh.element_nodes[e][k]];
      if (l.dim == EntityDim::kFace) face_node = true;
      if (l.dim != EntityDim::kCurve) continue;
      const CurveLocator* curve = index.curve(l.entity);
      CurveCorner cc;
      cc.corner = k;
      cc.curve = l.entity;
      cc.open = !curve->closed();
      cc.s0 = curve->ArcLength(l.segment, l.tau);
      corners.push_back(std::move(cc));
    }
    if (face_node || corners.size() > 2 || e >= static_cast<int32_t>(reference_normals.size())) {
      continue;
    }
    const int per_axis =
        corners.empty()
            ? 0
            : std::max(2, static_cast<int>(std::floor(
                              std::pow(static_cast<double>(max_samples),
                                       1.0 / static_cast<double>(corners.size())) +
                              1e-9)));
    for (CurveCorner& cc : corners) {
      const CurveLocator* curve = index.curve(cc.curve);
      for (int i = 0; i < per_axis; ++i) {
        const double s = curve->Length() * (i + 0.5) / per_axis;
        cc.points.push_back(curve->AtArcLength(s).point);
        cc.arc.push_back(s);
      }
    }
    if (!CanPass(mesh, target, reference_normals[e], e, corners, per_axis)) locked.push_back(e);
  }
  return locked;
}

}  // namespace

std::vector<int32_t> LockedFailures(const ShellMesh& mesh, const MeshBinding& binding,
                                    const MetricBound& target,
                                    const std::vector<Vec3>& reference_normals,
                                    const std::vector<int32_t>& failing, int max_samples) {
  return LockedFailuresWith(
      mesh, binding,
      [&](const quality::Corners& p, const Vec3& n) {
        return target.Holds(MetricValue(target.metric, p, n));
      },
      reference_normals, failing, max_samples);
}

std::vector<int32_t> LockedFailures(const ShellMesh& mesh, const MeshBinding& binding,
                                    const quality::CriteriaSet& criteria,
                                    const std::vector<Vec3>& reference_normals,
                                    const std::vector<int32_t>& failing, int max_samples) {
  return LockedFailuresWith(
      mesh, binding,
      [&](const quality::Corners& p, const Vec3& n) {
        const int nc = static_cast<int>(p.size());
        for (const quality::Criterion& c : criteria.criteria) {
          if (c.Applies(nc) && !c.Holds(MetricValue(c.metric, p, n))) return false;
        }
        return true;
      },
      reference_normals, failing, max_samples);
}

}  // namespace shellsmooth
