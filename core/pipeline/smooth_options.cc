#include "core/pipeline/smooth_options.h"

#include <cmath>

#include "absl/strings/str_cat.h"

namespace shellsmooth {

absl::Status ValidateSmoothOptions(const SmoothOptions& options) {
  if (absl::Status s = ValidateMinEdgeRatio(options.min_edge_ratio); !s.ok()) return s;
  if (options.global.min_edge_ratio != kDefaultMinEdgeRatio ||
      options.local.min_edge_ratio != kDefaultMinEdgeRatio) {
    return absl::InvalidArgumentError(
        "min_edge_ratio: set SmoothOptions::min_edge_ratio (one value for both stages), not "
        "global.min_edge_ratio or local.min_edge_ratio");
  }
  if (!(options.locate.relative_tolerance > 0.0) ||
      !std::isfinite(options.locate.relative_tolerance)) {
    return absl::InvalidArgumentError(absl::StrCat(
        "locate.relative_tolerance must be finite and > 0, got ",
        options.locate.relative_tolerance));
  }
  if (!(options.locate.diagonal_floor >= 0.0 && options.locate.diagonal_floor < 1.0)) {
    return absl::InvalidArgumentError(absl::StrCat("locate.diagonal_floor must be in [0, 1), got ",
                                                   options.locate.diagonal_floor));
  }
  if (!(options.max_move >= 0.0 && options.max_move <= kMaxMoveFactor)) {
    return absl::InvalidArgumentError(
        absl::StrCat("max_move must be 0 (off) or in (0, ", kMaxMoveFactor,
                     "] (x the local element size), got ", options.max_move));
  }
  if (options.global.move_limit != nullptr || options.local.move_limit != nullptr) {
    return absl::InvalidArgumentError(
        "max_move: set SmoothOptions::max_move (one limit for both stages), not "
        "global.move_limit or local.move_limit");
  }
  for (int32_t v : options.fixed_nodes) {
    if (v < 0) return absl::InvalidArgumentError(absl::StrCat("fixed_nodes: negative index ", v));
  }
  if (!options.global.fixed_nodes.empty() || !options.local.fixed_nodes.empty()) {
    return absl::InvalidArgumentError(
        "fixed_nodes: set SmoothOptions::fixed_nodes (one set for both stages), not "
        "global.fixed_nodes or local.fixed_nodes");
  }
  if (absl::Status s = ValidateGlobalSmoothOptions(GlobalStageOptions(options)); !s.ok()) {
    return s;
  }
  return ValidateLocalSmoothOptions(LocalStageOptions(options));
}

GlobalSmoothOptions GlobalStageOptions(const SmoothOptions& options) {
  GlobalSmoothOptions global = options.global;
  global.min_edge_ratio = options.min_edge_ratio;
  global.fixed_nodes = options.fixed_nodes;
  return global;
}

LocalSmoothOptions LocalStageOptions(const SmoothOptions& options) {
  LocalSmoothOptions local = options.local;
  local.min_edge_ratio = options.min_edge_ratio;
  local.fixed_nodes = options.fixed_nodes;
  return local;
}

}  // namespace shellsmooth
