// The server's operator metrics (docs/api.md "Metrics"), rendered in the Prometheus text
// exposition format (version 0.0.4) by the --metrics-listen endpoint (server/metrics_http.h).
// Counters and histograms are recorded as things happen (thread-safe); gauges (jobs by state,
// memory against the budget, the geometry cache) are read from the service when rendered.
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <mutex>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "shellsmooth/v1/service.pb.h"

namespace shellsmooth::server {

// Cumulative histogram with fixed upper bounds (seconds); +Inf is implicit.
class Histogram {
 public:
  explicit Histogram(std::vector<double> bounds);
  void Observe(double value);
  // "<name>_bucket{le=...}", "<name>_sum" and "<name>_count" lines.
  void Render(const std::string& name, std::string* out) const;
  int64_t count() const;

 private:
  mutable std::mutex mu_;
  const std::vector<double> bounds_;
  std::vector<int64_t> counts_;  // per bound, not cumulative; the last one is +Inf
  double sum_ = 0;
  int64_t count_ = 0;
};

class ServerMetrics {
 public:
  ServerMetrics();

  // A finished job: its final state, its run time (started → finished) and its wait in the
  // queue (created → started); negative times (never started) are not observed.
  void JobFinished(v1::JobState state, double run_seconds, double queue_seconds);
  // A call refused or failed with `status` (not OK): counted by code and reason ("busy" with a
  // RetryInfo, "too_large" with an ErrorInfo alone, else "error").
  void CallRejected(const absl::Status& status);

  // Counters and histograms in the exposition format.
  void Render(std::string* out) const;

 private:
  mutable std::mutex mu_;
  std::map<std::string, int64_t> outcomes_;                          // by state name
  std::map<std::pair<std::string, std::string>, int64_t> rejected_;  // (code, reason)
  Histogram job_seconds_;
  Histogram queue_seconds_;
};

// The process's metrics (one service per process).
ServerMetrics& Metrics();

// "# HELP", "# TYPE" and one sample line per label set.
void RenderGauge(const std::string& name, const std::string& help, const std::string& type,
                 const std::vector<std::pair<std::string, double>>& samples, std::string* out);

}  // namespace shellsmooth::server
