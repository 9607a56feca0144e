// Bounded thread pool that runs smoothing jobs: `threads` workers and a waiting queue of at most
// `max_queue` tasks. A task offered to a full queue is refused (RESOURCE_EXHAUSTED), never
// silently dropped: every accepted task runs exactly once (or is drained at destruction).
#pragma once

#include <condition_variable>
#include <deque>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

#include "absl/status/status.h"
#include "absl/time/time.h"

namespace shellsmooth::server {

class JobRunner {
 public:
  // threads >= 1, max_queue >= 0 (0: a task is accepted only when a worker is idle).
  JobRunner(int threads, int max_queue);
  // Stops accepting, runs what is queued, joins the workers.
  ~JobRunner();
  JobRunner(const JobRunner&) = delete;
  JobRunner& operator=(const JobRunner&) = delete;

  // Queues `task`. RESOURCE_EXHAUSTED when `max_queue` tasks already wait and no worker is
  // idle; UNAVAILABLE after StopAccepting().
  absl::Status Submit(std::function<void()> task);
  // Refuses new tasks from now on (server shutdown).
  void StopAccepting();
  // Waits until no task is queued or running, up to `timeout`; true when idle.
  bool WaitIdle(absl::Duration timeout);

  // True when Submit would accept a task now.
  bool HasRoom() const;
  int threads() const { return static_cast<int>(workers_.size()); }
  int queued() const;
  int running() const;

 private:
  void WorkerLoop();

  const int max_queue_;
  mutable std::mutex mu_;
  std::condition_variable work_cv_;
  std::condition_variable idle_cv_;
  std::deque<std::function<void()>> queue_;
  int running_ = 0;
  int idle_workers_ = 0;  // workers not running a task (all of them at construction)
  bool accepting_ = true;
  bool stopping_ = false;
  std::vector<std::thread> workers_;
};

}  // namespace shellsmooth::server
