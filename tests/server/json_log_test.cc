// server/json_log.h: one JSON object per line, fields escaped.
#include "server/json_log.h"

#include <gtest/gtest.h>

namespace shellsmooth::server {
namespace {

TEST(JsonLogTest, EscapesTextAndWritesNumbersBare) {
  const std::string line = JsonLogLine(
      "job_finished",
      {{"job", "jobs/a-1"}, {"error", "bad \"mesh\"\n\tat\\line 5\x01"}, {"run_s", 1.5},
       {"n", int64_t{42}}});
  EXPECT_EQ(line.rfind("{\"ts\":\"", 0), 0u) << line;
  const size_t event = line.find(",\"event\":\"job_finished\"");
  ASSERT_NE(event, std::string::npos) << line;
  EXPECT_EQ(line.substr(event),
            ",\"event\":\"job_finished\",\"job\":\"jobs/a-1\","
            "\"error\":\"bad \\\"mesh\\\"\\n\\tat\\\\line 5\\u0001\",\"run_s\":1.5,\"n\":42}");
  EXPECT_EQ(line.find('\n'), std::string::npos);
  // The timestamp: 2026-12-24T21:50:00.123Z.
  EXPECT_EQ(line[7 + 4], '-');
  EXPECT_EQ(line[7 + 10], 'T');
  EXPECT_EQ(line[7 + 23], 'Z');
}

TEST(JsonLogTest, NonFiniteNumbersAreNull) {
  const std::string line = JsonLogLine("e", {{"x", 1.0 / 0.0}});
  EXPECT_NE(line.find("\"x\":null}"), std::string::npos) << line;
}

}  // namespace
}  // namespace shellsmooth::server
