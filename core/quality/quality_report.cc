#include "core/quality/quality_report.h"

#include <algorithm>
#include <limits>

#include "absl/strings/str_format.h"
#include "core/brep/brep.h"
#include "core/common/status_macros.h"
#include "core/mesh/shell_mesh.h"
#include "core/quality/mesh_check.h"
#include "core/quality/reference_normals.h"
#include "tbb/blocked_range.h"
#include "tbb/parallel_for.h"

namespace shellsmooth::quality {

std::array<double, kNumMetrics> Thresholds::DefaultValues() {
  std::array<double, kNumMetrics> v{};
  v[static_cast<int>(Metric::kDistortion)] = 0.3;
  v[static_cast<int>(Metric::kTaper)] = 0.5;
  v[static_cast<int>(Metric::kSkew)] = 30.0;
  v[static_cast<int>(Metric::kWarp)] = 0.05;
  v[static_cast<int>(Metric::kMinAngle)] = 30.0;
  v[static_cast<int>(Metric::kMaxAngle)] = 150.0;
  v[static_cast<int>(Metric::kAspectRatio)] = 5.0;
  v[static_cast<int>(Metric::kScaledJacobian)] = 0.3;
  v[static_cast<int>(Metric::kMinEdgeLength)] = 0.0;
  return v;
}

void Thresholds::Set(Metric m, double v) {
  value[static_cast<int>(m)] = v;
  if (m == Metric::kMinAngle) min_angle_overridden = true;
  if (m == Metric::kMaxAngle) max_angle_overridden = true;
}

double Thresholds::For(Metric m, int corners) const {
  if (corners == 3) {
    if (m == Metric::kMinAngle && !min_angle_overridden) return min_angle_triangles;
    if (m == Metric::kMaxAngle && !max_angle_overridden) return max_angle_triangles;
  }
  return Get(m);
}

bool Thresholds::Fails(Metric m, double v, int corners) const {
  const double limit = For(m, corners);
  return MetricDirection(m) == Direction::kHigherIsBetter ? v < limit : v > limit;
}

QualityReport SummariseElements(const std::vector<ElementMetrics>& elements,
                                const std::vector<bool>& is_quad, const Thresholds& thresholds,
                                int histogram_bins, bool with_inverted) {
  const int bins = std::max(1, histogram_bins);
  QualityReport report;
  report.elements = static_cast<int>(elements.size());
  auto quad = [&is_quad](size_t e) { return e < is_quad.size() && is_quad[e]; };
  for (size_t e = 0; e < elements.size(); ++e) {
    if (quad(e)) {
      ++report.quads;
    } else {
      ++report.triangles;
    }
  }
  if (with_inverted) {
    report.inverted = static_cast<int>(std::count_if(
        elements.begin(), elements.end(), [](const ElementMetrics& m) { return m.inverted; }));
  }
  // One pass for count / min / max / sum / failing of every metric, one for the histograms
  // (the per-element records are read twice, not twice per metric).
  std::array<double, kNumMetrics> lo, hi, sum{};
  lo.fill(std::numeric_limits<double>::max());
  hi.fill(std::numeric_limits<double>::lowest());
  report.metrics.resize(kNumMetrics);
  for (Metric m : kAllMetrics) {
    MetricSummary& s = report.metrics[static_cast<int>(m)];
    s.metric = m;
    s.threshold = thresholds.Get(m);
    s.histogram.counts.assign(bins, 0);
  }
  for (size_t e = 0; e < elements.size(); ++e) {
    const ElementMetrics& em = elements[e];
    const int corners = quad(e) ? 4 : 3;
    for (int i = 0; i < kNumMetrics; ++i) {
      if (!em.applies[i]) continue;
      const double v = em.values[i];
      MetricSummary& s = report.metrics[i];
      ++s.count;
      lo[i] = std::min(lo[i], v);
      hi[i] = std::max(hi[i], v);
      sum[i] += v;
      if (thresholds.Fails(s.metric, v, corners)) ++s.failing;
    }
  }
  std::array<double, kNumMetrics> scale{};
  for (int i = 0; i < kNumMetrics; ++i) {
    MetricSummary& s = report.metrics[i];
    if (s.count == 0) continue;
    s.min = s.histogram.lo = lo[i];
    s.max = s.histogram.hi = hi[i];
    s.mean = sum[i] / s.count;
    scale[i] = hi[i] > lo[i] ? bins / (hi[i] - lo[i]) : 0.0;
  }
  for (const ElementMetrics& em : elements) {
    for (int i = 0; i < kNumMetrics; ++i) {
      if (!em.applies[i]) continue;
      // Written so that no value (not even a NaN from a caller) indexes outside the bins.
      const double t = (em.values[i] - lo[i]) * scale[i];
      const int bin = t >= bins - 1 ? bins - 1 : (t > 0.0 ? static_cast<int>(t) : 0);
      ++report.metrics[i].histogram.counts[bin];
    }
  }
  return report;
}

namespace {

// `normals`: #E reference normals when `with_geometry`, else unused (DefaultReferenceNormal).
MeshQuality Evaluate(const ShellMesh& mesh, bool with_geometry, std::span<const Vec3> normals,
                     const Thresholds& thresholds, int histogram_bins) {
  const int32_t num_elements = mesh.NumElements();
  MeshQuality out;
  out.elements.resize(num_elements);
  tbb::parallel_for(tbb::blocked_range<int64_t>(0, num_elements, 2048),
                    [&](const tbb::blocked_range<int64_t>& range) {
    for (int64_t e = range.begin(); e != range.end(); ++e) {
      const std::array<int32_t, 4>& nodes = mesh.element_nodes[e];
      const int corners = ShellMesh::IsQuad(nodes) ? 4 : 3;
      std::array<Vec3, 4> p;
      for (int k = 0; k < corners; ++k) p[k] = mesh.xyz[nodes[k]];
      const Corners c(p.data(), corners);
      const Vec3 n_ref = with_geometry ? normals[e] : DefaultReferenceNormal(c);
      out.elements[e] = EvaluateElement(c, n_ref);
    }
  });
  std::vector<bool> is_quad(num_elements);
  for (int32_t e = 0; e < num_elements; ++e) is_quad[e] = mesh.IsQuad(e);
  out.report = SummariseElements(out.elements, is_quad, thresholds, histogram_bins,
                                 with_geometry);
  return out;
}

}  // namespace

absl::StatusOr<MeshQuality> EvaluateMesh(const ShellMesh& mesh, const Brep* geometry,
                                         const Thresholds& thresholds, int histogram_bins) {
  RETURN_IF_ERROR(CheckMeshElements(mesh));
  std::vector<Vec3> normals;
  if (geometry != nullptr) {
    ASSIGN_OR_RETURN(normals, ComputeReferenceNormals(mesh, *geometry));
  }
  return Evaluate(mesh, geometry != nullptr, normals, thresholds, histogram_bins);
}

absl::StatusOr<MeshQuality> EvaluateMeshWithNormals(const ShellMesh& mesh,
                                                    std::span<const Vec3> reference_normals,
                                                    const Thresholds& thresholds,
                                                    int histogram_bins) {
  RETURN_IF_ERROR(CheckMeshElements(mesh));
  if (reference_normals.size() != static_cast<size_t>(mesh.NumElements())) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "quality: %d reference normals for %d elements", reference_normals.size(),
        mesh.NumElements()));
  }
  return Evaluate(mesh, true, reference_normals, thresholds, histogram_bins);
}

}  // namespace shellsmooth::quality
