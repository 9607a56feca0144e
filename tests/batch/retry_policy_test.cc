// client/remote/retry_policy.h: which statuses are retried, the backoff with jitter, and the
// bounds on tries and time (with a fake sleep: no test time is spent waiting).
#include "client/remote/retry_policy.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

#include "absl/strings/cord.h"
#include "client/cli_common.h"

namespace shellsmooth::remote {
namespace {

absl::Status Busy() {
  absl::Status s = absl::ResourceExhaustedError("queue full");
  s.SetPayload(cli::kRetryInfoTypeUrl, absl::Cord("retry"));
  return s;
}

TEST(RetryPolicyTest, OnlyTransientStatusesAreRetried) {
  EXPECT_TRUE(IsTransient(absl::UnavailableError("down")));
  EXPECT_TRUE(IsTransient(absl::DeadlineExceededError("slow")));
  EXPECT_TRUE(IsTransient(Busy()));
  absl::Status too_large = absl::ResourceExhaustedError("too large");
  too_large.SetPayload(cli::kErrorInfoTypeUrl, absl::Cord("TOO_LARGE"));
  EXPECT_FALSE(IsTransient(too_large));
  EXPECT_FALSE(IsTransient(absl::ResourceExhaustedError("gzip bomb")));
  EXPECT_FALSE(IsTransient(absl::InvalidArgumentError("bad mesh")));
  EXPECT_FALSE(IsTransient(absl::NotFoundError("no such file")));
  EXPECT_FALSE(IsTransient(absl::InternalError("bug")));
}

TEST(RetryPolicyTest, PausesDoubleWithJitterUpToTheCap) {
  RetryPolicy policy;
  policy.initial_backoff = absl::Seconds(1);
  policy.max_backoff = absl::Seconds(8);
  for (int trial = 0; trial < 50; ++trial) {
    for (int retry = 1; retry <= 6; ++retry) {
      const double full = std::min(8.0, static_cast<double>(1 << (retry - 1)));
      const double pause = absl::ToDoubleSeconds(RetryPause(policy, retry));
      EXPECT_GE(pause, full / 2) << retry;
      EXPECT_LE(pause, full) << retry;
    }
  }
  // Jittered: 50 draws of the same pause are not all equal.
  std::vector<absl::Duration> draws;
  for (int i = 0; i < 50; ++i) draws.push_back(RetryPause(policy, 3));
  EXPECT_NE(std::count(draws.begin(), draws.end(), draws[0]), 50);
}

TEST(RetryPolicyTest, RetriesTransientFailuresUntilSuccess) {
  RetryPolicy policy;
  std::vector<absl::Status> answers = {absl::UnavailableError("down"), Busy(),
                                       absl::DeadlineExceededError("slow"), absl::OkStatus()};
  size_t call = 0;
  int heard = 0;
  absl::Duration slept;
  RetryStats stats;
  const absl::Status s = Retry(
      policy, [&] { return answers[call++]; }, &stats,
      [&](const absl::Status&, absl::Duration) { ++heard; }, [&](absl::Duration d) { slept += d; });
  EXPECT_TRUE(s.ok()) << s;
  EXPECT_EQ(stats.tries, 4);
  EXPECT_EQ(heard, 3);
  EXPECT_EQ(stats.waited, slept);
  EXPECT_GT(slept, absl::ZeroDuration());
}

TEST(RetryPolicyTest, BadInputIsNeverRetried) {
  RetryPolicy policy;
  int calls = 0;
  RetryStats stats;
  const absl::Status s = Retry(
      policy,
      [&] {
        ++calls;
        return absl::InvalidArgumentError("mesh.msh:5: bad node");
      },
      &stats, {}, [](absl::Duration) { ADD_FAILURE() << "slept"; });
  EXPECT_EQ(calls, 1);
  EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(s.message(), "mesh.msh:5: bad node");
  EXPECT_EQ(RetryTries(s), 1);
}

TEST(RetryPolicyTest, TriesAreBounded) {
  RetryPolicy policy;
  policy.max_tries = 3;
  int calls = 0;
  const absl::Status s = Retry(
      policy,
      [&] {
        ++calls;
        return absl::UnavailableError("down");
      },
      nullptr, {}, [](absl::Duration) {});
  EXPECT_EQ(calls, 3);
  EXPECT_EQ(s.code(), absl::StatusCode::kUnavailable);
  EXPECT_NE(s.message().find("gave up after 3 tries"), absl::string_view::npos) << s;
  EXPECT_EQ(RetryTries(s), 3);
}

TEST(RetryPolicyTest, TimeIsBounded) {
  RetryPolicy policy;
  policy.max_tries = 1000;
  policy.initial_backoff = absl::Seconds(10);
  policy.max_backoff = absl::Seconds(10);  // every pause in [5, 10] s
  policy.max_total = absl::Seconds(30);
  for (int trial = 0; trial < 20; ++trial) {
    int calls = 0;
    RetryStats stats;
    const absl::Status s = Retry(
        policy,
        [&] {
          ++calls;
          return absl::UnavailableError("down");
        },
        &stats, {}, [](absl::Duration) {});
    // No pause may start past 30 s: at most 6 pauses of >= 5 s, at least 3 of <= 10 s.
    EXPECT_LE(stats.waited, policy.max_total);
    EXPECT_GE(calls, 4);
    EXPECT_LE(calls, 7);
    EXPECT_NE(s.message().find("retry limit 30s"), absl::string_view::npos) << s;
  }
  RetryPolicy none = policy;
  none.max_total = absl::Seconds(1);  // no pause fits
  int calls = 0;
  const absl::Status t = Retry(
      none,
      [&] {
        ++calls;
        return absl::UnavailableError("down");
      },
      nullptr, {}, [](absl::Duration) { ADD_FAILURE() << "slept"; });
  EXPECT_EQ(calls, 1);
  EXPECT_EQ(RetryTries(t), 1);
}

}  // namespace
}  // namespace shellsmooth::remote
