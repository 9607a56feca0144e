// Feature curves of a faceted B-rep (docs/algorithms.md §8 "Feature angle"): which curves are
// real feature lines of the part and which only split one smooth surface into several faces
// (the tangent edge between a fillet and its wall, the split line of a mapped face).
//
// A curve is a *non-feature* curve for a feature angle θ when it bounds exactly two faces
// (CurveKind::kManifold), both faces belong to the same part (the same set of physical tags;
// faces without physical tags are one part), and along its whole length the dihedral angle
// between the facets on its two sides stays below θ. Every other curve (free edges, seams,
// non-manifold curves, curves between parts, creases) is a feature. A B-rep vertex is a
// non-feature vertex when every curve that starts or ends at it is a non-feature curve.
#pragma once

#include <cstdint>
#include <vector>

#include "core/brep/brep.h"

namespace shellsmooth {

struct CurveFeature {
  // Largest angle between the normals of the two facets beside one segment of the curve,
  // degrees, in [0, 180] (0: the faces continue each other tangentially). NaN when the curve
  // does not bound exactly two faces, or a segment has no facet on one of its sides.
  double max_dihedral_deg = 0.0;
  bool same_part = false;  // the two faces carry the same physical tags
  bool feature = true;     // see the file comment
};

struct FeatureClassification {
  double feature_angle_deg = 0.0;
  std::vector<CurveFeature> curves;   // per Brep::curves
  std::vector<bool> vertex_feature;   // per Brep::vertices
  int non_feature_curves = 0;
  int non_feature_vertices = 0;
};

// Classifies every curve and vertex of `brep` for the feature angle θ (degrees, in (0, 180);
// the caller validates it). Facet normals are taken with each face's own orientation, made
// consistent across the curve (a face that traverses the shared segment the same way as its
// neighbour is flipped), so inconsistently oriented faces still measure their true angle.
// Linear in the number of facets of the faces that curves bound.
FeatureClassification ClassifyFeatureCurves(const Brep& brep, double feature_angle_deg);

}  // namespace shellsmooth
