#include "server/smoothing_service.h"

#include <algorithm>
#include <chrono>
#include <exception>
#include <future>
#include <optional>
#include <string_view>
#include <vector>

#include "absl/cleanup/cleanup.h"
#include "absl/strings/str_cat.h"
#include "core/common/status_macros.h"
#include "core/mesh/mesh_builder.h"
#include "core/quality/quality_report.h"
#include "proto/convert/quality_convert.h"
#include "proto/convert/smoothing_convert.h"
#include "server/auth.h"
#include "server/status_mapping.h"
#include "server/upload.h"

namespace shellsmooth::server {
namespace {

constexpr absl::Duration kPollInterval = absl::Milliseconds(50);

// Reads every part of an upload stream. CANCELLED when the client went away before
// half-closing (disconnect, cancel, deadline).
template <typename Request, typename Stream>
absl::StatusOr<Upload> ReadUpload(grpc::ServerContext* context, Stream* stream,
                                  int64_t max_bytes, bool require_spec) {
  UploadAssembler assembler(max_bytes);
  Request request;
  while (stream->Read(&request)) {
    RETURN_IF_ERROR(assembler.Add(request.upload(), require_spec));
  }
  if (context->IsCancelled()) {
    return absl::CancelledError("the client cancelled or disconnected during the upload");
  }
  return assembler.Finish();
}

absl::StatusOr<JobInput> MakeJobInput(Upload upload, GeometryCache& cache) {
  if (!upload.has_spec) {
    return absl::InvalidArgumentError("the upload has no spec (send an UploadSpec first)");
  }
  JobInput input;
  input.label = upload.spec.label();
  ASSIGN_OR_RETURN(input.options, FromProto(upload.spec.options()));
  if (!v1::FileFormat_IsValid(upload.spec.result_format())) {
    return absl::InvalidArgumentError(
        absl::StrCat("spec.result_format: unknown format ", upload.spec.result_format()));
  }
  input.result_format = ResultFormat(upload.spec.result_format(), upload.mesh);
  ASSIGN_OR_RETURN(input.mesh, DecodeMesh(upload.mesh));
  const std::string& named = upload.spec.geometry_hash();
  if (!named.empty()) {
    if (upload.geometry.kind != UploadPayload::Kind::kNone) {
      return absl::InvalidArgumentError(
          "spec.geometry_hash and geometry chunks are both given; send one of them");
    }
    input.prepared = cache.Find(named);
    if (input.prepared == nullptr) {
      return absl::NotFoundError(absl::StrCat(
          "geometry ", named, " is not in the server's cache (upload it with UploadGeometry)"));
    }
    input.geometry_hash = named;
  } else {
    input.geometry_hash = upload.geometry.content_hash;
    input.geometry_content_bytes = upload.geometry.size;
    if (upload.geometry.kind != UploadPayload::Kind::kNone) {
      input.prepared = cache.Find(input.geometry_hash);
    }
    if (input.prepared == nullptr) {
      ASSIGN_OR_RETURN(Brep brep, DecodeGeometry(upload.geometry));
      input.brep = std::move(brep);
    }
  }
  const Brep& brep = input.prepared != nullptr ? input.prepared->brep : *input.brep;
  RETURN_IF_ERROR(CheckMeshAgainstBrep(input.mesh, brep));
  return input;
}

v1::SmoothEvent ReportEvent(const v1::SmoothingReport& report) {
  v1::SmoothEvent event;
  *event.mutable_report() = report;
  return event;
}

// Writes the report event and the result chunks through `write(event)`; false when a write
// failed (client gone).
template <typename WriteFn>
bool WriteResult(const Job& job, const WriteFn& write) {
  if (!write(ReportEvent(job.report()))) return false;
  const std::string& bytes = *job.result();
  for (size_t offset = 0; offset < bytes.size(); offset += kResultChunkBytes) {
    v1::SmoothEvent event;
    v1::DataChunk* chunk = event.mutable_result();
    chunk->set_file_bytes(bytes.substr(offset, kResultChunkBytes));
    if (offset == 0) chunk->set_format(job.result_format());
    if (!write(event)) return false;
  }
  return true;
}

}  // namespace

SmoothingServiceImpl::SmoothingServiceImpl(const ServiceOptions& options)
    : options_(options),
      cache_(options.geometry_cache_bytes),
      runner_(options.threads, options.max_queue),
      jobs_(&runner_, &cache_, JobManagerOptions{options.result_ttl, options.max_retained_bytes}) {}

SmoothingServiceImpl::~SmoothingServiceImpl() {
  jobs_.StopAccepting();
  runner_.StopAccepting();
  jobs_.CancelAll();
}

bool SmoothingServiceImpl::DrainJobs(absl::Duration grace) {
  jobs_.StopAccepting();
  runner_.StopAccepting();
  const bool idle = runner_.WaitIdle(grace);
  if (!idle) {
    jobs_.CancelAll();
    runner_.WaitIdle(absl::Seconds(30));
  }
  return idle;
}

grpc::Status SmoothingServiceImpl::Smooth(
    grpc::ServerContext* context,
    grpc::ServerReaderWriter<v1::SmoothResponse, v1::SmoothRequest>* stream) {
  if (absl::Status s = CheckBearerToken(*context, options_.auth_token); !s.ok()) {
    return ToGrpcStatus(s);
  }
  absl::StatusOr<Upload> upload = ReadUpload<v1::SmoothRequest>(
      context, stream, options_.max_upload_bytes, /*require_spec=*/true);
  if (!upload.ok()) return ToGrpcStatus(upload.status());
  absl::StatusOr<JobInput> input = MakeJobInput(std::move(*upload), cache_);
  if (!input.ok()) return ToGrpcStatus(input.status());
  absl::StatusOr<std::shared_ptr<Job>> started = jobs_.Start(std::move(*input), /*listed=*/false);
  if (!started.ok()) return ToGrpcStatus(started.status());
  std::shared_ptr<Job> job = *started;
  absl::Cleanup forget = [this, &job] { jobs_.Forget(job->name()); };

  auto write = [stream](const v1::SmoothEvent& event) {
    v1::SmoothResponse response;
    *response.mutable_event() = event;
    return stream->Write(response);
  };
  v1::SmoothEvent accepted;
  *accepted.mutable_accepted() = job->Snapshot();
  bool connected = write(accepted);
  size_t next = 0;
  bool done = false;
  while (connected && !done) {
    std::vector<v1::Progress> events;
    done = job->WaitProgress(&next, &events, kPollInterval);
    for (const v1::Progress& progress : events) {
      v1::SmoothEvent event;
      *event.mutable_progress() = progress;
      if (!write(event)) {
        connected = false;
        break;
      }
    }
    if (context->IsCancelled()) connected = false;
  }
  if (!connected) {
    job->RequestCancel();
    return ToGrpcStatus(absl::CancelledError(
        absl::StrCat("the client cancelled or disconnected; job ", job->name(), " cancelled")));
  }
  if (absl::Status error = job->error(); !error.ok()) return ToGrpcStatus(error);
  if (!WriteResult(*job, write)) {
    return ToGrpcStatus(absl::CancelledError("the client disconnected during the result"));
  }
  return grpc::Status::OK;
}

grpc::Status SmoothingServiceImpl::SubmitJob(grpc::ServerContext* context,
                                             grpc::ServerReader<v1::SubmitJobRequest>* reader,
                                             v1::SubmitJobResponse* response) {
  if (absl::Status s = CheckBearerToken(*context, options_.auth_token); !s.ok()) {
    return ToGrpcStatus(s);
  }
  absl::StatusOr<Upload> upload = ReadUpload<v1::SubmitJobRequest>(
      context, reader, options_.max_upload_bytes, /*require_spec=*/true);
  if (!upload.ok()) return ToGrpcStatus(upload.status());
  absl::StatusOr<JobInput> input = MakeJobInput(std::move(*upload), cache_);
  if (!input.ok()) return ToGrpcStatus(input.status());
  absl::StatusOr<std::shared_ptr<Job>> job = jobs_.Start(std::move(*input), /*listed=*/true);
  if (!job.ok()) return ToGrpcStatus(job.status());
  *response->mutable_job() = (*job)->Snapshot();
  return grpc::Status::OK;
}

grpc::Status SmoothingServiceImpl::WatchJob(grpc::ServerContext* context,
                                            const v1::WatchJobRequest* request,
                                            grpc::ServerWriter<v1::WatchJobResponse>* writer) {
  if (absl::Status s = CheckBearerToken(*context, options_.auth_token); !s.ok()) {
    return ToGrpcStatus(s);
  }
  absl::StatusOr<std::shared_ptr<Job>> found = jobs_.Find(request->name());
  if (!found.ok()) return ToGrpcStatus(found.status());
  const Job& job = **found;
  size_t next = 0;
  bool done = false;
  while (!done) {
    std::vector<v1::Progress> events;
    done = job.WaitProgress(&next, &events, kPollInterval);
    for (const v1::Progress& progress : events) {
      v1::WatchJobResponse response;
      *response.mutable_event()->mutable_progress() = progress;
      if (!writer->Write(response)) {
        return ToGrpcStatus(absl::CancelledError("the watcher disconnected"));
      }
    }
    if (context->IsCancelled()) {
      return ToGrpcStatus(absl::CancelledError("the watcher cancelled"));
    }
  }
  if (absl::Status error = job.error(); !error.ok()) return ToGrpcStatus(error);
  v1::WatchJobResponse response;
  *response.mutable_event() = ReportEvent(job.report());
  writer->Write(response);
  return grpc::Status::OK;
}

grpc::Status SmoothingServiceImpl::GetResult(grpc::ServerContext* context,
                                             const v1::GetResultRequest* request,
                                             grpc::ServerWriter<v1::GetResultResponse>* writer) {
  if (absl::Status s = CheckBearerToken(*context, options_.auth_token); !s.ok()) {
    return ToGrpcStatus(s);
  }
  absl::StatusOr<std::shared_ptr<Job>> found = jobs_.Find(request->name());
  if (!found.ok()) return ToGrpcStatus(found.status());
  const Job& job = **found;
  if (!job.done()) {
    return ToGrpcStatus(absl::FailedPreconditionError(absl::StrCat(
        "job ", job.name(), " has not finished yet (watch it with WatchJob, or retry)")));
  }
  if (absl::Status error = job.error(); !error.ok()) return ToGrpcStatus(error);
  const bool complete = WriteResult(job, [writer](const v1::SmoothEvent& event) {
    v1::GetResultResponse response;
    *response.mutable_event() = event;
    return writer->Write(response);
  });
  if (!complete) return ToGrpcStatus(absl::CancelledError("the client disconnected"));
  return grpc::Status::OK;
}

grpc::Status SmoothingServiceImpl::CancelJob(grpc::ServerContext* context,
                                             const v1::CancelJobRequest* request,
                                             v1::CancelJobResponse* response) {
  if (absl::Status s = CheckBearerToken(*context, options_.auth_token); !s.ok()) {
    return ToGrpcStatus(s);
  }
  absl::StatusOr<std::shared_ptr<Job>> found = jobs_.Find(request->name());
  if (!found.ok()) return ToGrpcStatus(found.status());
  (*found)->RequestCancel();
  *response->mutable_job() = (*found)->Snapshot();
  return grpc::Status::OK;
}

grpc::Status SmoothingServiceImpl::GetJob(grpc::ServerContext* context,
                                          const v1::GetJobRequest* request,
                                          v1::GetJobResponse* response) {
  if (absl::Status s = CheckBearerToken(*context, options_.auth_token); !s.ok()) {
    return ToGrpcStatus(s);
  }
  absl::StatusOr<std::shared_ptr<Job>> found = jobs_.Find(request->name());
  if (!found.ok()) return ToGrpcStatus(found.status());
  *response->mutable_job() = (*found)->Snapshot();
  return grpc::Status::OK;
}

grpc::Status SmoothingServiceImpl::ListJobs(grpc::ServerContext* context,
                                            const v1::ListJobsRequest* request,
                                            v1::ListJobsResponse* response) {
  if (absl::Status s = CheckBearerToken(*context, options_.auth_token); !s.ok()) {
    return ToGrpcStatus(s);
  }
  if (request->page_size() < 0) {
    return ToGrpcStatus(absl::InvalidArgumentError("page_size must not be negative"));
  }
  std::string next;
  for (v1::Job& job : jobs_.List(request->page_size(), request->page_token(), &next)) {
    *response->add_jobs() = std::move(job);
  }
  response->set_next_page_token(next);
  return grpc::Status::OK;
}

grpc::Status SmoothingServiceImpl::DeleteJob(grpc::ServerContext* context,
                                             const v1::DeleteJobRequest* request,
                                             v1::DeleteJobResponse* /*response*/) {
  if (absl::Status s = CheckBearerToken(*context, options_.auth_token); !s.ok()) {
    return ToGrpcStatus(s);
  }
  return ToGrpcStatus(jobs_.Delete(request->name()));
}

grpc::Status SmoothingServiceImpl::UploadGeometry(
    grpc::ServerContext* context, grpc::ServerReader<v1::UploadGeometryRequest>* reader,
    v1::UploadGeometryResponse* response) {
  if (absl::Status s = CheckBearerToken(*context, options_.auth_token); !s.ok()) {
    return ToGrpcStatus(s);
  }
  absl::StatusOr<Upload> upload = ReadUpload<v1::UploadGeometryRequest>(
      context, reader, options_.max_upload_bytes, /*require_spec=*/false);
  if (!upload.ok()) return ToGrpcStatus(upload.status());
  if (upload->mesh.kind != UploadPayload::Kind::kNone) {
    return ToGrpcStatus(absl::InvalidArgumentError(
        "UploadGeometry takes geometry chunks only (got mesh chunks)"));
  }
  if (upload->geometry.kind == UploadPayload::Kind::kNone) {
    return ToGrpcStatus(absl::InvalidArgumentError("the upload has no geometry chunks"));
  }
  const std::string hash = upload->geometry.content_hash;
  response->set_geometry_hash(hash);
  if (cache_.Find(hash) != nullptr) {
    response->set_cached(true);
    return grpc::Status::OK;
  }
  absl::StatusOr<Brep> brep = DecodeGeometry(upload->geometry);
  if (!brep.ok()) return ToGrpcStatus(brep.status());
  absl::StatusOr<JobManager::PreparedEntry> entry = jobs_.PrepareCached(
      hash, std::move(*brep), upload->geometry.size, [context] { return context->IsCancelled(); });
  if (!entry.ok()) return ToGrpcStatus(entry.status());
  response->set_cached(entry->cached);
  response->set_t_init(entry->t_init);
  return grpc::Status::OK;
}

grpc::Status SmoothingServiceImpl::EvaluateQuality(
    grpc::ServerContext* context, grpc::ServerReader<v1::EvaluateQualityRequest>* reader,
    v1::EvaluateQualityResponse* response) {
  if (absl::Status s = CheckBearerToken(*context, options_.auth_token); !s.ok()) {
    return ToGrpcStatus(s);
  }
  absl::StatusOr<Upload> upload = ReadUpload<v1::EvaluateQualityRequest>(
      context, reader, options_.max_upload_bytes, /*require_spec=*/false);
  if (!upload.ok()) return ToGrpcStatus(upload.status());
  quality::Thresholds thresholds;
  if (upload->has_spec) {
    absl::StatusOr<SmoothOptions> options = FromProto(upload->spec.options());
    if (!options.ok()) return ToGrpcStatus(options.status());
    thresholds = options->thresholds;
  }
  absl::StatusOr<ShellMesh> mesh = DecodeMesh(upload->mesh);
  if (!mesh.ok()) return ToGrpcStatus(mesh.status());
  // Optional geometry: named by hash (cache) or sent as chunks. The task owns everything it
  // reads (shared), so it may outlive a handler whose client went away.
  struct Evaluation {
    ShellMesh mesh;
    std::shared_ptr<const PreparedGeometry> prepared;
    std::optional<Brep> brep;
    quality::Thresholds thresholds;
    std::promise<absl::StatusOr<quality::MeshQuality>> done;
  };
  auto work = std::make_shared<Evaluation>();
  work->mesh = std::move(*mesh);
  work->thresholds = thresholds;
  if (!upload->spec.geometry_hash().empty()) {
    work->prepared = cache_.Find(upload->spec.geometry_hash());
    if (work->prepared == nullptr) {
      return ToGrpcStatus(absl::NotFoundError(
          absl::StrCat("geometry ", upload->spec.geometry_hash(), " is not in the cache")));
    }
  } else if (upload->geometry.kind != UploadPayload::Kind::kNone) {
    absl::StatusOr<Brep> decoded = DecodeGeometry(upload->geometry);
    if (!decoded.ok()) return ToGrpcStatus(decoded.status());
    work->brep = std::move(*decoded);
  }
  std::future<absl::StatusOr<quality::MeshQuality>> future = work->done.get_future();
  // On the bounded pool like the jobs: a full pool answers RESOURCE_EXHAUSTED.
  absl::Status queued = runner_.Submit([work] {
    const Brep* geometry = work->prepared != nullptr ? &work->prepared->brep
                           : work->brep.has_value()  ? &*work->brep
                                                     : nullptr;
    try {
      work->done.set_value(quality::EvaluateMesh(work->mesh, geometry, work->thresholds));
    } catch (const std::exception& e) {
      work->done.set_value(
          absl::InternalError(absl::StrCat("internal error evaluating quality: ", e.what())));
    }
  });
  if (!queued.ok()) return ToGrpcStatus(queued);
  while (future.wait_for(std::chrono::milliseconds(50)) != std::future_status::ready) {
    // The evaluation cannot be interrupted; the handler stops waiting and the task's result
    // is dropped when it finishes.
    if (context->IsCancelled()) {
      return ToGrpcStatus(absl::CancelledError("the client cancelled during the evaluation"));
    }
  }
  absl::StatusOr<quality::MeshQuality> evaluated = future.get();
  if (!evaluated.ok()) return ToGrpcStatus(evaluated.status());
  ToProto(evaluated->report, response->mutable_report());
  return grpc::Status::OK;
}

}  // namespace shellsmooth::server
