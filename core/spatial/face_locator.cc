#include "core/spatial/face_locator.h"

#include <limits>

#include "absl/status/status.h"
#include "absl/strings/str_format.h"
#include "core/spatial/closest_point.h"

namespace shellsmooth {

absl::StatusOr<FaceLocator> FaceLocator::Create(std::span<const Vec3> points,
                                                std::span<const std::array<int32_t, 3>> facets,
                                                int face_tag) {
  if (facets.empty()) {
    return absl::InvalidArgumentError(absl::StrFormat("face %d has no facets", face_tag));
  }
  FaceLocator loc;
  loc.corners_.resize(facets.size());
  std::vector<AabbTree<3>::Box> boxes(facets.size());
  const int64_t num_points = static_cast<int64_t>(points.size());
  for (size_t f = 0; f < facets.size(); ++f) {
    for (int i = 0; i < 3; ++i) {
      const int32_t p = facets[f][i];
      if (p < 0 || p >= num_points) {
        return absl::InvalidArgumentError(
            absl::StrFormat("face %d: facet %d corner %d refers to point %d, outside [0, %d)",
                            face_tag, f, i, p, num_points));
      }
      if (!points[p].allFinite()) {
        return absl::InvalidArgumentError(absl::StrFormat(
            "face %d: facet %d corner %d (point %d) has non-finite coordinates", face_tag, f, i,
            p));
      }
      loc.corners_[f][i] = points[p];
      boxes[f].Extend(points[p]);
    }
  }
  loc.tree_ = AabbTree<3>(boxes);
  return loc;
}

Vec3 FaceLocator::PointAt(int32_t facet, const std::array<double, 3>& bary) const {
  const auto& c = corners_[facet];
  return bary[0] * c[0] + bary[1] * c[1] + bary[2] * c[2];
}

double FaceLocator::FacetDistanceSq(const Vec3& x, int32_t facet) const {
  const auto& c = corners_[facet];
  const std::array<double, 3> l = ClosestOnTriangle<3>(x, c[0], c[1], c[2]);
  return (x - (l[0] * c[0] + l[1] * c[1] + l[2] * c[2])).squaredNorm();
}

FacePoint FaceLocator::Finish(const Vec3& x, int32_t facet) const {
  FacePoint r;
  r.facet = facet;
  const auto& c = corners_[facet];
  r.bary = ClosestOnTriangle<3>(x, c[0], c[1], c[2]);
  r.point = PointAt(facet, r.bary);
  r.distance = (x - r.point).norm();
  return r;
}

FacePoint FaceLocator::Closest(const Vec3& x) const { return Closest(x, -1); }

FacePoint FaceLocator::Closest(const Vec3& x, int32_t hint_facet) const {
  double bound = std::numeric_limits<double>::infinity();
  int32_t best = -1;
  if (hint_facet >= 0 && hint_facet < NumFacets()) {
    best = hint_facet;
    bound = FacetDistanceSq(x, hint_facet);
  }
  const auto [facet, d] =
      tree_.Closest(x, [&](int32_t f) { return FacetDistanceSq(x, f); }, bound, best);
  // facet < 0 only for a non-finite query point: report facet 0.
  return Finish(x, facet < 0 ? 0 : facet);
}

}  // namespace shellsmooth
