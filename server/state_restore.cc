// SmoothingServiceImpl::RestoreState: reloading the state directory at start-up
// (server/state_store.h, docs/api.md "State directory").

#include "absl/strings/str_cat.h"
#include "server/byte_size.h"
#include "server/json_log.h"
#include "server/smoothing_service.h"
#include "server/status_mapping.h"

namespace shellsmooth::server {

std::vector<std::string> SmoothingServiceImpl::RestoreState() {
  std::vector<std::string> problems;
  StateStore* store = options_.state_store;
  if (store == nullptr) return problems;
  const absl::Time now = absl::Now();
  std::vector<std::shared_ptr<Job>> pending;
  int finished = 0, expired = 0;
  for (LoadedJob& loaded : store->LoadAll(&problems)) {
    const StoredJob& stored = loaded.job;
    auto job = std::make_shared<Job>(stored.name, stored.tenant, stored.label, stored.result_format,
                                     stored.created_unix_s);
    if (loaded.outcome.has_value() && !loaded.outcome->ok()) {
      // A corrupt outcome is never served: the job runs again from its input.
      problems.push_back(
          absl::StrCat(loaded.outcome->status().message(), " (job ", stored.name, " runs again)"));
      loaded.outcome.reset();
    }
    if (loaded.outcome.has_value()) {
      StoredOutcome& outcome = **loaded.outcome;
      const absl::Time finished_at = absl::UnixEpoch() + absl::Seconds(outcome.finished_unix_s);
      if (now - finished_at > options_.result_ttl) {
        store->Remove(stored.name);
        ++expired;
        continue;
      }
      const int64_t bytes = static_cast<int64_t>(outcome.result.size());
      absl::StatusOr<MemoryBudget::Reservation> memory = budget_.Reserve(
          MemoryUse::kResult, stored.tenant, bytes,
          absl::StrCat("the stored result of job ", stored.name, " (", FormatBytes(bytes), ")"));
      if (!memory.ok()) {
        // The result budget applies to what is on disk: what does not fit is dropped.
        problems.push_back(
            absl::StrCat("job ", stored.name, " dropped at start-up: ", memory.status().message()));
        store->Remove(stored.name);
        continue;
      }
      job->RestoreFinished(outcome.state, outcome.error, std::move(outcome.report),
                           std::move(outcome.result), finished_at, std::move(*memory));
      jobs_.Adopt(job);
      ++finished;
      continue;
    }
    jobs_.Adopt(job);
    pending.push_back(job);
  }
  LogEvent("state_restored", {{"dir", store->dir().string()},
                              {"finished", finished},
                              {"queued", static_cast<int64_t>(pending.size())},
                              {"expired", expired},
                              {"problems", static_cast<int64_t>(problems.size())}});
  // Decoding the stored inputs and waiting for room in the queue happen in the background, so
  // the server serves (health, finished results) at once.
  restore_thread_ = std::thread([this, store, pending] {
    for (const std::shared_ptr<Job>& job : pending) {
      if (job->done()) continue;  // cancelled while waiting here (its outcome is stored)
      absl::StatusOr<Upload> upload = store->LoadUpload(job->name());
      absl::StatusOr<JobInput> input = absl::UnknownError("not decoded");
      for (int attempt = 0;; ++attempt) {
        if (!upload.ok()) {
          input = upload.status();
          break;
        }
        Upload copy = *upload;
        input = MakeJobInput(nullptr, std::move(copy),
                             budget_.Empty(MemoryUse::kUpload, job->tenant()), job->tenant());
        // Busy decoders or memory: wait and try again (the job stays queued meanwhile).
        if (input.ok() || !IsServerBusy(input.status()) || attempt >= 600) break;
        if (absl::IsUnavailable(jobs_.CheckAdmission(job->tenant()))) {
          return;  // shutting down: the rest stays queued on disk
        }
        absl::SleepFor(absl::Milliseconds(100));
      }
      if (!input.ok()) {
        if (absl::IsUnavailable(input.status())) return;  // shutting down
        job->Fail(absl::Status(input.status().code(),
                               absl::StrCat("after a restart the stored input of job ", job->name(),
                                            " could not be used: ", input.status().message())));
        continue;
      }
      jobs_.Resubmit(job, std::move(*input));
    }
  });
  return problems;
}

}  // namespace shellsmooth::server
