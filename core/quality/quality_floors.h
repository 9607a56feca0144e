// "Extremes never worse" (docs/algorithms.md, deviations from the paper; docs/benchmarks.md
// "Extremes never worse"): the worst values of five metrics over a whole mesh, which no stage may
// make worse, and the per-element floors both stages' validity rules check for every move.
//
// Contract. Floors are computed once, from the job's input mesh (ComputeQualityFloors). A stage
// accepts a node move (global stage: a trial position or the state a repair leaves; local stage:
// a candidate) only when every element the move touches meets its ElementFloors, built by
// FloorsOf from that element's state before the move (global stage: the input, which is the
// state before its first move; local stage: the state before each move). Then by induction, on
// every element e and for the mesh:
//   scaled Jacobian  >= min(floors.scaled_jacobian, SJ_input(e)), and >= kProtectedScaledJacobian
//                       when SJ_input(e) >= kProtectedScaledJacobian;
//   distortion       >= min(floors.distortion, input value);
//   min corner angle >= min(floors.min_angle, input value);
//   max corner angle <= max(floors.max_angle, input value);
//   aspect ratio     <= max(floors.aspect_ratio, input value);
// and since floors.* are the input mesh's extremes, the mesh-wide extremes never get worse.
// The stages compare exactly (>=, <=, no tolerance), so a value never crosses its floor by
// rounding drift over many moves. Reports recompute the metrics with the output's reference
// normals (which can differ from the stages' near features), hence ExtremesNoWorse compares
// with the tolerance kFloorTolerance × max(1, |floor|).
// Units: angles in degrees; the other metrics are dimensionless (metrics.h).
#pragma once

#include <limits>
#include <span>

#include "core/common/types.h"
#include "core/quality/metrics.h"

namespace shellsmooth {
struct ShellMesh;
}  // namespace shellsmooth

namespace shellsmooth::quality {

// An element whose scaled Jacobian is at least this keeps it at least this.
inline constexpr double kProtectedScaledJacobian = 0.05;
// Relative tolerance of ExtremesNoWorse (× max(1, |floor|), in the metric's unit).
inline constexpr double kFloorTolerance = 1e-9;

// The worst value of each watched metric over a mesh (all elements, quads and triangles).
// Defaults: no floor (an empty mesh).
struct QualityFloors {
  double scaled_jacobian = -std::numeric_limits<double>::infinity();  // minimum
  double distortion = -std::numeric_limits<double>::infinity();       // minimum
  double min_angle = -std::numeric_limits<double>::infinity();        // minimum, degrees
  double max_angle = std::numeric_limits<double>::infinity();         // maximum, degrees
  double aspect_ratio = std::numeric_limits<double>::infinity();      // maximum
};

// The extremes of `mesh` with element e's reference normal normals[e] (#E normals; an element
// beyond the span uses DefaultReferenceNormal).
QualityFloors ComputeQualityFloors(const ShellMesh& mesh, std::span<const Vec3> normals);

// What one element must keep: the higher-is-better values at least, the lower-is-better ones at
// most these.
struct ElementFloors {
  double scaled_jacobian = -std::numeric_limits<double>::infinity();
  double distortion = -std::numeric_limits<double>::infinity();
  double min_angle = -std::numeric_limits<double>::infinity();
  double max_angle = std::numeric_limits<double>::infinity();
  double aspect_ratio = std::numeric_limits<double>::infinity();
};

// The floors of an element whose metrics are now `now` (see the contract above): each mesh
// floor relaxed to the element's own value where that is already worse, and the scaled
// Jacobian floor raised to kProtectedScaledJacobian when the element has at least that.
ElementFloors FloorsOf(const QualityFloors& floors, const ExtremeMetrics& now);

// Whether metrics `m` meet `f` (exact comparisons).
inline bool Meets(const ElementFloors& f, const ExtremeMetrics& m) {
  return m.scaled_jacobian >= f.scaled_jacobian && m.distortion >= f.distortion &&
         m.min_angle >= f.min_angle && m.max_angle <= f.max_angle &&
         m.aspect_ratio <= f.aspect_ratio;
}

// Whether the extremes `after` are no worse than `floors`, each within kFloorTolerance ×
// max(1, |floor|).
bool ExtremesNoWorse(const QualityFloors& after, const QualityFloors& floors);

}  // namespace shellsmooth::quality
