// shellsmooth.v1.SmoothingService (docs/api.md, service.proto). Each handler converts and
// validates its request, registers a job with the JobManager (which hands it to the bounded
// JobRunner) and streams what the job produces; statuses are mapped in status_mapping.cc only.
// Cancellation: a client that cancels, disconnects or passes its deadline during Smooth cancels
// the job (the core polls the job's token); SubmitJob jobs outlive their call.
#pragma once

#include <cstdint>
#include <string>

#include "absl/time/time.h"
#include "server/geometry_cache.h"
#include "server/job_manager.h"
#include "server/job_runner.h"
#include "shellsmooth/v1/service.grpc.pb.h"

namespace shellsmooth::server {

struct ServiceOptions {
  int threads = 2;                                      // job workers
  int max_queue = 16;                                   // jobs waiting beyond the workers
  int64_t max_upload_bytes = int64_t{1} << 30;          // per upload (geometry + mesh)
  absl::Duration result_ttl = absl::Hours(1);           // finished jobs kept this long
  int64_t max_retained_bytes = int64_t{1} << 30;        // finished results kept up to this
  int64_t geometry_cache_bytes = int64_t{2} << 30;      // initialised geometries (LRU)
  std::string auth_token;                               // empty: no token required
};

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
  // Report only. The evaluation runs on the bounded job pool (RESOURCE_EXHAUSTED when it is
  // full, UNAVAILABLE while shutting down); a client that goes away gets CANCELLED at once, the
  // running evaluation finishes on its worker and its result is dropped.
  grpc::Status EvaluateQuality(grpc::ServerContext* context,
                               grpc::ServerReader<v1::EvaluateQualityRequest>* reader,
                               v1::EvaluateQualityResponse* response) override;

  // Shutdown (SIGTERM): refuse new jobs, wait for running ones up to `grace`, then cancel
  // what is left. Returns true when every job finished within the grace period.
  bool DrainJobs(absl::Duration grace);

  GeometryCacheStats cache_stats() const { return cache_.stats(); }
  JobManager& jobs() { return jobs_; }
  // The bounded pool that runs jobs, geometry initialisation and quality evaluations.
  JobRunner& runner() { return runner_; }

 private:
  const ServiceOptions options_;
  // Declaration order = destruction order reversed: jobs, then the runner (drains its tasks,
  // which use the cache), then the cache.
  GeometryCache cache_;
  JobRunner runner_;
  JobManager jobs_;
};

}  // namespace shellsmooth::server
