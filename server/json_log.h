// Structured logs (docs/api.md "Logs"): one JSON object per line on stderr, e.g.
//   {"ts":"2026-12-24T21:50:00.123Z","event":"job_finished","job":"jobs/a-1","tenant":"t",...}
// Lines are written whole (one write under a lock), so concurrent events never interleave; a
// line that would block (stderr a full pipe nobody reads) is dropped.
#pragma once

#include <string>
#include <utility>
#include <vector>

namespace shellsmooth::server {

// A field's value: text (quoted and escaped) or a number (written as is).
struct LogValue {
  LogValue(std::string s) : text(std::move(s)), quoted(true) {}  // NOLINT: implicit on purpose
  LogValue(const char* s) : text(s), quoted(true) {}             // NOLINT
  LogValue(double v);                                            // NOLINT
  LogValue(int64_t v);                                           // NOLINT
  LogValue(int v) : LogValue(static_cast<int64_t>(v)) {}         // NOLINT
  std::string text;
  bool quoted;
};

// The line for `event` and `fields` (without the newline), "ts" first.
std::string JsonLogLine(const std::string& event,
                        const std::vector<std::pair<std::string, LogValue>>& fields);
// Writes JsonLogLine + "\n" to stderr.
void LogEvent(const std::string& event,
              const std::vector<std::pair<std::string, LogValue>>& fields);

}  // namespace shellsmooth::server
