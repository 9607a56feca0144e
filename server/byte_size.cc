#include "server/byte_size.h"

#include <charconv>
#include <cmath>
#include <limits>
#include <system_error>

#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"

namespace shellsmooth::server {

absl::StatusOr<int64_t> ParseByteSize(std::string_view text) {
  const absl::string_view stripped =
      absl::StripAsciiWhitespace(absl::string_view(text.data(), text.size()));
  const std::string_view t(stripped.data(), stripped.size());
  size_t digits = 0;
  while (digits < t.size() && (absl::ascii_isdigit(static_cast<unsigned char>(t[digits])) ||
                               t[digits] == '.')) {
    ++digits;
  }
  double value = 0;
  const auto [ptr, ec] = std::from_chars(t.data(), t.data() + digits, value);
  std::string_view suffix = t.substr(digits);
  while (!suffix.empty() && suffix.front() == ' ') suffix.remove_prefix(1);
  double scale = -1;
  static constexpr struct {
    std::string_view name;
    double scale;
  } kSuffixes[] = {
      {"", 1},          {"B", 1},           {"Ki", 1024.0},     {"KiB", 1024.0},
      {"Mi", 1048576.0}, {"MiB", 1048576.0}, {"Gi", 1073741824.0}, {"GiB", 1073741824.0},
      {"Ti", 1099511627776.0}, {"TiB", 1099511627776.0}, {"k", 1e3}, {"K", 1e3},
      {"KB", 1e3},      {"M", 1e6},         {"MB", 1e6},        {"G", 1e9},
      {"GB", 1e9},      {"T", 1e12},        {"TB", 1e12},
  };
  for (const auto& s : kSuffixes) {
    if (suffix == s.name) scale = s.scale;
  }
  if (digits == 0 || ec != std::errc() || ptr != t.data() + digits || scale < 0 ||
      !std::isfinite(value * scale) ||
      value * scale > static_cast<double>(std::numeric_limits<int64_t>::max() / 2)) {
    return absl::InvalidArgumentError(absl::StrCat(
        "'", std::string(text),
        "' is not a byte size (e.g. 1073741824, 512MiB, 4Gi, 2G; Ki Mi Gi Ti = 1024^n, "
        "k M G T = 1000^n)"));
  }
  return static_cast<int64_t>(std::llround(value * scale));
}

std::string FormatBytes(int64_t bytes) {
  const double b = static_cast<double>(bytes);
  if (bytes < 0) return absl::StrCat("-", FormatBytes(-bytes));
  if (b >= 1073741824.0) return absl::StrFormat("%.3g GiB", b / 1073741824.0);
  if (b >= 1048576.0) return absl::StrFormat("%.3g MiB", b / 1048576.0);
  if (b >= 1024.0) return absl::StrFormat("%.3g KiB", b / 1024.0);
  return absl::StrCat(bytes, " B");
}

}  // namespace shellsmooth::server
