#include "core/spatial/uv_locator.h"

#include <algorithm>
#include <bit>
#include <cstdint>
#include <cmath>
#include <limits>
#include <utility>

#include "absl/container/flat_hash_map.h"
#include "absl/status/status.h"
#include "absl/strings/str_format.h"
#include "core/spatial/closest_point.h"

namespace shellsmooth {
namespace {

// Bit-exact key of an undirected uv edge: the bit patterns of its ends in lexicographic order
// (+0 and -0 compare equal as doubles; they are normalised so they key alike).
using EdgeKey = std::array<uint64_t, 4>;
EdgeKey MakeEdgeKey(const Vec2& p, const Vec2& q) {
  const auto bits = [](double v) { return std::bit_cast<uint64_t>(v == 0.0 ? 0.0 : v); };
  const bool swap = q.x() < p.x() || (q.x() == p.x() && q.y() < p.y());
  const Vec2& a = swap ? q : p;
  const Vec2& b = swap ? p : q;
  return {bits(a.x()), bits(a.y()), bits(b.x()), bits(b.y())};
}

}  // namespace

absl::StatusOr<UvLocator> UvLocator::Create(std::span<const std::array<Vec2, 3>> triangles,
                                            int face_tag) {
  if (triangles.empty()) {
    return absl::InvalidArgumentError(
        absl::StrFormat("face %d: uv triangulation has no facets", face_tag));
  }
  const int32_t n = static_cast<int32_t>(triangles.size());
  UvLocator loc;
  loc.corners_.assign(triangles.begin(), triangles.end());
  loc.affine_.resize(n);
  loc.neighbours_.assign(n, {-1, -1, -1});
  std::vector<AabbTree<2>::Box> boxes(n);
  AabbTree<2>::Box all;
  absl::flat_hash_map<EdgeKey, std::pair<int32_t, int>> open_edges;
  open_edges.reserve(2 * static_cast<size_t>(n));
  for (int32_t f = 0; f < n; ++f) {
    const auto& c = triangles[f];
    for (int i = 0; i < 3; ++i) {
      if (!c[i].allFinite()) {
        return absl::InvalidArgumentError(absl::StrFormat(
            "face %d: uv of facet %d corner %d is not finite", face_tag, f, i));
      }
      boxes[f].Extend(c[i]);
    }
    all.Extend(boxes[f]);
    const Vec2 e1 = c[1] - c[0], e2 = c[2] - c[0];
    const double det = e1.x() * e2.y() - e1.y() * e2.x();
    Affine& af = loc.affine_[f];
    af.valid = std::abs(det) > 1e-14 * e1.norm() * e2.norm() && std::abs(det) > 0.0;
    if (af.valid) {
      af.i00 = e2.y() / det;
      af.i01 = -e2.x() / det;
      af.i10 = -e1.y() / det;
      af.i11 = e1.x() / det;
    }
    for (int i = 0; i < 3; ++i) {
      const EdgeKey key = MakeEdgeKey(c[(i + 1) % 3], c[(i + 2) % 3]);
      auto [it, inserted] = open_edges.try_emplace(key, f, i);
      if (!inserted && it->second.first >= 0) {
        loc.neighbours_[f][i] = it->second.first;
        loc.neighbours_[it->second.first][it->second.second] = f;
        it->second.first = -1;  // an edge joins two facets at most
      }
    }
  }
  loc.pad_ = 1e-12 * (all.hi - all.lo).norm();
  loc.tree_ = AabbTree<2>(boxes);
  return loc;
}

absl::StatusOr<UvLocator> UvLocator::Create(std::span<const Vec2> uv,
                                            std::span<const std::array<int32_t, 3>> triangles,
                                            int face_tag) {
  std::vector<std::array<Vec2, 3>> corners(triangles.size());
  const int64_t num_uv = static_cast<int64_t>(uv.size());
  for (size_t f = 0; f < triangles.size(); ++f) {
    for (int i = 0; i < 3; ++i) {
      const int32_t p = triangles[f][i];
      if (p < 0 || p >= num_uv) {
        return absl::InvalidArgumentError(
            absl::StrFormat("face %d: uv facet %d corner %d refers to uv point %d, outside [0, %d)",
                            face_tag, f, i, p, num_uv));
      }
      corners[f][i] = uv[p];
    }
  }
  return Create(std::span<const std::array<Vec2, 3>>(corners), face_tag);
}

std::array<double, 3> UvLocator::Barycentric(int32_t facet, const Vec2& uv) const {
  const Affine& af = affine_[facet];
  if (!af.valid) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    return {nan, nan, nan};
  }
  const Vec2 d = uv - corners_[facet][0];
  const double l1 = af.i00 * d.x() + af.i01 * d.y();
  const double l2 = af.i10 * d.x() + af.i11 * d.y();
  return {1.0 - l1 - l2, l1, l2};
}

bool UvLocator::TryInside(int32_t facet, const Vec2& uv, UvPoint* out) const {
  std::array<double, 3> l = Barycentric(facet, uv);
  // NaN (zero-area facet) fails these comparisons.
  if (!(l[0] >= -kInsideTolerance && l[1] >= -kInsideTolerance && l[2] >= -kInsideTolerance)) {
    return false;
  }
  double sum = 0.0;
  for (double& v : l) {
    v = std::clamp(v, 0.0, 1.0);
    sum += v;
  }
  for (double& v : l) v /= sum;
  out->facet = facet;
  out->bary = l;
  out->distance = 0.0;
  out->inside = true;
  return true;
}

UvPoint UvLocator::Locate(const Vec2& uv, int32_t hint_facet) const {
  UvPoint r;
  if (hint_facet >= 0 && hint_facet < NumFacets()) {
    int32_t f = hint_facet;
    for (int step = 0; step < kMaxWalkSteps; ++step) {
      const std::array<double, 3> l = Barycentric(f, uv);
      if (!affine_[f].valid) break;
      const int worst = static_cast<int>(std::min_element(l.begin(), l.end()) - l.begin());
      if (l[worst] >= -kInsideTolerance) {
        TryInside(f, uv, &r);
        return r;
      }
      const int32_t next = neighbours_[f][worst];
      if (next < 0) break;
      f = next;
    }
  }
  if (tree_.VisitContaining(uv, pad_, [&](int32_t f) { return TryInside(f, uv, &r); })) {
    return r;
  }
  // Outside every facet: the closest one.
  const auto distance_sq = [&](int32_t f) {
    const auto& c = corners_[f];
    const std::array<double, 3> l = ClosestOnTriangle<2>(uv, c[0], c[1], c[2]);
    return (uv - (l[0] * c[0] + l[1] * c[1] + l[2] * c[2])).squaredNorm();
  };
  auto [facet, d_sq] = tree_.Closest(uv, distance_sq);
  if (facet < 0) facet = 0;  // non-finite query point
  const auto& c = corners_[facet];
  r.facet = facet;
  r.bary = ClosestOnTriangle<2>(uv, c[0], c[1], c[2]);
  r.distance = (uv - (r.bary[0] * c[0] + r.bary[1] * c[1] + r.bary[2] * c[2])).norm();
  r.inside = false;
  return r;
}

}  // namespace shellsmooth
