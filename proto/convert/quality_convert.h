// Conversion of the core's quality report to shellsmooth.v1.QualityReport.
#pragma once

#include "core/quality/quality_report.h"
#include "shellsmooth/v1/quality.pb.h"

namespace shellsmooth {

// Copies every field; the metrics map is keyed by quality::MetricName().
void ToProto(const quality::QualityReport& report, v1::QualityReport* out);

}  // namespace shellsmooth
