#include "server/job.h"

#include "absl/strings/str_cat.h"

namespace shellsmooth::server {

Job::Job(std::string name, std::string tenant, std::string label, v1::FileFormat result_format)
    : name_(std::move(name)),
      tenant_(std::move(tenant)),
      label_(std::move(label)),
      result_format_(result_format),
      created_unix_s_(absl::ToDoubleSeconds(absl::Now() - absl::UnixEpoch())) {}

Job::Job(std::string name, std::string tenant, std::string label, v1::FileFormat result_format,
         double created_unix_s)
    : name_(std::move(name)),
      tenant_(std::move(tenant)),
      label_(std::move(label)),
      result_format_(result_format),
      created_unix_s_(created_unix_s) {}

void Job::RestoreFinished(v1::JobState state, absl::Status error, v1::SmoothingReport report,
                          std::string result, absl::Time finished,
                          MemoryBudget::Reservation result_memory) {
  std::lock_guard<std::mutex> lock(mu_);
  state_ = state;
  error_ = state == v1::JOB_STATE_SUCCEEDED ? absl::OkStatus() : std::move(error);
  report_ = std::move(report);
  result_ = std::move(result);
  finished_at_ = finished;
  result_memory_ = std::move(result_memory);
  cv_.notify_all();
}

void Job::HoldMemory(MemoryBudget::Reservation work, MemoryBudget::Reservation result) {
  std::lock_guard<std::mutex> lock(mu_);
  work_memory_ = std::move(work);
  result_memory_ = std::move(result);
}

void Job::ReleaseWorkMemory() {
  std::lock_guard<std::mutex> lock(mu_);
  work_memory_.Release();
}

absl::Status Job::FitResult(int64_t bytes) {
  std::lock_guard<std::mutex> lock(mu_);
  if (!result_memory_.active()) return absl::OkStatus();
  return result_memory_.Resize(bytes, absl::StrCat("the result of job ", name_));
}

void Job::Expire(std::string message) {
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (state_ != v1::JOB_STATE_RUNNING || !expired_.empty()) return;
    expired_ = std::move(message);
  }
  cancel_.Cancel();
}

absl::Time Job::started_at() const {
  std::lock_guard<std::mutex> lock(mu_);
  return started_at_;
}

v1::JobState Job::state() const {
  std::lock_guard<std::mutex> lock(mu_);
  return state_;
}

bool Job::AddWatcher(int max) {
  std::lock_guard<std::mutex> lock(mu_);
  if (max > 0 && watchers_ >= max) return false;
  ++watchers_;
  return true;
}

void Job::RemoveWatcher() {
  std::lock_guard<std::mutex> lock(mu_);
  --watchers_;
}

bool Job::MarkRunning() {
  std::lock_guard<std::mutex> lock(mu_);
  if (state_ != v1::JOB_STATE_QUEUED || finishing_) return false;
  state_ = v1::JOB_STATE_RUNNING;
  started_at_ = absl::Now();
  cv_.notify_all();
  return true;
}

void Job::AddProgress(const v1::Progress& progress) {
  std::lock_guard<std::mutex> lock(mu_);
  history_.push_back(progress);
  cv_.notify_all();
}

void Job::Succeed(v1::SmoothingReport report, std::string result) {
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (finished_at_ != absl::InfiniteFuture() || finishing_) return;  // already ended
    finishing_ = true;
  }
  Finish(v1::JOB_STATE_SUCCEEDED, absl::OkStatus(), std::move(report), std::move(result));
}

void Job::Fail(const absl::Status& status) {
  v1::JobState state = v1::JOB_STATE_FAILED;
  absl::Status error;
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (finished_at_ != absl::InfiniteFuture() || finishing_) return;  // already ended
    finishing_ = true;
    if (!expired_.empty()) {
      error = absl::DeadlineExceededError(expired_);
    } else {
      const bool cancelled = absl::IsCancelled(status) || cancel_.IsCancelled();
      error = cancelled && !absl::IsCancelled(status)
                  ? absl::CancelledError(absl::StrCat("job ", name_, " was cancelled"))
                  : status;
      if (cancelled) state = v1::JOB_STATE_CANCELLED;
    }
  }
  Finish(state, std::move(error), v1::SmoothingReport(), std::string());
}

void Job::RequestCancel() {
  cancel_.Cancel();
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (state_ != v1::JOB_STATE_QUEUED || finishing_) return;
    // Not started yet: nothing to stop, so it ends now (the worker that later picks the task up
    // finds it ended and skips it).
    finishing_ = true;
  }
  Finish(v1::JOB_STATE_CANCELLED,
         absl::CancelledError(absl::StrCat("job ", name_, " was cancelled while queued")),
         v1::SmoothingReport(), std::string());
}

void Job::Finish(v1::JobState state, absl::Status error, v1::SmoothingReport report,
                 std::string result) {
  const absl::Time finished = absl::Now();
  if (finish_hook_) finish_hook_(name_, JobOutcome{state, error, finished, report, result});
  std::lock_guard<std::mutex> lock(mu_);
  if (state != v1::JOB_STATE_SUCCEEDED) result_memory_.Release();
  error_ = std::move(error);
  report_ = std::move(report);
  result_ = std::move(result);
  state_ = state;
  finished_at_ = finished;
  finishing_ = false;
  cv_.notify_all();
}

v1::Job Job::Snapshot() const {
  std::lock_guard<std::mutex> lock(mu_);
  v1::Job out;
  out.set_name(name_);
  out.set_state(state_);
  out.set_done(state_ == v1::JOB_STATE_SUCCEEDED || state_ == v1::JOB_STATE_FAILED ||
               state_ == v1::JOB_STATE_CANCELLED);
  out.set_label(label_);
  if (!history_.empty()) *out.mutable_progress() = history_.back();
  out.set_error_code(error_.raw_code());
  out.set_error_message(std::string(error_.message()));
  out.set_created_unix_s(created_unix_s_);
  if (finished_at_ != absl::InfiniteFuture()) {
    out.set_finished_unix_s(absl::ToDoubleSeconds(finished_at_ - absl::UnixEpoch()));
  }
  out.set_result_bytes(static_cast<int64_t>(result_.size()));
  return out;
}

bool Job::done() const {
  std::lock_guard<std::mutex> lock(mu_);
  return finished_at_ != absl::InfiniteFuture();
}

int64_t Job::result_bytes() const {
  std::lock_guard<std::mutex> lock(mu_);
  return static_cast<int64_t>(result_.size());
}

absl::Time Job::finished_at() const {
  std::lock_guard<std::mutex> lock(mu_);
  return finished_at_;
}

absl::Status Job::error() const {
  std::lock_guard<std::mutex> lock(mu_);
  return error_;
}

bool Job::WaitProgress(size_t* next, std::vector<v1::Progress>* out,
                       absl::Duration timeout) const {
  std::unique_lock<std::mutex> lock(mu_);
  cv_.wait_for(lock, absl::ToChronoNanoseconds(timeout), [&] {
    return *next < history_.size() || finished_at_ != absl::InfiniteFuture();
  });
  for (; *next < history_.size(); ++*next) out->push_back(history_[*next]);
  return finished_at_ != absl::InfiniteFuture();
}

bool Job::WaitDone(absl::Duration timeout) const {
  std::unique_lock<std::mutex> lock(mu_);
  return cv_.wait_for(lock, absl::ToChronoNanoseconds(timeout),
                      [&] { return finished_at_ != absl::InfiniteFuture(); });
}

v1::SmoothingReport Job::report() const {
  std::lock_guard<std::mutex> lock(mu_);
  return report_;
}

const std::string* Job::result() const {
  std::lock_guard<std::mutex> lock(mu_);
  return &result_;
}

}  // namespace shellsmooth::server
