#include "core/geometry/move_limit.h"

#include <algorithm>
#include <cmath>
#include <utility>

namespace shellsmooth {
namespace {

// Signed arc step from s0 to s on `curve` (a closed curve: the shorter way round).
double ArcStep(double s0, double s, const CurveLocator& curve) {
  double d = s - s0;
  if (curve.closed()) d = std::remainder(d, curve.Length());
  return d;
}

}  // namespace

MoveLimit MoveLimit::Build(const ShellMesh& mesh, const MeshBinding& binding, double factor) {
  MoveLimit m;
  m.factor_ = factor;
  const int32_t n = mesh.NumNodes();
  // Distinct element edges (a < b), each counted once at both its nodes.
  std::vector<std::pair<int32_t, int32_t>> edges;
  for (int32_t e = 0; e < mesh.NumElements(); ++e) {
    const int k = mesh.NumCorners(e);
    for (int c = 0; c < k; ++c) {
      const int32_t a = mesh.element_nodes[e][c];
      const int32_t b = mesh.element_nodes[e][(c + 1) % k];
      if (a != b) edges.emplace_back(std::min(a, b), std::max(a, b));
    }
  }
  std::sort(edges.begin(), edges.end());
  edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
  std::vector<double> sum(static_cast<size_t>(n), 0.0);
  std::vector<int32_t> count(static_cast<size_t>(n), 0);
  for (const auto& [a, b] : edges) {
    const double len = (mesh.xyz[b] - mesh.xyz[a]).norm();
    sum[a] += len;
    sum[b] += len;
    ++count[a];
    ++count[b];
  }
  m.size_.assign(static_cast<size_t>(n), 0.0);
  m.limit_.assign(static_cast<size_t>(n), 0.0);
  m.start_arc_.assign(static_cast<size_t>(n), 0.0);
  m.start_curve_.assign(static_cast<size_t>(n), -1);
  m.start_xyz_ = mesh.xyz;
  const auto& locs = binding.locations();
  for (int32_t v = 0; v < n; ++v) {
    if (count[v] > 0) m.size_[v] = sum[v] / count[v];
    m.limit_[v] = factor * m.size_[v];
    const NodeLocation& loc = locs[v];
    if (loc.dim != EntityDim::kCurve) continue;
    const CurveLocator* curve = binding.geometry().index.curve(loc.entity);
    if (curve == nullptr) continue;
    m.start_curve_[v] = loc.entity;
    m.start_arc_[v] = curve->ArcLength(loc.segment, loc.tau);
  }
  return m;
}

double MoveLimit::ArcMoved(int32_t v, double s, const CurveLocator& curve) const {
  return std::abs(ArcStep(start_arc_[v], s, curve));
}

double MoveLimit::Moved(int32_t v, const Vec3& x, const NodeLocation& loc,
                        const CurveLocator* curve) const {
  if (curve != nullptr && loc.dim == EntityDim::kCurve && loc.entity == start_curve_[v]) {
    return ArcMoved(v, curve->ArcLength(loc.segment, loc.tau), *curve);
  }
  return (x - start_xyz_[v]).norm();
}

double MoveLimit::MovedAtPoint(int32_t v, const Vec3& x, const NodeLocation& loc,
                               const CurveLocator* start_curve) const {
  if (start_curve != nullptr && start_curve_[v] >= 0) {
    const int32_t hint =
        loc.dim == EntityDim::kCurve && loc.entity == start_curve_[v] ? loc.segment : -1;
    const CurvePoint q = start_curve->ClosestNear(x, hint, std::max(size_[v], 0.0));
    return ArcMoved(v, start_curve->ArcLength(q.segment, q.tau), *start_curve);
  }
  return (x - start_xyz_[v]).norm();
}

double MoveLimit::ClampArc(int32_t v, double s, const CurveLocator& curve) const {
  const double d = ArcStep(start_arc_[v], s, curve);
  if (std::abs(d) <= limit_[v]) return s;
  double out = start_arc_[v] + std::copysign(limit_[v], d);
  const double length = curve.Length();
  if (curve.closed()) return out - length * std::floor(out / length);
  return std::clamp(out, 0.0, length);
}

MoveSummary SummariseMoves(const MoveLimit& limit, const ShellMesh& mesh,
                           const MeshBinding& binding) {
  MoveSummary s;
  s.factor = limit.factor();
  const auto& locs = binding.locations();
  const int32_t n = std::min(limit.NumNodes(), mesh.NumNodes());
  for (int32_t v = 0; v < n; ++v) {
    const int32_t c = limit.start_curve(v);
    const CurveLocator* curve = c >= 0 ? binding.geometry().index.curve(c) : nullptr;
    const double d = limit.MovedAtPoint(v, mesh.xyz[v], locs[v], curve);
    s.max_distance = std::max(s.max_distance, d);
    if (!(limit.limit(v) > 0.0)) continue;
    const double ratio = d / limit.limit(v);
    if (ratio > s.worst_ratio) {
      s.worst_ratio = ratio;
      s.worst_node = v;
    }
    if (ratio >= kAtMoveLimit) ++s.nodes_at_limit;
  }
  return s;
}

}  // namespace shellsmooth
