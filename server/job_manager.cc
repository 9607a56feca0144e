#include "server/job_manager.h"

#include <chrono>
#include <exception>
#include <future>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "proto/convert/smoothing_convert.h"
#include "server/result_encoding.h"

namespace shellsmooth::server {
namespace {

double SecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

JobManager::JobManager(JobRunner* runner, GeometryCache* cache, JobManagerOptions options)
    : runner_(runner), cache_(cache), options_(options) {}

absl::StatusOr<std::shared_ptr<Job>> JobManager::Start(JobInput input, bool listed) {
  std::shared_ptr<Job> job;
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (!accepting_) return absl::UnavailableError("server is shutting down; not accepting jobs");
    SweepLocked(absl::Now());
    job = std::make_shared<Job>(absl::StrFormat("jobs/%08d", next_id_++), input.label,
                                input.result_format);
  }
  auto shared_input = std::make_shared<JobInput>(std::move(input));
  GeometryCache* cache = cache_;
  absl::Status queued = runner_->Submit([job, shared_input, cache] {
    // Broken invariants throw; they are caught once here and become INTERNAL.
    try {
      Run(*job, *shared_input, *cache);
    } catch (const std::exception& e) {
      job->Fail(absl::InternalError(absl::StrCat("internal error in job ", job->name(), ": ",
                                                 e.what())));
    } catch (...) {
      job->Fail(absl::InternalError(absl::StrCat("internal error in job ", job->name())));
    }
    // Free the inputs as soon as the job is done (results are retained, uploads are not).
    *shared_input = JobInput();
  });
  if (!queued.ok()) return queued;
  {
    std::lock_guard<std::mutex> lock(mu_);
    (listed ? listed_ : unlisted_)[job->name()] = job;
  }
  ++jobs_started_;
  return job;
}

void JobManager::Run(Job& job, JobInput& input, GeometryCache& cache) {
  // A job cancelled while queued is already finished (CANCELLED): skip it.
  if (!job.MarkRunning()) return;
  std::shared_ptr<const PreparedGeometry> geometry = input.prepared;
  double t_init = 0.0;
  if (geometry == nullptr) {
    if (!input.brep.has_value()) {
      job.Fail(absl::InternalError("job without geometry"));
      return;
    }
    const auto start = std::chrono::steady_clock::now();
    absl::StatusOr<std::shared_ptr<const PreparedGeometry>> prepared =
        PrepareGeometry(std::move(*input.brep), {}, job.cancel_token());
    if (!prepared.ok()) {
      job.Fail(prepared.status());
      return;
    }
    t_init = SecondsSince(start);
    geometry = *prepared;
    if (!input.geometry_hash.empty()) {
      cache.Insert(input.geometry_hash, geometry,
                   EstimateGeometryBytes(*geometry, input.geometry_content_bytes));
    }
  }
  auto sink = [&job](const ProgressEvent& event) {
    v1::Progress progress;
    ToProto(event, &progress);
    job.AddProgress(progress);
  };
  absl::StatusOr<SmoothResult> result =
      SmoothMesh(input.mesh, geometry, input.options, sink, job.cancel_token(), t_init);
  if (!result.ok()) {
    job.Fail(result.status());
    return;
  }
  if (job.cancel_token()->IsCancelled()) {
    job.Fail(absl::CancelledError(absl::StrCat("job ", job.name(), " was cancelled")));
    return;
  }
  absl::StatusOr<std::string> bytes = EncodeResultMesh(
      result->mesh, job.result_format(), &geometry->brep, input.options.thresholds);
  if (!bytes.ok()) {
    job.Fail(bytes.status());
    return;
  }
  v1::SmoothingReport report;
  ToProto(*result, input.options, &report);
  job.Succeed(std::move(report), std::move(*bytes));
}

absl::StatusOr<JobManager::PreparedEntry> JobManager::PrepareCached(
    const std::string& hash, Brep brep, int64_t content_bytes,
    const std::function<bool()>& caller_cancelled) {
  if (auto hit = cache_->Find(hash); hit != nullptr) return PreparedEntry{hit, true, 0.0};
  auto promise = std::make_shared<std::promise<absl::StatusOr<PreparedEntry>>>();
  std::future<absl::StatusOr<PreparedEntry>> future = promise->get_future();
  auto shared_brep = std::make_shared<Brep>(std::move(brep));
  auto cancel = std::make_shared<CancellationToken>();
  GeometryCache* cache = cache_;
  absl::Status queued = runner_->Submit([=] {
    try {
      const auto start = std::chrono::steady_clock::now();
      auto prepared = PrepareGeometry(std::move(*shared_brep), {}, cancel.get());
      if (!prepared.ok()) {
        promise->set_value(prepared.status());
        return;
      }
      const double t_init = SecondsSince(start);
      cache->Insert(hash, *prepared, EstimateGeometryBytes(**prepared, content_bytes));
      promise->set_value(PreparedEntry{*prepared, false, t_init});
    } catch (const std::exception& e) {
      promise->set_value(absl::InternalError(
          absl::StrCat("internal error initialising geometry ", hash, ": ", e.what())));
    }
  });
  if (!queued.ok()) return queued;
  while (future.wait_for(std::chrono::milliseconds(50)) != std::future_status::ready) {
    if (caller_cancelled()) cancel->Cancel();
  }
  return future.get();
}

absl::StatusOr<std::shared_ptr<Job>> JobManager::Find(const std::string& name) {
  std::lock_guard<std::mutex> lock(mu_);
  SweepLocked(absl::Now());
  auto it = listed_.find(name);
  if (it == listed_.end()) {
    return absl::NotFoundError(absl::StrCat(
        "job '", name, "' not found (unknown name, deleted, or expired after the result TTL)"));
  }
  return it->second;
}

std::vector<v1::Job> JobManager::List(int page_size, const std::string& page_token,
                                      std::string* next_page_token) {
  std::lock_guard<std::mutex> lock(mu_);
  SweepLocked(absl::Now());
  if (page_size <= 0 || page_size > 1000) page_size = 100;
  std::vector<v1::Job> out;
  next_page_token->clear();
  auto it = page_token.empty() ? listed_.begin() : listed_.upper_bound(page_token);
  for (; it != listed_.end(); ++it) {
    if (static_cast<int>(out.size()) == page_size) {
      *next_page_token = out.back().name();
      break;
    }
    out.push_back(it->second->Snapshot());
  }
  return out;
}

absl::Status JobManager::Delete(const std::string& name) {
  std::shared_ptr<Job> job;
  {
    std::lock_guard<std::mutex> lock(mu_);
    auto it = listed_.find(name);
    if (it == listed_.end()) {
      return absl::NotFoundError(absl::StrCat("job '", name, "' not found"));
    }
    job = it->second;
    listed_.erase(it);
  }
  job->RequestCancel();
  return absl::OkStatus();
}

void JobManager::Forget(const std::string& name) {
  std::lock_guard<std::mutex> lock(mu_);
  unlisted_.erase(name);
}

void JobManager::StopAccepting() {
  std::lock_guard<std::mutex> lock(mu_);
  accepting_ = false;
}

void JobManager::CancelAll() {
  std::lock_guard<std::mutex> lock(mu_);
  for (auto& [name, job] : listed_) job->RequestCancel();
  for (auto& [name, job] : unlisted_) job->RequestCancel();
}

int64_t JobManager::retained_bytes() const {
  std::lock_guard<std::mutex> lock(mu_);
  int64_t total = 0;
  for (const auto& [name, job] : listed_) total += job->result_bytes();
  return total;
}

void JobManager::SweepLocked(absl::Time now) {
  int64_t retained = 0;
  for (auto it = listed_.begin(); it != listed_.end();) {
    const absl::Time finished = it->second->finished_at();
    if (finished != absl::InfiniteFuture() && now - finished > options_.result_ttl) {
      it = listed_.erase(it);
    } else {
      retained += it->second->result_bytes();
      ++it;
    }
  }
  // Over budget: drop finished jobs, oldest (lowest name) first.
  for (auto it = listed_.begin(); it != listed_.end() && retained > options_.max_retained_bytes;) {
    if (it->second->done()) {
      retained -= it->second->result_bytes();
      it = listed_.erase(it);
    } else {
      ++it;
    }
  }
}

}  // namespace shellsmooth::server
