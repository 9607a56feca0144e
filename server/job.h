// One smoothing job: its state machine (queued → running → succeeded / failed / cancelled),
// the history of progress events (replayed to late watchers), the cancellation token the core
// polls, and the finished report and result bytes. Thread-safe: the worker writes, any number of
// RPC handlers read and wait.
#pragma once

#include <condition_variable>
#include <cstdint>
#include <functional>
#include <mutex>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/time/time.h"
#include "core/common/cancellation.h"
#include "server/memory_budget.h"
#include "shellsmooth/v1/service.pb.h"

namespace shellsmooth::server {

// How a job ended, as handed to its finish hook (the references live for the hook's call).
struct JobOutcome {
  v1::JobState state;           // SUCCEEDED, FAILED or CANCELLED
  const absl::Status& error;    // OK when SUCCEEDED
  absl::Time finished_at;
  const v1::SmoothingReport& report;  // SUCCEEDED; empty otherwise
  const std::string& result;          // SUCCEEDED: the result mesh file bytes; empty otherwise
};

class Job {
 public:
  // Called once with the job's outcome, on the thread that ends the job, before the end becomes
  // visible (state(), done(), WaitDone, watchers): whoever sees a job finished may rely on what
  // the hook did (the state directory has the outcome on disk). Set before the job is shared.
  using FinishHook = std::function<void(const std::string& name, const JobOutcome& outcome)>;
  void SetFinishHook(FinishHook hook) { finish_hook_ = std::move(hook); }

  Job(std::string name, std::string tenant, std::string label, v1::FileFormat result_format);
  // A job reloaded from the state directory: its original creation time (UNIX seconds).
  Job(std::string name, std::string tenant, std::string label, v1::FileFormat result_format,
      double created_unix_s);

  const std::string& name() const { return name_; }
  // The tenant that submitted the job (the only one that sees it).
  const std::string& tenant() const { return tenant_; }
  v1::FileFormat result_format() const { return result_format_; }
  const CancellationToken* cancel_token() const { return &cancel_; }

  // Memory held for the job while it is queued or running (model + working estimate), and for
  // its result (booked at acceptance, resized to the result when it succeeds). Released when
  // the job finishes / is destroyed.
  void HoldMemory(MemoryBudget::Reservation work, MemoryBudget::Reservation result);
  // The result's reservation to fit the actual result; an error (the job must fail) when it
  // cannot grow.
  absl::Status FitResult(int64_t bytes);
  // After the run (or the skip of a cancelled queued job), once its inputs are freed.
  void ReleaseWorkMemory();

  // Run-time limit: cancels a running job; it then ends FAILED with DEADLINE_EXCEEDED naming
  // `message` instead of CANCELLED.
  void Expire(std::string message);
  // Start of the run (InfiniteFuture while queued).
  absl::Time started_at() const;
  v1::JobState state() const;

  // Watchers (WatchJob streams): false when `max` already watch (0: no limit).
  bool AddWatcher(int max);
  void RemoveWatcher();

  // Worker side. MarkRunning moves QUEUED → RUNNING and returns true; false when the job is no
  // longer queued (cancelled while waiting), in which case the worker must skip it.
  bool MarkRunning();
  void AddProgress(const v1::Progress& progress);
  // Succeed and Fail have no effect on a job that has already finished.
  void Succeed(v1::SmoothingReport report, std::string result);
  // Stores the failure; CANCELLED statuses (or a fired token) end as JOB_STATE_CANCELLED.
  void Fail(const absl::Status& status);

  // State directory: a finished job as it was stored (state SUCCEEDED with its report and
  // result, else FAILED / CANCELLED with `error`), finished at `finished`, its result held in
  // `result_memory`. Only on a job that is still queued and has not been run.
  void RestoreFinished(v1::JobState state, absl::Status error, v1::SmoothingReport report,
                       std::string result, absl::Time finished,
                       MemoryBudget::Reservation result_memory);
  const std::string& label() const { return label_; }
  double created_unix_s() const { return created_unix_s_; }

  // Client side. Sets the token; a queued job ends as JOB_STATE_CANCELLED at once (done, with a
  // CANCELLED error), a running one when the core next polls. No effect on a finished job.
  void RequestCancel();

  // Snapshot of the operation (name, state, latest progress, error).
  v1::Job Snapshot() const;
  bool done() const;
  int64_t result_bytes() const;
  absl::Time finished_at() const;
  // The error of a failed / cancelled job (OK otherwise).
  absl::Status error() const;

  // Copies progress events [*next, end) into `out`, advancing *next; waits up to `timeout`
  // when there are none and the job is not done. Returns done().
  bool WaitProgress(size_t* next, std::vector<v1::Progress>* out, absl::Duration timeout) const;
  // Waits until the job is done, up to `timeout`; returns done().
  bool WaitDone(absl::Duration timeout) const;

  // Finished report and result (valid once done() with SUCCEEDED; empty otherwise).
  v1::SmoothingReport report() const;
  // The result bytes are immutable once set; the pointer stays valid while the Job lives.
  const std::string* result() const;

 private:
  // Publishes the end (after the finish hook) once Succeed / Fail / RequestCancel has claimed it.
  void Finish(v1::JobState state, absl::Status error, v1::SmoothingReport report,
              std::string result);

  const std::string name_;
  const std::string tenant_;
  const std::string label_;
  const v1::FileFormat result_format_;
  const double created_unix_s_;
  CancellationToken cancel_;
  FinishHook finish_hook_;

  mutable std::mutex mu_;
  mutable std::condition_variable cv_;
  v1::JobState state_ = v1::JOB_STATE_QUEUED;
  std::vector<v1::Progress> history_;
  absl::Status error_;
  v1::SmoothingReport report_;
  std::string result_;
  absl::Time finished_at_ = absl::InfiniteFuture();
  bool finishing_ = false;  // the end is claimed (its hook may be running); state_ not yet final
  absl::Time started_at_ = absl::InfiniteFuture();
  std::string expired_;  // non-empty: the run-time limit cancelled the job
  int watchers_ = 0;
  MemoryBudget::Reservation work_memory_;
  MemoryBudget::Reservation result_memory_;
};

}  // namespace shellsmooth::server
