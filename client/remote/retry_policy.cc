#include "client/remote/retry_policy.h"

#include <algorithm>
#include <mutex>
#include <random>

#include "absl/strings/cord.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "client/cli_common.h"

namespace shellsmooth::remote {
namespace {

double UniformJitter() {
  static std::mutex mu;
  static std::mt19937_64 engine{std::random_device{}()};
  std::lock_guard<std::mutex> lock(mu);
  return std::uniform_real_distribution<double>(0.5, 1.0)(engine);
}

absl::Status WithTries(absl::Status status, int tries, const std::string& why) {
  absl::Status out(status.code(), why.empty() ? std::string(status.message())
                                              : absl::StrCat(status.message(), " (", why, ")"));
  status.ForEachPayload(
      [&out](absl::string_view url, const absl::Cord& payload) { out.SetPayload(url, payload); });
  out.SetPayload(kRetryTriesPayload, absl::Cord(absl::StrCat(tries)));
  return out;
}

}  // namespace

bool IsTransient(const absl::Status& status) {
  switch (status.code()) {
    case absl::StatusCode::kUnavailable:
    case absl::StatusCode::kDeadlineExceeded:
      return true;
    case absl::StatusCode::kResourceExhausted:
      // Busy (RetryInfo) is worth waiting for; too large (ErrorInfo alone) never fits.
      return status.GetPayload(cli::kRetryInfoTypeUrl).has_value();
    default:
      return false;
  }
}

absl::Duration RetryPause(const RetryPolicy& policy, int retry) {
  absl::Duration pause = policy.initial_backoff;
  for (int i = 1; i < retry && pause < policy.max_backoff; ++i) pause *= 2;
  pause = std::min(pause, policy.max_backoff);
  return pause * UniformJitter();
}

int RetryTries(const absl::Status& status) {
  int tries = 1;
  if (auto payload = status.GetPayload(kRetryTriesPayload); payload.has_value()) {
    if (!absl::SimpleAtoi(std::string(*payload), &tries)) tries = 1;
  }
  return tries;
}

absl::Status Retry(const RetryPolicy& policy, const std::function<absl::Status()>& call,
                   RetryStats* stats,
                   const std::function<void(const absl::Status&, absl::Duration)>& on_retry,
                   const std::function<void(absl::Duration)>& sleep) {
  RetryStats local;
  RetryStats& s = stats != nullptr ? *stats : local;
  s = RetryStats();
  const absl::Time start = absl::Now();
  const int max_tries = std::max(1, policy.max_tries);
  for (;;) {
    ++s.tries;
    absl::Status status = call();
    if (status.ok()) return status;
    if (!IsTransient(status)) return WithTries(status, s.tries, "");
    if (s.tries >= max_tries) {
      return WithTries(status, s.tries, absl::StrCat("gave up after ", s.tries, " tries"));
    }
    const absl::Duration pause = RetryPause(policy, s.tries);
    // Time spent so far: at least the pauses taken (equal to the clock with a real sleep).
    const absl::Duration spent = std::max(absl::Now() - start, s.waited);
    if (spent + pause > policy.max_total) {
      return WithTries(status, s.tries,
                       absl::StrCat("gave up after ", s.tries, " tries in ",
                                    absl::FormatDuration(absl::Trunc(spent, absl::Milliseconds(1))),
                                    ", retry limit ", absl::FormatDuration(policy.max_total)));
    }
    if (on_retry) on_retry(status, pause);
    if (sleep) {
      sleep(pause);
    } else {
      absl::SleepFor(pause);
    }
    s.waited += pause;
  }
}

}  // namespace shellsmooth::remote
