// The smoothing flags shared by `shellsmooth smooth` and `shellsmooth batch` (docs/cli.md): one
// flag set, one mapping onto SmoothOptions (core/pipeline/smooth_options.h). Each flag maps to
// one core field; defaults and valid ranges are the core's (written in
// core/smooth/global_options.h, core/optimise/local_options.h, core/quality/edge_floor.h) and
// are checked by ValidateSmoothOptions, the rule the gRPC service applies too.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "CLI/CLI.hpp"
#include "absl/status/statusor.h"
#include "core/pipeline/smooth_options.h"
#include "shellsmooth/v1/smoothing.pb.h"

namespace shellsmooth::cli {

// Flag values as given; unset = the core's default.
struct SmoothFlags {
  std::string stage = "global", scheme = "global", principle, edge_weights = "capped";
  std::string size_field;  // --size-field input | uniform; empty = the core default
  // --iterations → global.iterations, --local-iterations → local.iterations (0 = default).
  int iterations = 0, local_iterations = 0;
  int layers = 0;
  double distance = 0.0;
  bool no_lift = false;
  std::optional<double> convergence, theta_max, min_edge_ratio, max_move;
  std::optional<int> max_face_valence;
  std::string target;
  // --criteria: a preset name or a criteria file (proto/convert/criteria_convert.h); excludes
  // --target.
  std::string criteria;
  std::vector<std::string> constraints, thresholds;
  bool constraints_never_worse = false;
};

// Registers the smoothing flags on `command`, storing into `*flags` (which must outlive it).
void AddSmoothFlags(CLI::App* command, SmoothFlags* flags);

// The options the flags ask for, validated (ValidateSmoothOptions). Errors name the flag for a
// malformed value, else the core field at fault.
absl::StatusOr<SmoothOptions> SmoothOptionsFromFlags(const SmoothFlags& flags);

// Parses "taper<0.5" / "min_angle>30".
absl::StatusOr<v1::MetricBound> ParseMetricBound(const std::string& text, const char* flag);

}  // namespace shellsmooth::cli
