#include "server/json_log.h"

#include <limits.h>
#include <poll.h>
#include <unistd.h>

#include <cmath>
#include <mutex>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/time/clock.h"
#include "absl/time/time.h"

namespace shellsmooth::server {
namespace {

void AppendQuoted(const std::string& s, std::string* out) {
  out->push_back('"');
  for (unsigned char c : s) {
    switch (c) {
      case '"':
        *out += "\\\"";
        break;
      case '\\':
        *out += "\\\\";
        break;
      case '\n':
        *out += "\\n";
        break;
      case '\r':
        *out += "\\r";
        break;
      case '\t':
        *out += "\\t";
        break;
      default:
        if (c < 0x20) {
          absl::StrAppendFormat(out, "\\u%04x", c);
        } else {
          out->push_back(static_cast<char>(c));
        }
    }
  }
  out->push_back('"');
}

}  // namespace

LogValue::LogValue(double v)
    : text(std::isfinite(v) ? absl::StrFormat("%.6g", v) : "null"), quoted(false) {}
LogValue::LogValue(int64_t v) : text(absl::StrCat(v)), quoted(false) {}

std::string JsonLogLine(const std::string& event,
                        const std::vector<std::pair<std::string, LogValue>>& fields) {
  std::string out = "{\"ts\":";
  AppendQuoted(absl::FormatTime("%Y-%m-%dT%H:%M:%E3SZ", absl::Now(), absl::UTCTimeZone()), &out);
  out += ",\"event\":";
  AppendQuoted(event, &out);
  for (const auto& [key, value] : fields) {
    out.push_back(',');
    AppendQuoted(key, &out);
    out.push_back(':');
    if (value.quoted) {
      AppendQuoted(value.text, &out);
    } else {
      out += value.text;
    }
  }
  out.push_back('}');
  return out;
}

void LogEvent(const std::string& event,
              const std::vector<std::pair<std::string, LogValue>>& fields) {
  static std::mutex mu;
  const std::string line = JsonLogLine(event, fields) + "\n";
  std::lock_guard<std::mutex> lock(mu);
  // Never block a job on its log: when stderr is a pipe nobody drains (full), a line that
  // fits a pipe's atomic write (PIPE_BUF) is dropped instead of waiting.
  pollfd p{STDERR_FILENO, POLLOUT, 0};
  if (line.size() <= PIPE_BUF && ::poll(&p, 1, 0) == 0) return;
  size_t done = 0;
  while (done < line.size()) {
    const ssize_t n = ::write(STDERR_FILENO, line.data() + done, line.size() - done);
    if (n <= 0) return;
    done += static_cast<size_t>(n);
  }
}

}  // namespace shellsmooth::server
