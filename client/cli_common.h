// Shared pieces of the `shellsmooth` CLI: exit codes (docs/cli.md), error reporting, parsing of
// metric=value options.
#pragma once

#include <iosfwd>
#include <string>
#include <string_view>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "core/quality/quality_report.h"

namespace shellsmooth::cli {

// Process exit codes — a stable contract for scripts (docs/cli.md "Exit codes").
enum ExitCode : int {
  kExitOk = 0,
  kExitUsage = 2,        // bad command line
  kExitBadInput = 3,     // a file or request is malformed (one-line message names the place)
  kExitGuarantee = 4,    // smoothing could not meet a requested guarantee
  kExitUnreachable = 5,  // server unreachable
  kExitTooLarge = 6,     // input (or its result) too large for this server: fix it or go larger
  kExitInternal = 70,    // a bug (an invariant broke); please report
  kExitBusy = 75,        // the server is busy now: retry later (EX_TEMPFAIL)
};

// The payload type URLs of the server's error details (docs/api.md "Errors"): RetryInfo (busy
// now) and ErrorInfo (the reason; TOO_LARGE without a RetryInfo).
inline constexpr char kRetryInfoTypeUrl[] = "type.googleapis.com/google.rpc.RetryInfo";
inline constexpr char kErrorInfoTypeUrl[] = "type.googleapis.com/google.rpc.ErrorInfo";

// Maps a status to an exit code: INVALID_ARGUMENT/NOT_FOUND/OUT_OF_RANGE/FAILED_PRECONDITION/
// ALREADY_EXISTS/PERMISSION_DENIED/DATA_LOSS (bad input) → 3, UNAVAILABLE/DEADLINE_EXCEEDED → 5,
// RESOURCE_EXHAUSTED with a RetryInfo payload (busy now) → 75, with an ErrorInfo alone (too large
// for this server) → 6, without details (a local limit: a gzip bomb) → 3, everything else
// non-OK → 70.
int ExitCodeFor(const absl::Status& status);

// Prints "shellsmooth: error: <message>" as one line on stderr and returns ExitCodeFor(status).
int ReportError(const absl::Status& status);

// Parses "name=value" (e.g. "taper=0.4") into a threshold; names as quality::MetricName.
// The bearer token of --token-file: its first line; "" when `path` is empty. InvalidArgument
// naming the file when it cannot be read.
absl::StatusOr<std::string> ReadTokenFile(const std::string& path);

absl::Status ApplyThreshold(std::string_view spec, quality::Thresholds* thresholds);

}  // namespace shellsmooth::cli
