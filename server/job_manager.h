// Registry and execution of smoothing jobs: registers a job, hands it to the bounded runner,
// runs it there (geometry from the cache or initialised and cached, SmoothMesh with the job's
// progress sink and cancellation token, result encoding), and keeps finished jobs by TTL and a
// memory budget (oldest finished first). Listed jobs (SubmitJob) are visible to GetJob/ListJobs;
// unlisted ones (Smooth, stateless) only to the handler that started them.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/time/time.h"
#include "core/brep/brep.h"
#include "core/geometry/prepared_geometry.h"
#include "core/mesh/shell_mesh.h"
#include "core/smooth/smoothing.h"
#include "server/geometry_cache.h"
#include "server/job.h"
#include "server/job_runner.h"

namespace shellsmooth::server {

// Everything a job needs, already converted and validated.
struct JobInput {
  std::string label;
  SmoothOptions options;
  ShellMesh mesh;
  v1::FileFormat result_format = v1::FILE_FORMAT_MSH;
  // The geometry: `prepared` (a cache hit) or `brep` to initialise and cache under `geometry_hash`.
  std::shared_ptr<const PreparedGeometry> prepared;
  std::optional<Brep> brep;
  std::string geometry_hash;
  int64_t geometry_content_bytes = 0;
};

struct JobManagerOptions {
  absl::Duration result_ttl = absl::Hours(1);  // finished jobs are dropped after this
  int64_t max_retained_bytes = int64_t{1} << 30;  // budget for finished results
};

class JobManager {
 public:
  JobManager(JobRunner* runner, GeometryCache* cache, JobManagerOptions options);

  // Registers a job and queues it. RESOURCE_EXHAUSTED when the queue is full (nothing is
  // registered), UNAVAILABLE after StopAccepting().
  absl::StatusOr<std::shared_ptr<Job>> Start(JobInput input, bool listed);
  // A listed job by name ("jobs/<id>"); NOT_FOUND naming it.
  absl::StatusOr<std::shared_ptr<Job>> Find(const std::string& name);
  // Listed jobs in creation order, starting after `page_token` (a name, "" = first).
  std::vector<v1::Job> List(int page_size, const std::string& page_token,
                            std::string* next_page_token);
  // Cancels (if running) and forgets a listed job; NOT_FOUND.
  absl::Status Delete(const std::string& name);
  // Forgets an unlisted job (its handler is done with it).
  void Forget(const std::string& name);

  // Shutdown: refuse new jobs; cancel every unfinished job.
  void StopAccepting();
  void CancelAll();

  // Initialises a geometry (or finds it in the cache) on the runner, waiting for it: for
  // UploadGeometry. Returns (prepared, was cached, t_init seconds).
  struct PreparedEntry {
    std::shared_ptr<const PreparedGeometry> geometry;
    bool cached = false;
    double t_init = 0.0;
  };
  // `caller_cancelled` is polled while waiting; when it turns true the initialisation is
  // cancelled (client gone or deadline passed).
  absl::StatusOr<PreparedEntry> PrepareCached(const std::string& hash, Brep brep,
                                              int64_t content_bytes,
                                              const std::function<bool()>& caller_cancelled);

  int64_t retained_bytes() const;
  int64_t jobs_started() const { return jobs_started_.load(); }

 private:
  // Drops finished listed jobs past their TTL or over the memory budget.
  void SweepLocked(absl::Time now);
  static void Run(Job& job, JobInput& input, GeometryCache& cache);

  JobRunner* const runner_;
  GeometryCache* const cache_;
  const JobManagerOptions options_;
  mutable std::mutex mu_;
  bool accepting_ = true;
  int64_t next_id_ = 1;
  std::map<std::string, std::shared_ptr<Job>> listed_;    // ordered by name = creation
  std::map<std::string, std::shared_ptr<Job>> unlisted_;  // running Smooth calls
  std::atomic<int64_t> jobs_started_{0};
};

}  // namespace shellsmooth::server
