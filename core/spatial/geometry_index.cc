#include "core/spatial/geometry_index.h"

#include <cstdint>

#include "absl/status/status.h"
#include "absl/strings/str_format.h"
#include "core/common/status_macros.h"
#include "tbb/blocked_range.h"
#include "tbb/parallel_for.h"

namespace shellsmooth {

absl::StatusOr<GeometryIndex> GeometryIndex::Build(const Brep& brep) {
  const int num_curves = static_cast<int>(brep.curves.size());
  const int num_faces = static_cast<int>(brep.faces.size());
  GeometryIndex index;
  index.curves_.resize(num_curves);
  index.faces_.resize(num_faces);
  std::vector<absl::Status> errors(num_curves + num_faces);
  const int64_t num_points = static_cast<int64_t>(brep.points.size());

  const auto build_curve = [&](int c) {
    const BrepCurve& curve = brep.curves[c];
    if (curve.polyline.empty()) return;  // degenerate curve: no locator
    std::vector<Vec3> pts;
    pts.reserve(curve.polyline.size());
    for (size_t i = 0; i < curve.polyline.size(); ++i) {
      const int32_t p = curve.polyline[i];
      if (p < 0 || p >= num_points) {
        errors[c] = absl::InvalidArgumentError(absl::StrFormat(
            "curve %d: polyline entry %d refers to point %d, outside [0, %d)", curve.tag, i, p,
            num_points));
        return;
      }
      pts.push_back(brep.points[p]);
    }
    absl::StatusOr<CurveLocator> loc = CurveLocator::Create(pts, curve.closed, curve.tag);
    if (!loc.ok()) {
      errors[c] = loc.status();
      return;
    }
    index.curves_[c].emplace(*std::move(loc));
  };
  const auto build_face = [&](int f) {
    const BrepFace& face = brep.faces[f];
    if (face.facets.empty()) return;
    absl::StatusOr<FaceLocator> loc = FaceLocator::Create(brep.points, face.facets, face.tag);
    if (!loc.ok()) {
      errors[num_curves + f] = loc.status();
      return;
    }
    index.faces_[f].emplace(*std::move(loc));
  };

  // Faces first in the item order (they are the expensive items), then curves.
  tbb::parallel_for(tbb::blocked_range<int>(0, num_faces + num_curves),
                    [&](const tbb::blocked_range<int>& range) {
                      for (int i = range.begin(); i != range.end(); ++i) {
                        if (i < num_faces) {
                          build_face(i);
                        } else {
                          build_curve(i - num_faces);
                        }
                      }
                    });
  for (const absl::Status& s : errors) RETURN_IF_ERROR(s);
  return index;
}

}  // namespace shellsmooth
