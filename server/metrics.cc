#include "server/metrics.h"

#include <algorithm>
#include <cmath>

#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "server/status_mapping.h"

namespace shellsmooth::server {
namespace {

std::string Number(double v) {
  if (std::isinf(v)) return v > 0 ? "+Inf" : "-Inf";
  return absl::StrFormat("%.17g", v);
}

std::string StateLabel(v1::JobState state) {
  std::string name = v1::JobState_Name(state);
  if (name.rfind("JOB_STATE_", 0) == 0) name = name.substr(10);
  return absl::AsciiStrToLower(name);
}

// Seconds: 10 ms to about 2 h.
std::vector<double> TimeBounds() {
  return {0.01, 0.05, 0.1, 0.25, 0.5, 1, 2.5, 5, 10, 30, 60, 120, 300, 600, 1800, 3600, 7200};
}

}  // namespace

Histogram::Histogram(std::vector<double> bounds)
    : bounds_(std::move(bounds)), counts_(bounds_.size() + 1, 0) {}

void Histogram::Observe(double value) {
  std::lock_guard<std::mutex> lock(mu_);
  const size_t at = static_cast<size_t>(std::lower_bound(bounds_.begin(), bounds_.end(), value) -
                                        bounds_.begin());
  ++counts_[at];
  sum_ += value;
  ++count_;
}

int64_t Histogram::count() const {
  std::lock_guard<std::mutex> lock(mu_);
  return count_;
}

void Histogram::Render(const std::string& name, std::string* out) const {
  std::lock_guard<std::mutex> lock(mu_);
  int64_t cumulative = 0;
  for (size_t i = 0; i <= bounds_.size(); ++i) {
    cumulative += counts_[i];
    const std::string le = i < bounds_.size() ? Number(bounds_[i]) : "+Inf";
    absl::StrAppend(out, name, "_bucket{le=\"", le, "\"} ", cumulative, "\n");
  }
  absl::StrAppend(out, name, "_sum ", Number(sum_), "\n", name, "_count ", count_, "\n");
}

ServerMetrics::ServerMetrics() : job_seconds_(TimeBounds()), queue_seconds_(TimeBounds()) {}

void ServerMetrics::JobFinished(v1::JobState state, double run_seconds, double queue_seconds) {
  {
    std::lock_guard<std::mutex> lock(mu_);
    ++outcomes_[StateLabel(state)];
  }
  if (run_seconds >= 0) job_seconds_.Observe(run_seconds);
  if (queue_seconds >= 0) queue_seconds_.Observe(queue_seconds);
}

void ServerMetrics::CallRejected(const absl::Status& status) {
  if (status.ok()) return;
  std::string reason = "error";
  if (IsServerBusy(status)) {
    reason = "busy";
  } else if (status.GetPayload(kErrorInfoTypeUrl).has_value()) {
    reason = "too_large";
  }
  std::lock_guard<std::mutex> lock(mu_);
  ++rejected_[{absl::StatusCodeToString(status.code()), reason}];
}

void ServerMetrics::Render(std::string* out) const {
  std::lock_guard<std::mutex> lock(mu_);
  absl::StrAppend(out,
                  "# HELP shellsmooth_jobs_finished_total Jobs that ended, by final state.\n"
                  "# TYPE shellsmooth_jobs_finished_total counter\n");
  for (v1::JobState s : {v1::JOB_STATE_SUCCEEDED, v1::JOB_STATE_FAILED, v1::JOB_STATE_CANCELLED}) {
    auto it = outcomes_.find(StateLabel(s));
    absl::StrAppend(out, "shellsmooth_jobs_finished_total{state=\"", StateLabel(s), "\"} ",
                    it == outcomes_.end() ? 0 : it->second, "\n");
  }
  absl::StrAppend(out,
                  "# HELP shellsmooth_rejected_calls_total Calls refused or failed, by status "
                  "code and reason (busy, too_large, error).\n"
                  "# TYPE shellsmooth_rejected_calls_total counter\n");
  for (const auto& [key, n] : rejected_) {
    absl::StrAppend(out, "shellsmooth_rejected_calls_total{code=\"", key.first, "\",reason=\"",
                    key.second, "\"} ", n, "\n");
  }
  absl::StrAppend(out,
                  "# HELP shellsmooth_job_duration_seconds Run time of finished jobs.\n"
                  "# TYPE shellsmooth_job_duration_seconds histogram\n");
  job_seconds_.Render("shellsmooth_job_duration_seconds", out);
  absl::StrAppend(out,
                  "# HELP shellsmooth_job_queue_wait_seconds Time jobs waited for a worker.\n"
                  "# TYPE shellsmooth_job_queue_wait_seconds histogram\n");
  queue_seconds_.Render("shellsmooth_job_queue_wait_seconds", out);
}

ServerMetrics& Metrics() {
  static ServerMetrics* metrics = new ServerMetrics();
  return *metrics;
}

void RenderGauge(const std::string& name, const std::string& help, const std::string& type,
                 const std::vector<std::pair<std::string, double>>& samples, std::string* out) {
  absl::StrAppend(out, "# HELP ", name, " ", help, "\n# TYPE ", name, " ", type, "\n");
  for (const auto& [labels, value] : samples) {
    absl::StrAppend(out, name, labels.empty() ? "" : absl::StrCat("{", labels, "}"), " ",
                    Number(value), "\n");
  }
}

}  // namespace shellsmooth::server
