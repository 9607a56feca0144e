// Layout of a face's outer boundary loop on a convex polygon in uv (docs/algorithms.md §5.1,
// step 1), the fixed boundary of the Tutte / Floater map.
//
// The loop is given as n positions (its points in traversal order) with their cumulative 3D arc
// length, and the positions that are corners (B-rep vertices where the boundary turns sharply):
//   * exactly 4 corners: a rectangle W × H, W = mean 3D length of sides 0 and 2, H = mean of
//     sides 1 and 3 (side j runs from corner j to corner j+1), so a thin 20:1 four-sided face maps
//     to ≈ 20:1 and a pipe cut along its seam to (circumference × length);
//   * 3 or ≥ 5 corners with their turning angles given (`corner_turns`, radians, the signed
//     turn of the boundary within the face at each corner): the convex polygon whose exterior
//     angles are those turns (clamped to ≥ 5°, scaled to sum 2π) and whose side lengths are the
//     3D lengths adjusted least-squares to close it — the face's own shape for a planar convex
//     face, far less distorted than a circle for long many-cornered faces;
//   * otherwise with 3 or ≥ 5 corners (no turns, or that polygon fails: an exterior angle near π
//     or a side shrinking below a fifth): the convex polygon whose corners lie on the circle of
//     circumference L (the loop's 3D length) at angles proportional to their arc length;
//   * 0–2 corners: that circle itself, every position at angle 2π s_k / L.
// Positions between two corners are spaced along their side by arc length. A straight side is
// convex but not strictly: when the caller asks (`bow[j]`), side j is bent outward into a circular
// arc whose sagitta is `sagitta` × chord (rectangle) — limited to a quarter of the side's central
// angle for an inscribed polygon, and to a quarter of the smaller exterior angle at its ends for
// the turning-angle polygon, so the polygon stays convex at its corners — which makes the
// vertices of that side strictly convex (Floater's condition on dividing edges).
// The polygon is counter-clockwise, starts at position 0 (corner 0 at the origin for a
// rectangle); uv in model units.
#pragma once

#include <vector>

#include "core/common/types.h"

namespace shellsmooth {

enum class BoundaryShape { kCircle, kRectangle, kInscribedPolygon };

// The shape used for `num_corners` corners.
BoundaryShape BoundaryShapeFor(int num_corners);

// `arc`: n cumulative arc lengths, arc[0] = 0, non-decreasing, `length` > arc[n-1] the closed
// loop's length. `corners`: strictly increasing positions in [0, n). `bow`: one flag per side
// (corners.size() entries; ignored for a circle). `corner_turns`: nullptr or one turning angle
// per corner. Returns n uv positions.
std::vector<Vec2> LayoutBoundaryPolygon(const std::vector<double>& arc, double length,
                                        const std::vector<int>& corners,
                                        const std::vector<bool>& bow, double sagitta,
                                        const std::vector<double>* corner_turns = nullptr);

// Side (index into the sides j = [corners[j], corners[j+1]]) that contains both positions a and b,
// or -1. A corner belongs to its two sides; with fewer than 3 corners there are no sides (-1).
int CommonSide(int a, int b, int n, const std::vector<int>& corners);

}  // namespace shellsmooth
