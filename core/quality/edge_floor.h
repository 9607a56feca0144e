// The shortest-edge floor shared by both smoothing stages: no move may make an element's shortest
// edge shorter than `min_edge_ratio` × its reference shortest edge (the input mesh's). This is the
// one home of the option's default and valid range; SmoothOptions::min_edge_ratio
// (core/pipeline/smooth_options.h) is the option, the stages receive it from there.
#pragma once

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"

namespace shellsmooth {

// Scale free, in [0, 1); 0 = off.
inline constexpr double kDefaultMinEdgeRatio = 0.1;

// OK when `ratio` is in [0, 1); else InvalidArgument naming min_edge_ratio and the value.
inline absl::Status ValidateMinEdgeRatio(double ratio) {
  if (ratio >= 0.0 && ratio < 1.0) return absl::OkStatus();
  return absl::InvalidArgumentError(
      absl::StrCat("min_edge_ratio must be in [0, 1), got ", ratio));
}

}  // namespace shellsmooth
