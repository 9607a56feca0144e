// Retries of remote calls with exponential backoff and jitter (docs/api.md "Retries"): a call
// that fails with a transient status — UNAVAILABLE (server down, restarting, draining),
// DEADLINE_EXCEEDED (the per-call deadline passed) or RESOURCE_EXHAUSTED with RetryInfo (the
// server is busy now) — is tried again after a pause that doubles from `initial_backoff` up to
// `max_backoff`, each drawn uniformly in [pause / 2, pause] so clients that failed together do
// not retry together; at most `max_tries` tries in all, and no pause that would end later than
// `max_total` after the first try. Every other status is final at once: INVALID_ARGUMENT,
// NOT_FOUND, ... and RESOURCE_EXHAUSTED without RetryInfo (too large for the server whatever its
// load).
#pragma once

#include <functional>
#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/time/time.h"

namespace shellsmooth::remote {

struct RetryPolicy {
  int max_tries = 8;  // 1 = no retry
  absl::Duration initial_backoff = absl::Milliseconds(500);
  absl::Duration max_backoff = absl::Seconds(30);
  absl::Duration max_total = absl::Minutes(10);
};

// True for the transient statuses above.
bool IsTransient(const absl::Status& status);

// The pause before retry number `retry` (1 = the first retry), jittered.
absl::Duration RetryPause(const RetryPolicy& policy, int retry);

// How a retried call went.
struct RetryStats {
  int tries = 0;
  absl::Duration waited;  // total pause between tries
};

// Payload on a final status: how many tries it took ("N" as text), for callers that only get
// the status (RetryTries reads it).
inline constexpr char kRetryTriesPayload[] = "shellsmooth/retry-tries";
// The tries recorded on `status` by Retry (1 when none).
int RetryTries(const absl::Status& status);

// Calls `call` under `policy`. `on_retry` (may be empty) hears of each transient failure and
// the pause that follows; `sleep` (tests) replaces absl::SleepFor. The final status carries
// kRetryTriesPayload; when the tries or the time ran out its message says so.
absl::Status Retry(const RetryPolicy& policy, const std::function<absl::Status()>& call,
                   RetryStats* stats = nullptr,
                   const std::function<void(const absl::Status&, absl::Duration)>& on_retry = {},
                   const std::function<void(absl::Duration)>& sleep = {});

// The same for a call with a value.
template <typename T>
absl::StatusOr<T> RetryValue(
    const RetryPolicy& policy, const std::function<absl::StatusOr<T>()>& call,
    RetryStats* stats = nullptr,
    const std::function<void(const absl::Status&, absl::Duration)>& on_retry = {},
    const std::function<void(absl::Duration)>& sleep = {}) {
  absl::StatusOr<T> value = absl::UnknownError("not called");
  absl::Status status = Retry(
      policy,
      [&] {
        value = call();
        return value.status();
      },
      stats, on_retry, sleep);
  if (!status.ok()) return status;
  return value;
}

}  // namespace shellsmooth::remote
