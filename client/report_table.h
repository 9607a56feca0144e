// Human-readable rendering of reports for terminals.
#pragma once

#include <ostream>

#include "core/quality/quality_report.h"

namespace shellsmooth::cli {

// A table: one row per metric (min, mean, max, threshold with its direction, failing count)
// and a small text histogram per metric.
void PrintQualityTable(const quality::QualityReport& report, std::ostream& out);

}  // namespace shellsmooth::cli
