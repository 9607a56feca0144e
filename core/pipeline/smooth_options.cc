#include "core/pipeline/smooth_options.h"

namespace shellsmooth {

absl::Status ValidateSmoothOptions(const SmoothOptions& options) {
  if (absl::Status s = ValidateMinEdgeRatio(options.min_edge_ratio); !s.ok()) return s;
  if (options.global.min_edge_ratio != kDefaultMinEdgeRatio ||
      options.local.min_edge_ratio != kDefaultMinEdgeRatio) {
    return absl::InvalidArgumentError(
        "min_edge_ratio: set SmoothOptions::min_edge_ratio (one value for both stages), not "
        "global.min_edge_ratio or local.min_edge_ratio");
  }
  if (absl::Status s = ValidateGlobalSmoothOptions(GlobalStageOptions(options)); !s.ok()) {
    return s;
  }
  return ValidateLocalSmoothOptions(LocalStageOptions(options));
}

GlobalSmoothOptions GlobalStageOptions(const SmoothOptions& options) {
  GlobalSmoothOptions global = options.global;
  global.min_edge_ratio = options.min_edge_ratio;
  return global;
}

LocalSmoothOptions LocalStageOptions(const SmoothOptions& options) {
  LocalSmoothOptions local = options.local;
  local.min_edge_ratio = options.min_edge_ratio;
  return local;
}

}  // namespace shellsmooth
