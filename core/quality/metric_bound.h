// A bound on one quality metric of an element, used as the local stage's target and constraints
// and as a report threshold on the wire.
#pragma once

#include "core/quality/metrics.h"

namespace shellsmooth {

// metric < value (kLess) or metric > value (kGreater) must hold. `value` is in the metric's own
// unit (degrees for angles, model units for lengths, 1 for ratios).
struct MetricBound {
  quality::Metric metric = quality::Metric::kTaper;
  enum class Comparison { kLess, kGreater } comparison = Comparison::kLess;
  double value = 0.5;
  bool Holds(double v) const { return comparison == Comparison::kLess ? v < value : v > value; }
};

}  // namespace shellsmooth
