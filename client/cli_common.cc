#include "client/cli_common.h"

#include <cmath>
#include <fstream>
#include <iostream>
#include <string>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/strings/strip.h"

namespace shellsmooth::cli {

int ExitCodeFor(const absl::Status& status) {
  switch (status.code()) {
    case absl::StatusCode::kOk:
      return kExitOk;
    case absl::StatusCode::kInvalidArgument:
    case absl::StatusCode::kNotFound:
    case absl::StatusCode::kOutOfRange:
    case absl::StatusCode::kFailedPrecondition:
    case absl::StatusCode::kAlreadyExists:
    case absl::StatusCode::kPermissionDenied:  // an output that cannot be written
    case absl::StatusCode::kDataLoss:
      return kExitBadInput;
    case absl::StatusCode::kResourceExhausted:
      // A server tells busy now (a RetryInfo: queue full, memory momentarily in use) from too
      // large for it whatever its load (an ErrorInfo alone). Without details it is a local
      // limit on the input (a gzip bomb): bad input.
      if (status.GetPayload(kRetryInfoTypeUrl).has_value()) return kExitBusy;
      if (status.GetPayload(kErrorInfoTypeUrl).has_value()) return kExitTooLarge;
      return kExitBadInput;
    case absl::StatusCode::kUnavailable:
    case absl::StatusCode::kDeadlineExceeded:
      return kExitUnreachable;
    default:
      return kExitInternal;
  }
}

int ReportError(const absl::Status& status) {
  std::string message(status.message());
  // One line, always: fold any newline a lower layer let through.
  for (char& c : message) {
    if (c == '\n' || c == '\r') c = ' ';
  }
  std::cerr << "shellsmooth: error: " << message << "\n";
  return ExitCodeFor(status);
}

absl::StatusOr<std::string> ReadTokenFile(const std::string& path) {
  std::string token;
  if (path.empty()) return token;
  std::ifstream in(path);
  if (!in) return absl::InvalidArgumentError(absl::StrCat(path, ": cannot read the token file"));
  std::getline(in, token);
  return token;
}

absl::Status ApplyThreshold(std::string_view spec, quality::Thresholds* thresholds) {
  const size_t eq = spec.find('=');
  if (eq == std::string_view::npos) {
    return absl::InvalidArgumentError(
        absl::StrCat("--threshold '", std::string(spec), "': expected NAME=VALUE, e.g. taper=0.4"));
  }
  const absl::string_view spec_view(spec.data(), spec.size());
  const std::string name(absl::StripAsciiWhitespace(spec_view.substr(0, eq)));
  const std::string value_text(absl::StripAsciiWhitespace(spec_view.substr(eq + 1)));
  auto metric = quality::MetricFromName(name);
  if (!metric.has_value()) {
    std::vector<std::string> names;
    for (quality::Metric m : quality::kAllMetrics) names.emplace_back(quality::MetricName(m));
    return absl::InvalidArgumentError(absl::StrCat("--threshold: unknown metric '", std::string(name),
                                                   "' (known: ", absl::StrJoin(names, ", "),
                                                   ")"));
  }
  double value = 0.0;
  if (!absl::SimpleAtod(value_text, &value) || !std::isfinite(value)) {
    return absl::InvalidArgumentError(
        absl::StrCat("--threshold ", std::string(name), ": '", std::string(value_text), "' is not a finite number"));
  }
  thresholds->Set(*metric, value);
  return absl::OkStatus();
}

}  // namespace shellsmooth::cli
