#include "proto/convert/quality_convert.h"

#include <string>

namespace shellsmooth {

void ToProto(const quality::QualityReport& report, v1::QualityReport* out) {
  out->Clear();
  out->set_elements(report.elements);
  out->set_quads(report.quads);
  out->set_triangles(report.triangles);
  if (report.inverted.has_value()) out->set_inverted(*report.inverted);
  auto& metrics = *out->mutable_metrics();
  for (const quality::MetricSummary& summary : report.metrics) {
    v1::MetricSummary& m = metrics[std::string(quality::MetricName(summary.metric))];
    m.set_count(summary.count);
    m.set_min(summary.min);
    m.set_max(summary.max);
    m.set_mean(summary.mean);
    m.set_threshold(summary.threshold);
    m.set_failing(summary.failing);
    v1::Histogram* h = m.mutable_histogram();
    h->set_lo(summary.histogram.lo);
    h->set_hi(summary.histogram.hi);
    for (int c : summary.histogram.counts) h->add_counts(c);
  }
}

}  // namespace shellsmooth
