#include "core/optimise/local_options.h"

#include <cmath>
#include <string>

#include "absl/strings/str_cat.h"
#include "core/quality/metrics.h"

namespace shellsmooth {

absl::Status ValidateLocalSmoothOptions(const LocalSmoothOptions& options) {
  if (!std::isfinite(options.target.value)) {
    return absl::InvalidArgumentError(
        absl::StrCat("target on '", std::string(quality::MetricName(options.target.metric)),
                     "' has a non-finite value"));
  }
  if (options.constraints.size() > static_cast<size_t>(kMaxLocalConstraints)) {
    return absl::InvalidArgumentError(absl::StrCat("at most ", kMaxLocalConstraints,
                                                   " constraints, got ",
                                                   options.constraints.size()));
  }
  for (const MetricBound& c : options.constraints) {
    if (!std::isfinite(c.value)) {
      return absl::InvalidArgumentError(absl::StrCat("constraint on '",
                                                     std::string(quality::MetricName(c.metric)),
                                                     "' has a non-finite value"));
    }
  }
  if (options.criteria) {
    absl::Status s = quality::ValidateCriteria(*options.criteria);
    if (!s.ok()) return s;
  }
  if (options.iterations < 1 || options.iterations > kMaxLocalIterations) {
    return absl::InvalidArgumentError(absl::StrCat("local_iterations must be in [1, ",
                                                   kMaxLocalIterations, "], got ",
                                                   options.iterations));
  }
  if (options.floors) {
    const quality::QualityFloors& f = *options.floors;
    for (double v : {f.scaled_jacobian, f.distortion, f.min_angle, f.max_angle, f.aspect_ratio}) {
      if (std::isnan(v)) return absl::InvalidArgumentError("floors: a value is NaN");
    }
  }
  return ValidateMinEdgeRatio(options.min_edge_ratio);
}

}  // namespace shellsmooth
