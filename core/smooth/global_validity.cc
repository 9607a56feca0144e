// The validity predicates of the global stage (core/smooth/global_smoother.h): an element not
// inverted in 3D, and positive in its face's uv where it has a face node; a node within its move
// limit.
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <utility>

#include "core/smooth/global_driver.h"

namespace shellsmooth::global_smoothing {

bool Driver::WithinMoveLimit(int32_t v) const {
  const MoveLimit* limit = options_.move_limit.get();
  if (limit == nullptr) return true;
  const NodeLocation& loc = binding_.locations()[v];
  const CurveLocator* curve =
      loc.dim == EntityDim::kCurve ? geometry_.index.curve(loc.entity) : nullptr;
  return limit->Allows(v, limit->Moved(v, mesh_.xyz[v], loc, curve));
}

CurvePoint Driver::ClampOnCurve(int32_t v, int32_t curve_index, const CurveLocator& curve,
                                const CurvePoint& q) const {
  const MoveLimit* limit = options_.move_limit.get();
  if (limit == nullptr || limit->start_curve(v) != curve_index) return q;
  const double s = curve.ArcLength(q.segment, q.tau);
  const double clamped = limit->ClampArc(v, s, curve);
  return clamped == s ? q : curve.AtArcLength(clamped);
}

// Corners of element e in mesh order from `xyz`, with `node` (if ≥ 0) at `at`.
int GatherCorners(const ShellMesh& mesh, int32_t e, std::span<const Vec3> xyz, int32_t node,
                  const Vec3& at, std::array<Vec3, 4>& out) {
  const int k = mesh.NumCorners(e);
  for (int c = 0; c < k; ++c) {
    const int32_t v = mesh.element_nodes[e][c];
    out[c] = v == node ? at : xyz[v];
  }
  return k;
}

// Not inverted in 3D against its reference normal.
bool Valid3d(const ShellMesh& mesh, int32_t e, std::span<const Vec3> xyz,
             std::span<const Vec3> normals) {
  std::array<Vec3, 4> p;
  const int k = GatherCorners(mesh, e, xyz, -1, Vec3::Zero(), p);
  return !quality::IsInverted(quality::Corners(p.data(), static_cast<size_t>(k)), normals[e]);
}

// Shortest edge of the element with corners p[0..k).
// Positive signed area in the face's uv of every corner triangle (prev, corner, next) of
// element e (a triangle: the element itself) that has at least one free (face) node. A corner
// triangle made only of boundary nodes (on curves / vertices) is skipped: its uv shape is set
// by the boundary polygon, not by the smoother, and is often degenerate — three nodes on a
// curve that is straight in uv (a 180° quad corner) or a boundary-only triangle, whose area is
// 0 up to rounding, so its sign flips when a node is re-located. Only the 3D check (Valid3d)
// is meaningful for those corners.
bool ValidUv(const MeshBinding& binding, const MeshTopo& topo, int32_t e) {
  const auto [f, k] = topo.elem_patch[e];
  if (f < 0) return true;
  const FaceMeshPatch& patch = binding.patches()[f];
  const auto& corners = patch.corners[k];
  std::array<Vec2, 4> uv;
  std::array<uint8_t, 4> fixed{};
  const int nc = corners[3] >= 0 ? 4 : 3;
  for (int c = 0; c < nc; ++c) {
    const PatchNode& pn = patch.nodes[corners[c]];
    uv[c] = binding.UvOnFace(pn.node, f).uv[pn.side];
    fixed[c] = patch.fixed[corners[c]];
  }
  // Corners of three fixed nodes are not tested (IsElementValidInUv).
  return IsElementValidInUv(uv, {0, 1, 2, nc == 4 ? 3 : -1}, fixed);
}

}  // namespace shellsmooth::global_smoothing

namespace shellsmooth {

std::vector<int32_t> InvalidElements(const ShellMesh& mesh, const MeshBinding& binding,
                                     std::span<const Vec3> reference_normals) {
  std::vector<std::pair<int32_t, int32_t>> elem_patch(static_cast<size_t>(mesh.NumElements()),
                                                      {-1, -1});
  const auto& patches = binding.patches();
  for (size_t f = 0; f < patches.size(); ++f) {
    for (size_t k = 0; k < patches[f].elements.size(); ++k) {
      elem_patch[patches[f].elements[k]] = {static_cast<int32_t>(f), static_cast<int32_t>(k)};
    }
  }
  global_smoothing::MeshTopo topo;
  topo.elem_patch = std::move(elem_patch);
  std::vector<int32_t> bad;
  for (int32_t e = 0; e < mesh.NumElements(); ++e) {
    if (!global_smoothing::Valid3d(mesh, e, mesh.xyz, reference_normals) ||
        !global_smoothing::ValidUv(binding, topo, e)) {
      bad.push_back(e);
    }
  }
  return bad;
}

}  // namespace shellsmooth
