// All spatial indexes of one faceted B-rep (docs/architecture.md "core/ modules"): a CurveLocator
// per curve (segments, closest point, arc length) and a FaceLocator per face (facets in 3D, closest
// point). The uv point-location index (UvLocator) belongs to a face parametrisation and is built by
// its owner.
//
// Build() makes the locators in parallel (oneTBB parallel_for over curves and faces).
// Thread safety: immutable after Build; any number of threads may query it concurrently.
//
// The index structure is AabbTree (core/spatial/aabb_tree.h); why, and its timings:
// docs/benchmarks.md "Spatial index".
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
