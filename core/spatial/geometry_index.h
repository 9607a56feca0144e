// All spatial indexes of one faceted B-rep (DESIGN §3 "spatial indexes"): a CurveLocator per
// curve (segments, closest point, arc length) and a FaceLocator per face (facets in 3D,
// closest point). The uv point-location index (UvLocator) belongs to a face parametrisation
// and is built by its owner.
//
// Build() makes the locators in parallel (oneTBB parallel_for over curves and faces).
// Thread safety: immutable after Build; any number of threads may query it concurrently.
//
// Choice of the index structure (AabbTree, core/spatial/aabb_tree.h), measured with
// tests/spatial/spatial_benchmark.cc on casting_ribs_large (929 faces, 287 682 facets, 2 299
// curves, 36 726 segments, 45 562 nodes), Release, g++ 12, shared 2-core machine (load ≈ 3;
// queries timed in thread CPU time, single thread):
//   build of all indexes (tbb::parallel_for)   AabbTree 43–48 ms wall   Boost rtree 28–30 ms
//   3D closest facet, random points up to one  AabbTree 2.3 µs          Boost 2.6 µs (nearest
//     facet size off the surface                                        box + box query) /
//                                                                       12.7 µs (incremental
//                                                                       nearest iterator)
//   3D closest facet of the mesh face nodes    AabbTree 1.0 µs (0.8 µs with the facet hint)
//                                                                       Boost 1.4 / 18 µs
//   closest point of the mesh curve nodes      0.21 µs (ClosestNear with hint 0.08 µs)
//   uv point location (UvLocator)              0.73 µs, 0.15 µs with a neighbouring hint;
//                                              all 929 UvLocators built in 60 ms (serial)
//   LocateMeshNodes, all 45 562 nodes          50 ms wall (1.1 µs per node)
// Targets (build ≪ 0.5 s on 2 cores, ≤ 5 µs per 3D closest point, ≤ 2 µs per uv location)
// are met by both; queries dominate the smoother's cost (every node, every iteration) while
// the build happens once, so the faster-querying tree was chosen.
#pragma once

#include <optional>
#include <vector>

#include "absl/status/statusor.h"
#include "core/brep/brep.h"
#include "core/spatial/curve_locator.h"
#include "core/spatial/face_locator.h"

namespace shellsmooth {

class GeometryIndex {
 public:
  // Builds the locators of every curve with a polyline and every face with facets.
  // Errors: InvalidArgumentError naming the curve / face tag for out-of-range point indices,
  // non-finite points, a one-point polyline or a closed curve whose ends differ (the first
  // such error in curve, then face order).
  static absl::StatusOr<GeometryIndex> Build(const Brep& brep);

  int NumCurves() const { return static_cast<int>(curves_.size()); }
  int NumFaces() const { return static_cast<int>(faces_.size()); }
  // Locator of brep.curves[index]; nullptr for a degenerate curve (empty polyline) or an
  // index out of range.
  const CurveLocator* curve(int index) const {
    return index >= 0 && index < NumCurves() && curves_[index] ? &*curves_[index] : nullptr;
  }
  // Locator of brep.faces[index]; nullptr for a face without facets or an index out of range.
  const FaceLocator* face(int index) const {
    return index >= 0 && index < NumFaces() && faces_[index] ? &*faces_[index] : nullptr;
  }

 private:
  std::vector<std::optional<CurveLocator>> curves_;
  std::vector<std::optional<FaceLocator>> faces_;
};

}  // namespace shellsmooth
