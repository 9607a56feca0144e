// The move limit of both smoothing stages (SmoothOptions::max_move; docs/algorithms.md "Move
// limit"): no node ends farther than factor × its local element size from where the job started
// it.
//
// Contract. size(v), node v's local element size, is taken once from the job's input mesh: the
// mean length of the distinct shell-element edges at v (model units; 0 for a node in no element,
// which neither stage moves). limit(v) = factor × size(v), model units. The distance of node v
// from its start is
//   * a node classified on a curve at the start and located on that curve now: the arc length
//     along the curve polyline between its start location and its location now (a closed curve:
//     the shorter way round). A node the global stage's Hermite lift moved off the polyline is
//     measured at its closest point on the polyline (MovedAtPoint);
//   * any other node (face nodes): the straight 3D distance between its start position and its
//     position now — the chord, not the distance along the face (which is never shorter).
// Both stages treat the limit as a validity rule of every move (a move that would take a node
// beyond its limit is clamped or refused, never undone at the end): the global stage clamps
// curve nodes along the curve and face nodes back along their uv step (then its repair refuses
// whatever still breaks a rule), the local stage refuses candidates. Since every distance is
// measured from the fixed start, rounding cannot accumulate: the global stage's repair compares
// with the relative tolerance kMoveLimitTolerance (Allows; a clamp along the curve lands on the
// limit up to rounding), every other check exactly.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "core/common/types.h"
#include "core/geometry/mesh_binding.h"
#include "core/mesh/shell_mesh.h"
#include "core/spatial/curve_locator.h"
#include "core/spatial/node_location.h"

namespace shellsmooth {

// Relative slack of MoveLimit::Allows (× the node's limit).
inline constexpr double kMoveLimitTolerance = 1e-9;
// A node counts as at its limit (MoveSummary::nodes_at_limit) from this fraction of it on.
inline constexpr double kAtMoveLimit = 0.99;

class MoveLimit {
 public:
  // The limit of `factor` (> 0) for `mesh` bound by `binding` as they are now (the start).
  static MoveLimit Build(const ShellMesh& mesh, const MeshBinding& binding, double factor);

  double factor() const { return factor_; }
  int32_t NumNodes() const { return static_cast<int32_t>(size_.size()); }
  double size(int32_t v) const { return size_[v]; }    // model units
  double limit(int32_t v) const { return limit_[v]; }  // factor × size, model units
  const Vec3& start(int32_t v) const { return start_xyz_[v]; }
  // The curve node v started on (index into Brep::curves), -1 for a node not on a curve.
  int32_t start_curve(int32_t v) const { return start_curve_[v]; }
  // Arc length of v's start location along start_curve(v) (model units; 0 off curves).
  double start_arc(int32_t v) const { return start_arc_[v]; }

  // Distance of node v from its start when at point x with location `loc` (the contract above;
  // `curve` is the locator of loc's curve, or null when loc is not on a curve).
  double Moved(int32_t v, const Vec3& x, const NodeLocation& loc, const CurveLocator* curve) const;
  // Same, for a node on its start curve at arc length s along it (model units).
  double ArcMoved(int32_t v, double s, const CurveLocator& curve) const;
  // Same, with a curve node measured at the closest point of x on its start curve near `loc`
  // (a lifted node); face nodes as Moved.
  double MovedAtPoint(int32_t v, const Vec3& x, const NodeLocation& loc,
                      const CurveLocator* start_curve) const;
  // Whether a distance d of node v from its start is within its limit.
  bool Allows(int32_t v, double d) const { return d <= limit_[v] * (1.0 + kMoveLimitTolerance); }
  // The arc length closest to s along v's start curve that lies within the limit (s itself when
  // it does): s0 ± limit. Open curves stay in [0, Length()], closed ones wrap into it.
  double ClampArc(int32_t v, double s, const CurveLocator& curve) const;

 private:
  double factor_ = 0.0;
  std::vector<double> size_, limit_, start_arc_;
  std::vector<Vec3> start_xyz_;
  std::vector<int32_t> start_curve_;
};

// The largest moves of an output relative to its limit (the report's max_move).
struct MoveSummary {
  double factor = 0.0;         // MoveLimit::factor
  double worst_ratio = 0.0;    // max over the nodes with a positive limit of distance / limit
  int64_t nodes_at_limit = 0;  // nodes with distance >= kAtMoveLimit × limit (limit > 0)
  int32_t worst_node = -1;     // node index of worst_ratio, -1 when no node moved
  double max_distance = 0.0;   // largest distance of any node from its start, model units
};

// The summary of `mesh` (the output, same nodes as the start) located by `binding` against
// `limit` (distances as MovedAtPoint).
MoveSummary SummariseMoves(const MoveLimit& limit, const ShellMesh& mesh,
                           const MeshBinding& binding);

}  // namespace shellsmooth
