#include "client/report_table.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "absl/strings/str_format.h"

namespace shellsmooth::cli {
namespace {

// Eight-level bar per histogram bin, scaled to the fullest bin ("▁".."█"; blank = empty).
std::string Sparkline(const quality::Histogram& h) {
  static const char* const kLevels[] = {"\u2581", "\u2582", "\u2583", "\u2584",
                                        "\u2585", "\u2586", "\u2587", "\u2588"};
  const int peak = h.counts.empty() ? 0 : *std::max_element(h.counts.begin(), h.counts.end());
  std::string out;
  for (int c : h.counts) {
    if (c == 0 || peak == 0) {
      out += ' ';
    } else {
      out += kLevels[std::min(7, (c * 8 - 1) / peak)];
    }
  }
  return out;
}

std::string Number(double v) {
  if (std::abs(v) >= 1e29) return "degenerate";
  return absl::StrFormat("%.4g", v);
}

}  // namespace

void PrintQualityTable(const quality::QualityReport& report, std::ostream& out) {
  out << absl::StrFormat("elements: %d (%d quads, %d triangles)", report.elements, report.quads,
                         report.triangles);
  if (report.inverted.has_value()) out << absl::StrFormat(", inverted: %d", *report.inverted);
  out << "\n\n";
  out << absl::StrFormat("%-16s %8s %10s %10s %10s %12s %8s  %s\n", "metric", "count", "min",
                         "mean", "max", "fails if", "failing", "histogram (min..max)");
  for (const quality::MetricSummary& m : report.metrics) {
    const bool higher_better =
        quality::MetricDirection(m.metric) == quality::Direction::kHigherIsBetter;
    std::string rule = absl::StrFormat("%s %s", higher_better ? "<" : ">", Number(m.threshold));
    if (m.metric == quality::Metric::kMinEdgeLength && m.threshold <= 0.0) rule = "(no limit)";
    out << absl::StrFormat("%-16s %8d %10s %10s %10s %12s %8d  |%s|\n",
                           quality::MetricName(m.metric), m.count,
                           m.count ? Number(m.min) : "-", m.count ? Number(m.mean) : "-",
                           m.count ? Number(m.max) : "-", rule, m.failing,
                           Sparkline(m.histogram));
  }
}

}  // namespace shellsmooth::cli
