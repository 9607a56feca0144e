#include "server/job_runner.h"

#include <chrono>

#include "absl/strings/str_cat.h"

namespace shellsmooth::server {

JobRunner::JobRunner(int threads, int max_queue) : max_queue_(max_queue < 0 ? 0 : max_queue) {
  const int n = threads < 1 ? 1 : threads;
  // Workers count as idle from the start: a job submitted before a worker thread has reached
  // its first wait must not be refused (it was, with --max-queue 0, right after start-up).
  idle_workers_ = n;
  workers_.reserve(n);
  for (int i = 0; i < n; ++i) workers_.emplace_back([this] { WorkerLoop(); });
}

JobRunner::~JobRunner() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    accepting_ = false;
    stopping_ = true;
  }
  work_cv_.notify_all();
  for (std::thread& t : workers_) t.join();
}

absl::Status JobRunner::Submit(std::function<void()> task) {
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (!accepting_) return absl::UnavailableError("server is shutting down; not accepting jobs");
    // Tasks that an idle worker will pick up right away do not count against the queue.
    const int waiting_after = static_cast<int>(queue_.size()) + 1 - idle_workers_;
    if (waiting_after > max_queue_) {
      return absl::ResourceExhaustedError(absl::StrCat(
          "job queue is full (", workers_.size(), " workers busy, ", queue_.size(),
          " jobs queued, --max-queue ", max_queue_, "); retry later"));
    }
    queue_.push_back(std::move(task));
  }
  work_cv_.notify_one();
  return absl::OkStatus();
}

void JobRunner::StopAccepting() {
  std::lock_guard<std::mutex> lock(mu_);
  accepting_ = false;
}

bool JobRunner::WaitIdle(absl::Duration timeout) {
  std::unique_lock<std::mutex> lock(mu_);
  return idle_cv_.wait_for(lock, absl::ToChronoNanoseconds(timeout),
                           [this] { return queue_.empty() && running_ == 0; });
}

bool JobRunner::HasRoom() const {
  std::lock_guard<std::mutex> lock(mu_);
  return accepting_ && static_cast<int>(queue_.size()) + 1 - idle_workers_ <= max_queue_;
}

int JobRunner::queued() const {
  std::lock_guard<std::mutex> lock(mu_);
  return static_cast<int>(queue_.size());
}

int JobRunner::running() const {
  std::lock_guard<std::mutex> lock(mu_);
  return running_;
}

void JobRunner::WorkerLoop() {
  std::unique_lock<std::mutex> lock(mu_);
  for (;;) {
    work_cv_.wait(lock, [this] { return stopping_ || !queue_.empty(); });
    --idle_workers_;
    if (queue_.empty()) return;  // stopping and drained
    std::function<void()> task = std::move(queue_.front());
    queue_.pop_front();
    ++running_;
    lock.unlock();
    task();
    lock.lock();
    --running_;
    ++idle_workers_;
    if (queue_.empty() && running_ == 0) idle_cv_.notify_all();
  }
}

}  // namespace shellsmooth::server
