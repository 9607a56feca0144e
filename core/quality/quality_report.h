// Quality report of a whole mesh (docs/metrics.md §2, docs/report.md "Quality report"): per
// metric count/min/max/mean/threshold/failing and a histogram; counts of elements and of inverted
// elements.
//
// This is the core's plain struct; proto/convert turns it into shellsmooth.v1.QualityReport,
// whose JSON is the CLI's `quality --json` output.
#pragma once

#include <array>
#include <optional>
#include <span>
#include <vector>

#include "absl/status/statusor.h"
#include "core/quality/metrics.h"

namespace shellsmooth {
struct ShellMesh;
struct Brep;
}  // namespace shellsmooth

namespace shellsmooth::quality {

// Threshold per metric; an element fails when worse than it (strictly: below it for kHigherIsBetter
// metrics, above it for kLowerIsBetter ones; see MetricDirection). The defaults (docs/metrics.md
// §2): distortion 0.3, taper 0.5, skew 30, warp 0.05, min_angle 30 (quads) / 20 (triangles),
// max_angle 150 (quads) / 120 (triangles), aspect_ratio 5, scaled_jacobian 0.3, min_edge_length 0
// (no limit). Setting min_angle (max_angle) with Set() overrides it for both element kinds.
struct Thresholds {
  std::array<double, kNumMetrics> value = DefaultValues();  // quad values for the angles
  // Triangle-specific angle limits (used while the angle threshold was not set explicitly).
  double min_angle_triangles = 20.0;
  double max_angle_triangles = 120.0;
  bool min_angle_overridden = false;
  bool max_angle_overridden = false;

  static std::array<double, kNumMetrics> DefaultValues();
  // Sets one threshold; marks that angle overridden when m is min/max angle.
  void Set(Metric m, double v);
  // The threshold shown in reports (for the angles: the quad value unless overridden).
  double Get(Metric m) const { return value[static_cast<int>(m)]; }
  // The threshold in force for an element with `corners` corners (3 or 4).
  double For(Metric m, int corners) const;
  bool Fails(Metric m, double v, int corners) const;
};

struct Histogram {
  double lo = 0.0, hi = 0.0;  // range of the bins: the metric's min..max
  // Equal-width bins; bin i holds lo + i·w <= v < lo + (i+1)·w, w = (hi−lo)/#bins, the last
  // bin also holds v == hi. When lo == hi every value is in bin 0.
  std::vector<int> counts;
};

struct MetricSummary {
  Metric metric = Metric::kDistortion;
  int count = 0;  // elements the metric applies to
  double min = 0.0, max = 0.0, mean = 0.0;  // 0 when count == 0
  double threshold = 0.0;                   // Thresholds::Get(metric)
  int failing = 0;                          // elements failing their threshold in force
  Histogram histogram;
};

struct QualityReport {
  int elements = 0, quads = 0, triangles = 0;
  std::optional<int> inverted;  // only with a geometry
  std::vector<MetricSummary> metrics;  // in kAllMetrics order
};

// Per-element metrics and report for a mesh. With `geometry` (may be null) the reference
// normals come from the geometry's facets (ComputeReferenceNormals, reference_normals.h) and
// `inverted` is filled; without it n_ref = DefaultReferenceNormal. `histogram_bins` >= 1
// (values below 1 are treated as 1). Runs in parallel with oneTBB when available.
// Errors (InvalidArgument): inconsistent element arrays, node indices out of range or
// non-finite corner coordinates (CheckMeshElements, mesh_check.h); with a geometry, an element
// whose face tag is not a face of the geometry (names element and face) or a broken face.
struct MeshQuality {
  std::vector<ElementMetrics> elements;  // #E
  QualityReport report;
};
absl::StatusOr<MeshQuality> EvaluateMesh(const ShellMesh& mesh, const Brep* geometry,
                                         const Thresholds& thresholds, int histogram_bins = 10);

// As EvaluateMesh with a geometry, with its reference normals already computed
// (`reference_normals`: #E unit vectors, ComputeReferenceNormals of this mesh and geometry), so a
// caller that needs the normals anyway does not compute them twice. Errors as EvaluateMesh, and
// InvalidArgument when the count of normals is not #E.
absl::StatusOr<MeshQuality> EvaluateMeshWithNormals(const ShellMesh& mesh,
                                                    std::span<const Vec3> reference_normals,
                                                    const Thresholds& thresholds,
                                                    int histogram_bins = 10);

// The report of already evaluated elements (`is_quad` per element, same length; missing
// entries count as triangles). Used by EvaluateMesh; `with_inverted` fills
// QualityReport::inverted.
QualityReport SummariseElements(const std::vector<ElementMetrics>& elements,
                                const std::vector<bool>& is_quad, const Thresholds& thresholds,
                                int histogram_bins, bool with_inverted);

}  // namespace shellsmooth::quality
