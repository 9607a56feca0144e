// shellsmooth.v1.SmoothingService (docs/api.md, service.proto). Each handler authenticates the
// call (its tenant), takes a call slot, reads its upload under the idle timeout with every chunk
// reserved in the memory budget, has the upload decoded on the bounded decode pool (its peak
// reserved first), registers a job with the JobManager (which books the job's memory and result
// and hands it to the bounded JobRunner) and streams what the job produces under the write
// timeout; statuses are mapped in status_mapping.cc only. Cancellation: a client that cancels,
// disconnects or passes its deadline during Smooth cancels the job (the core polls the job's
// token); SubmitJob jobs outlive their call.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "absl/time/time.h"
#include "server/auth.h"
#include "server/call_watchdog.h"
#include "server/geometry_cache.h"
#include "server/job_manager.h"
#include "server/job_runner.h"
#include "server/memory_budget.h"
#include "server/state_store.h"
#include "server/upload.h"
#include "shellsmooth/v1/service.grpc.pb.h"

namespace shellsmooth::server {

// Negative byte sizes take their default, a fraction of memory_budget (ResolvedOptions).
struct ServiceOptions {
  int threads = 2;         // job workers
  int max_queue = 16;      // jobs waiting beyond the workers
  int decode_threads = 2;  // workers decoding uploads
  int64_t memory_budget = int64_t{1} << 30;  // what all reservations may add up to
  // The --memory-budget it was drawn from (messages; 0: memory_budget).
  int64_t configured_memory_budget = 0;
  int64_t max_upload_bytes = -1;             // per upload (geometry + mesh); default budget / 4
  absl::Duration result_ttl = absl::Hours(1);  // finished jobs kept this long
  int64_t max_retained_bytes = -1;    // finished results (and streamed ones); default budget / 4
  int64_t geometry_cache_bytes = -1;  // initialised geometries (LRU); default budget / 4
  // Share of the memory budget, of each cap and of the queue one tenant may hold when several
  // tenants call.
  double tenant_share = 0.5;
  std::string auth_token;            // one token, tenant "default" ("" = none)
  std::vector<TenantToken> tenants;  // TENANT TOKEN pairs
  bool mtls_tenants = false;         // tenant = client certificate CN (without tokens)
  std::string instance_id;           // "" = random
  absl::Duration upload_idle_timeout = absl::Seconds(30);  // no upload message for this long
  absl::Duration write_timeout = absl::Seconds(60);        // a write the client does not take
  absl::Duration max_job_time = absl::Hours(1);            // run time of one job
  int max_concurrent_calls = 64;  // streaming calls at once (uploads, watchers, results)
  int max_watchers_per_job = 8;
  // The state directory (--state-dir; null: nothing persisted). Owned by the caller; it must
  // outlive the service.
  StateStore* state_store = nullptr;
};

// `options` with every default filled in (and the instance id drawn).
ServiceOptions ResolvedOptions(ServiceOptions options);

// Size of the result chunks streamed back (well below the 4 MiB default message limit).
inline constexpr size_t kResultChunkBytes = size_t{1} << 20;

class SmoothingServiceImpl final : public v1::SmoothingService::Service {
 public:
  explicit SmoothingServiceImpl(const ServiceOptions& options);
  // Cancels unfinished jobs and waits for the workers.
  ~SmoothingServiceImpl() override;

  grpc::Status Smooth(
      grpc::ServerContext* context,
      grpc::ServerReaderWriter<v1::SmoothResponse, v1::SmoothRequest>* stream) override;
  grpc::Status SubmitJob(grpc::ServerContext* context,
                         grpc::ServerReader<v1::SubmitJobRequest>* reader,
                         v1::SubmitJobResponse* response) override;
  grpc::Status WatchJob(grpc::ServerContext* context, const v1::WatchJobRequest* request,
                        grpc::ServerWriter<v1::WatchJobResponse>* writer) override;
  grpc::Status GetResult(grpc::ServerContext* context, const v1::GetResultRequest* request,
                         grpc::ServerWriter<v1::GetResultResponse>* writer) override;
  grpc::Status CancelJob(grpc::ServerContext* context, const v1::CancelJobRequest* request,
                         v1::CancelJobResponse* response) override;
  grpc::Status GetJob(grpc::ServerContext* context, const v1::GetJobRequest* request,
                      v1::GetJobResponse* response) override;
  grpc::Status ListJobs(grpc::ServerContext* context, const v1::ListJobsRequest* request,
                        v1::ListJobsResponse* response) override;
  grpc::Status DeleteJob(grpc::ServerContext* context, const v1::DeleteJobRequest* request,
                         v1::DeleteJobResponse* response) override;
  grpc::Status UploadGeometry(grpc::ServerContext* context,
                              grpc::ServerReader<v1::UploadGeometryRequest>* reader,
                              v1::UploadGeometryResponse* response) override;
  // Report only. Decoding and evaluation run on the bounded pools (RESOURCE_EXHAUSTED when they
  // are full, UNAVAILABLE while shutting down); a client that goes away gets CANCELLED at once,
  // the running evaluation finishes on its worker and its result is dropped.
  grpc::Status EvaluateQuality(grpc::ServerContext* context,
                               grpc::ServerReader<v1::EvaluateQualityRequest>* reader,
                               v1::EvaluateQualityResponse* response) override;

  // Shutdown (SIGTERM): refuse new jobs, wait for running ones up to `grace`, then cancel
  // what is left. Returns true when every job finished within the grace period.
  // With a state directory, jobs that have not started stay queued on disk, and what still
  // runs after `grace` is cancelled without an outcome (it runs again after a restart).
  bool DrainJobs(absl::Duration grace);

  // State directory, before serving (server/state_restore.cc): finished jobs are served again
  // under their names, queued and interrupted ones are queued again (a background thread
  // decodes their stored inputs; one that cannot be used fails with the reason). Returns one
  // line per job file that could not be read.
  std::vector<std::string> RestoreState();

  const ServiceOptions& options() const { return options_; }
  GeometryCacheStats cache_stats() const { return cache_.stats(); }
  // Every metric (server/metrics.h) in the Prometheus text format: the recorded counters and
  // histograms, and gauges of the jobs by state, the memory against the budget, the cache.
  std::string MetricsText() const;
  JobManager& jobs() { return jobs_; }
  MemoryBudget& budget() { return budget_; }
  const CallWatchdog& watchdog() const { return watchdog_; }
  std::shared_ptr<const Authenticator> authenticator() const { return auth_; }
  // The bounded pool that runs jobs, geometry initialisation and quality evaluations.
  JobRunner& runner() { return runner_; }
  // The bounded pool that decodes uploads.
  JobRunner& decoder() { return decoder_; }

 private:
  class CallSlot;
  template <typename Request, typename Stream>
  absl::StatusOr<Upload> ReadUpload(grpc::ServerContext* context, Stream* stream,
                                           bool require_spec,
                                           MemoryBudget::Reservation* memory);
  // Runs `work` on the decode pool and waits for it (CANCELLED when the client goes away).
  template <typename T>
  absl::StatusOr<T> OnDecoder(grpc::ServerContext* context,
                              std::function<absl::StatusOr<T>()> work);
  absl::StatusOr<JobInput> MakeJobInput(grpc::ServerContext* context, Upload upload,
                                        MemoryBudget::Reservation upload_memory,
                                        const std::string& tenant);
  // Write with the write timeout; false when the client is gone or stopped reading.
  template <typename Writer, typename Response>
  bool TimedWrite(grpc::ServerContext* context, Writer* writer, const Response& response);

  const ServiceOptions options_;
  std::shared_ptr<const Authenticator> auth_;
  CallWatchdog watchdog_;
  // Declaration order = destruction order reversed: jobs, then the runners (drain their tasks,
  // which use the cache), then the cache, then the budget.
  MemoryBudget budget_;
  GeometryCache cache_;
  JobRunner decoder_;
  JobRunner runner_;
  JobManager jobs_;
  std::atomic<int> calls_{0};
  std::thread restore_thread_;  // feeds reloaded jobs to the runner (RestoreState)
};

}  // namespace shellsmooth::server
