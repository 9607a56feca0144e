// `shellsmooth smooth --geometry G --mesh M -o OUT [options]` (docs/cli.md): global and/or local
// smoothing, in-process (default) or on a server (--server HOST:PORT), live progress, the
// smoothed mesh in the format of OUT's extension and an optional JSON report and HTML page.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "CLI/CLI.hpp"
#include "absl/status/statusor.h"
#include "shellsmooth/v1/smoothing.pb.h"

namespace shellsmooth::cli {

struct SmoothCommandOptions {
  std::string geometry, mesh, output, report;
  std::string report_html;  // --report-html: the report as a self-contained HTML page
  std::string stage = "global", scheme = "global", principle, edge_weights = "capped";
  int iterations = 0, layers = 0, local_iterations = 0;
  double distance = 0.0;
  bool no_lift = false;
  // Global stage tuning; unset = the core's defaults.
  std::optional<double> convergence, theta_max, min_edge_ratio;
  std::optional<int> max_face_valence;
  std::string target;
  std::vector<std::string> constraints, thresholds;
  bool require_target = false;
  bool constraints_never_worse = false;
  std::string server, token_file, ca_cert, client_cert, client_key;
  bool quiet = false;
};

// The wire options for the command line (shared by local and remote mode). Errors name the
// flag at fault.
absl::StatusOr<v1::SmoothOptions> BuildSmoothOptions(const SmoothCommandOptions& options);

// Parses "taper<0.5" / "min_angle>30".
absl::StatusOr<v1::MetricBound> ParseMetricBound(const std::string& text, const char* flag);

void AddSmoothCommand(CLI::App& app, int* exit_code);
int RunSmooth(const SmoothCommandOptions& options);

}  // namespace shellsmooth::cli
