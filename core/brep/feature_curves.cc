#include "core/brep/feature_curves.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>

#include "absl/container/flat_hash_map.h"

namespace shellsmooth {
namespace {

uint64_t EdgeKey(int32_t a, int32_t b) {
  const auto lo = static_cast<uint32_t>(std::min(a, b));
  const auto hi = static_cast<uint32_t>(std::max(a, b));
  return (static_cast<uint64_t>(lo) << 32) | hi;
}

// The facet beside one segment of a curve, on the side of one of its two faces.
struct Side {
  Vec3 normal = Vec3::Zero();  // unnormalised (p1 - p0) x (p2 - p0)
  bool along = false;          // the facet traverses the segment in the polyline's direction
  bool found = false;
};

// Both sides of one curve segment: side[i] belongs to BrepCurve::faces[i].
struct Segment {
  int32_t curve = -1;
  int32_t from = -1;  // the polyline's point at the segment's start
  std::array<Side, 2> side;
};

std::vector<int> SortedPhysicalTags(const Brep& brep, int face) {
  const int s = brep.topology.SurfaceIndex(brep.faces[static_cast<size_t>(face)].tag);
  if (s < 0) return {};
  std::vector<int> tags = brep.topology.surfaces[static_cast<size_t>(s)].physical_tags;
  std::sort(tags.begin(), tags.end());
  return tags;
}

}  // namespace

FeatureClassification ClassifyFeatureCurves(const Brep& brep, double feature_angle_deg) {
  FeatureClassification out;
  out.feature_angle_deg = feature_angle_deg;
  out.curves.assign(brep.curves.size(), CurveFeature{});

  // The segments of every curve between two faces, by their undirected facet edge.
  std::vector<Segment> segments;
  absl::flat_hash_map<uint64_t, int32_t> segment_of;
  for (size_t c = 0; c < brep.curves.size(); ++c) {
    const BrepCurve& curve = brep.curves[c];
    if (curve.kind != CurveKind::kManifold || curve.faces.size() != 2) continue;
    for (size_t i = 0; i + 1 < curve.polyline.size(); ++i) {
      const int32_t a = curve.polyline[i], b = curve.polyline[i + 1];
      if (segment_of.try_emplace(EdgeKey(a, b), static_cast<int32_t>(segments.size())).second) {
        segments.push_back(Segment{static_cast<int32_t>(c), a, {}});
      }
    }
  }
  // The facet on each side, from one pass over the facets of every face.
  for (size_t f = 0; f < brep.faces.size(); ++f) {
    for (const auto& t : brep.faces[f].facets) {
      for (int e = 0; e < 3; ++e) {
        const int32_t a = t[static_cast<size_t>(e)], b = t[static_cast<size_t>((e + 1) % 3)];
        const auto it = segment_of.find(EdgeKey(a, b));
        if (it == segment_of.end()) continue;
        Segment& seg = segments[static_cast<size_t>(it->second)];
        const BrepCurve& curve = brep.curves[static_cast<size_t>(seg.curve)];
        for (int k = 0; k < 2; ++k) {
          if (curve.faces[static_cast<size_t>(k)] != static_cast<int32_t>(f)) continue;
          Side& side = seg.side[static_cast<size_t>(k)];
          if (side.found) continue;
          const Vec3& p0 = brep.points[static_cast<size_t>(t[0])];
          side.normal = (brep.points[static_cast<size_t>(t[1])] - p0)
                            .cross(brep.points[static_cast<size_t>(t[2])] - p0);
          side.along = a == seg.from;
          side.found = true;
        }
      }
    }
  }
  for (const Segment& seg : segments) {
    CurveFeature& cf = out.curves[static_cast<size_t>(seg.curve)];
    if (std::isnan(cf.max_dihedral_deg)) continue;
    if (!seg.side[0].found || !seg.side[1].found) {
      cf.max_dihedral_deg = std::numeric_limits<double>::quiet_NaN();
      continue;
    }
    Vec3 n0 = seg.side[0].normal, n1 = seg.side[1].normal;
    const double norms = n0.norm() * n1.norm();
    if (!(norms > 0.0)) {
      cf.max_dihedral_deg = std::numeric_limits<double>::quiet_NaN();
      continue;
    }
    // Consistently oriented neighbours traverse the shared edge in opposite directions.
    if (seg.side[0].along == seg.side[1].along) n1 = -n1;
    const double cos_angle = std::clamp(n0.dot(n1) / norms, -1.0, 1.0);
    cf.max_dihedral_deg =
        std::max(cf.max_dihedral_deg, std::acos(cos_angle) * 180.0 / std::numbers::pi);
  }
  for (size_t c = 0; c < brep.curves.size(); ++c) {
    const BrepCurve& curve = brep.curves[c];
    CurveFeature& cf = out.curves[c];
    if (curve.kind != CurveKind::kManifold || curve.faces.size() != 2 || curve.polyline.size() < 2) {
      cf.max_dihedral_deg = std::numeric_limits<double>::quiet_NaN();
      continue;
    }
    cf.same_part = SortedPhysicalTags(brep, curve.faces[0]) == SortedPhysicalTags(brep, curve.faces[1]);
    cf.feature = !(cf.same_part && cf.max_dihedral_deg < feature_angle_deg);  // NaN: feature
    out.non_feature_curves += cf.feature ? 0 : 1;
  }
  // A vertex is a non-feature vertex when it has curves and all of them are non-features.
  std::vector<int> curves_at(brep.vertices.size(), 0), features_at(brep.vertices.size(), 0);
  for (size_t c = 0; c < brep.curves.size(); ++c) {
    const BrepCurve& curve = brep.curves[c];
    for (int v : {curve.start_vertex, curve.end_vertex}) {
      if (v < 0) continue;
      ++curves_at[static_cast<size_t>(v)];
      features_at[static_cast<size_t>(v)] += out.curves[c].feature ? 1 : 0;
    }
  }
  out.vertex_feature.assign(brep.vertices.size(), true);
  for (size_t v = 0; v < brep.vertices.size(); ++v) {
    out.vertex_feature[v] = curves_at[v] == 0 || features_at[v] > 0;
    out.non_feature_vertices += out.vertex_feature[v] ? 0 : 1;
  }
  return out;
}

}  // namespace shellsmooth
