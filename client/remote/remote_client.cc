#include "client/remote/remote_client.h"

#include <chrono>
#include <fstream>
#include <optional>
#include <sstream>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "core/cad/cad_format.h"
#include "core/deck/deck_reader.h"
#include "core/io/mesh_files.h"
#include "grpc/health/v1/health.grpc.pb.h"
#include "grpcpp/client_context.h"
#include "grpcpp/create_channel.h"
#include "grpcpp/security/credentials.h"

namespace shellsmooth::remote {
namespace {

}  // namespace

absl::Status FromGrpc(const grpc::Status& status) {
  if (status.ok()) return absl::OkStatus();
  absl::Status out(static_cast<absl::StatusCode>(status.error_code()), status.error_message());
  // Details (RetryInfo, ErrorInfo) become payloads under their type URLs.
  v1::RpcStatus details;
  if (!status.error_details().empty() && details.ParseFromString(status.error_details())) {
    for (const v1::AnyDetail& detail : details.details()) {
      out.SetPayload(detail.type_url(), absl::Cord(detail.value()));
    }
  }
  // gRPC's own RESOURCE_EXHAUSTED without details is transient: a server transport under
  // memory pressure resets streams ("Received RST_STREAM with error code 11", ENHANCE_YOUR_CALM)
  // and a full thread pool refuses calls. Marked busy (a RetryInfo of one second).
  if (status.error_code() == grpc::StatusCode::RESOURCE_EXHAUSTED &&
      status.error_details().empty() &&
      (absl::StrContains(status.error_message(), "RST_STREAM") ||
       absl::StrContains(status.error_message(), "Threadpool"))) {
    v1::RetryInfo retry;
    retry.mutable_retry_delay()->set_seconds(1);
    out.SetPayload("type.googleapis.com/google.rpc.RetryInfo", absl::Cord(retry.SerializeAsString()));
  }
  return out;
}

namespace {

absl::StatusOr<std::string> ReadFile(const std::string& path, const char* what) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return absl::NotFoundError(absl::StrCat(what, " ", path, ": cannot read the file"));
  std::ostringstream content;
  content << in.rdbuf();
  return content.str();
}

void PrepareContext(const RemoteOptions& options, grpc::ClientContext* context,
                    double default_deadline_s = 0) {
  if (!options.token.empty()) context->AddMetadata("authorization", "Bearer " + options.token);
  const double deadline = options.deadline_s > 0 ? options.deadline_s : default_deadline_s;
  if (deadline > 0) {
    context->set_deadline(std::chrono::system_clock::now() +
                          std::chrono::microseconds(static_cast<int64_t>(deadline * 1e6)));
  }
}

// Streams one file as DataChunk file bytes through `send(chunk)`; false when the stream broke.
template <typename SendFn>
absl::Status SendFile(const std::filesystem::path& path, v1::FileFormat format,
                      const SendFn& send, bool* broken) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return absl::NotFoundError(absl::StrCat(path.string(), ": cannot open the file"));
  std::string buffer(kUploadChunkBytes, '\0');
  bool first = true;
  while (in) {
    in.read(buffer.data(), static_cast<std::streamsize>(buffer.size()));
    const std::streamsize n = in.gcount();
    if (n <= 0 && !first) break;
    v1::DataChunk chunk;
    chunk.set_file_bytes(buffer.data(), static_cast<size_t>(n));
    if (first) chunk.set_format(format);
    first = false;
    if (!send(chunk)) {
      *broken = true;
      return absl::OkStatus();
    }
  }
  if (in.bad()) return absl::DataLossError(absl::StrCat(path.string(), ": read error"));
  return absl::OkStatus();
}

// Sends spec + geometry (unless hash) + mesh over a writer of `Request` messages.
template <typename Request, typename Writer>
absl::Status SendUpload(Writer* writer, const v1::UploadSpec& spec,
                        const std::filesystem::path& geometry, const std::filesystem::path& mesh,
                        bool* broken) {
  Request first;
  *first.mutable_upload()->mutable_spec() = spec;
  if (!writer->Write(first)) {
    *broken = true;
    return absl::OkStatus();
  }
  if (spec.geometry_hash().empty()) {
    absl::StatusOr<v1::FileFormat> format = FileFormatFromPath(geometry);
    if (!format.ok()) return format.status();
    absl::Status s = SendFile(geometry, *format, [writer](const v1::DataChunk& chunk) {
      Request request;
      *request.mutable_upload()->mutable_geometry() = chunk;
      return writer->Write(request);
    }, broken);
    if (!s.ok() || *broken) return s;
  }
  if (!mesh.empty()) {
    absl::StatusOr<v1::FileFormat> format = FileFormatFromPath(mesh);
    if (!format.ok()) return format.status();
    return SendFile(mesh, *format, [writer](const v1::DataChunk& chunk) {
      Request request;
      *request.mutable_upload()->mutable_mesh() = chunk;
      return writer->Write(request);
    }, broken);
  }
  return absl::OkStatus();
}

// Folds one event of a result stream into `outcome`.
void Collect(const v1::SmoothEvent& event, const ProgressCallback& on_progress,
             RemoteSmoothOutcome* outcome) {
  switch (event.event_case()) {
    case v1::SmoothEvent::kAccepted:
      outcome->job_name = event.accepted().name();
      break;
    case v1::SmoothEvent::kProgress:
      if (on_progress) on_progress(event.progress());
      break;
    case v1::SmoothEvent::kReport:
      outcome->report = event.report();
      break;
    case v1::SmoothEvent::kResult:
      if (event.result().format() != v1::FILE_FORMAT_UNSPECIFIED) {
        outcome->result_format = event.result().format();
      }
      outcome->result.append(event.result().file_bytes());
      break;
    case v1::SmoothEvent::EVENT_NOT_SET:
      break;
  }
}

absl::StatusOr<std::unique_ptr<v1::SmoothingService::Stub>> MakeStub(
    const RemoteOptions& options) {
  absl::StatusOr<std::shared_ptr<grpc::Channel>> channel = MakeChannel(options);
  if (!channel.ok()) return channel.status();
  return v1::SmoothingService::NewStub(*channel);
}

}  // namespace

absl::StatusOr<std::shared_ptr<grpc::Channel>> MakeChannel(const RemoteOptions& options) {
  if (options.server.empty()) {
    return absl::InvalidArgumentError("no server given (--server HOST:PORT)");
  }
  std::shared_ptr<grpc::ChannelCredentials> credentials;
  if (options.ca_cert.empty() && options.client_cert.empty() && options.client_key.empty()) {
    credentials = grpc::InsecureChannelCredentials();
  } else {
    grpc::SslCredentialsOptions ssl;
    if (!options.ca_cert.empty()) {
      absl::StatusOr<std::string> ca = ReadFile(options.ca_cert, "--ca-cert");
      if (!ca.ok()) return ca.status();
      ssl.pem_root_certs = *ca;
    }
    if (!options.client_cert.empty() || !options.client_key.empty()) {
      if (options.client_cert.empty() || options.client_key.empty()) {
        return absl::InvalidArgumentError("mutual TLS needs both --client-cert and --client-key");
      }
      absl::StatusOr<std::string> cert = ReadFile(options.client_cert, "--client-cert");
      if (!cert.ok()) return cert.status();
      absl::StatusOr<std::string> key = ReadFile(options.client_key, "--client-key");
      if (!key.ok()) return key.status();
      ssl.pem_cert_chain = *cert;
      ssl.pem_private_key = *key;
    }
    credentials = grpc::SslCredentials(ssl);
  }
  return grpc::CreateChannel(options.server, credentials);
}

absl::StatusOr<v1::FileFormat> FileFormatFromPath(const std::filesystem::path& path) {
  // A CAD extension (core/cad/cad_format.h; .gz allowed): a geometry upload of that format.
  if (const std::optional<cad::CadFormat> cad = cad::CadFormatFromPath(path)) {
    switch (*cad) {
      case cad::CadFormat::kStep:
        return v1::FILE_FORMAT_STEP;
      case cad::CadFormat::kIges:
        return v1::FILE_FORMAT_IGES;
      case cad::CadFormat::kBrep:
        return v1::FILE_FORMAT_BREP;
    }
  }
  // A deck extension (core/deck/deck_reader.h; .gz allowed) names the deck format.
  if (const std::optional<deck::DeckFormat> deck = deck::DeckFormatFromPath(path)) {
    switch (*deck) {
      case deck::DeckFormat::kNastran:
        return v1::FILE_FORMAT_NASTRAN;
      case deck::DeckFormat::kLsDyna:
        return v1::FILE_FORMAT_LSDYNA;
      case deck::DeckFormat::kAbaqus:
        return v1::FILE_FORMAT_ABAQUS;
    }
  }
  absl::StatusOr<MeshFileFormat> format = MeshFileFormatFromPath(path);
  if (!format.ok()) return format.status();
  switch (*format) {
    case MeshFileFormat::kMsh:
      return v1::FILE_FORMAT_MSH;
    case MeshFileFormat::kNastran:
      return v1::FILE_FORMAT_NASTRAN;
    case MeshFileFormat::kVtu:
      return v1::FILE_FORMAT_VTU;
    case MeshFileFormat::kLsDyna:
      return v1::FILE_FORMAT_LSDYNA;
    case MeshFileFormat::kAbaqus:
      return v1::FILE_FORMAT_ABAQUS;
  }
  return absl::InternalError("unreachable format");
}

absl::StatusOr<RemoteSmoothOutcome> SmoothOnChannel(
    const std::shared_ptr<grpc::ChannelInterface>& channel, const RemoteOptions& options,
    const std::filesystem::path& geometry, const std::string& geometry_hash,
    const std::filesystem::path& mesh, const v1::SmoothOptions& smooth_options,
    v1::FileFormat result_format, const ProgressCallback& on_progress) {
  auto stub = v1::SmoothingService::NewStub(channel);
  grpc::ClientContext context;
  PrepareContext(options, &context);
  auto stream = stub->Smooth(&context);
  v1::UploadSpec spec;
  *spec.mutable_options() = smooth_options;
  spec.set_result_format(result_format);
  spec.set_geometry_hash(geometry_hash);
  spec.set_label(mesh.parent_path().filename().string());
  bool broken = false;
  absl::Status sent = SendUpload<v1::SmoothRequest>(stream.get(), spec, geometry, mesh, &broken);
  if (!sent.ok()) {
    context.TryCancel();
    stream->Finish();
    return sent;
  }
  stream->WritesDone();
  RemoteSmoothOutcome outcome;
  v1::SmoothResponse response;
  while (stream->Read(&response)) Collect(response.event(), on_progress, &outcome);
  absl::Status status = FromGrpc(stream->Finish());
  if (!status.ok()) return status;
  return outcome;
}

absl::StatusOr<RemoteSmoothOutcome> SmoothRemote(const RemoteOptions& options,
                                                 const std::filesystem::path& geometry,
                                                 const std::filesystem::path& mesh,
                                                 const v1::SmoothOptions& smooth_options,
                                                 v1::FileFormat result_format,
                                                 const ProgressCallback& on_progress) {
  absl::StatusOr<std::shared_ptr<grpc::Channel>> channel = MakeChannel(options);
  if (!channel.ok()) return channel.status();
  return SmoothOnChannel(*channel, options, geometry, "", mesh, smooth_options, result_format,
                         on_progress);
}

absl::StatusOr<v1::Job> SubmitRemote(const RemoteOptions& options,
                                     const std::filesystem::path& geometry,
                                     const std::filesystem::path& mesh,
                                     const v1::SmoothOptions& smooth_options,
                                     v1::FileFormat result_format, const std::string& label) {
  auto stub = MakeStub(options);
  if (!stub.ok()) return stub.status();
  grpc::ClientContext context;
  PrepareContext(options, &context);
  v1::SubmitJobResponse response;
  auto writer = (*stub)->SubmitJob(&context, &response);
  v1::UploadSpec spec;
  *spec.mutable_options() = smooth_options;
  spec.set_result_format(result_format);
  spec.set_label(label);
  bool broken = false;
  absl::Status sent =
      SendUpload<v1::SubmitJobRequest>(writer.get(), spec, geometry, mesh, &broken);
  if (!sent.ok()) {
    context.TryCancel();
    writer->Finish();
    return sent;
  }
  writer->WritesDone();
  absl::Status status = FromGrpc(writer->Finish());
  if (!status.ok()) return status;
  return response.job();
}

absl::StatusOr<v1::SmoothingReport> WatchRemote(const RemoteOptions& options,
                                                const std::string& name,
                                                const ProgressCallback& on_progress) {
  auto stub = MakeStub(options);
  if (!stub.ok()) return stub.status();
  grpc::ClientContext context;
  PrepareContext(options, &context);
  v1::WatchJobRequest request;
  request.set_name(name);
  auto reader = (*stub)->WatchJob(&context, request);
  RemoteSmoothOutcome outcome;
  v1::WatchJobResponse response;
  while (reader->Read(&response)) Collect(response.event(), on_progress, &outcome);
  absl::Status status = FromGrpc(reader->Finish());
  if (!status.ok()) return status;
  return outcome.report;
}

absl::StatusOr<RemoteSmoothOutcome> FetchRemote(const RemoteOptions& options,
                                                const std::string& name) {
  auto stub = MakeStub(options);
  if (!stub.ok()) return stub.status();
  grpc::ClientContext context;
  PrepareContext(options, &context);
  v1::GetResultRequest request;
  request.set_name(name);
  auto reader = (*stub)->GetResult(&context, request);
  RemoteSmoothOutcome outcome;
  outcome.job_name = name;
  v1::GetResultResponse response;
  while (reader->Read(&response)) Collect(response.event(), {}, &outcome);
  absl::Status status = FromGrpc(reader->Finish());
  if (!status.ok()) return status;
  return outcome;
}

absl::StatusOr<v1::Job> CancelRemote(const RemoteOptions& options, const std::string& name) {
  auto stub = MakeStub(options);
  if (!stub.ok()) return stub.status();
  grpc::ClientContext context;
  PrepareContext(options, &context);
  v1::CancelJobRequest request;
  request.set_name(name);
  v1::CancelJobResponse response;
  absl::Status status = FromGrpc((*stub)->CancelJob(&context, request, &response));
  if (!status.ok()) return status;
  return response.job();
}

absl::StatusOr<v1::Job> GetJobRemote(const RemoteOptions& options, const std::string& name) {
  auto stub = MakeStub(options);
  if (!stub.ok()) return stub.status();
  grpc::ClientContext context;
  PrepareContext(options, &context);
  v1::GetJobRequest request;
  request.set_name(name);
  v1::GetJobResponse response;
  absl::Status status = FromGrpc((*stub)->GetJob(&context, request, &response));
  if (!status.ok()) return status;
  return response.job();
}

absl::StatusOr<std::vector<v1::Job>> ListRemote(const RemoteOptions& options) {
  auto stub = MakeStub(options);
  if (!stub.ok()) return stub.status();
  std::vector<v1::Job> jobs;
  std::string token;
  do {
    grpc::ClientContext context;
    PrepareContext(options, &context);
    v1::ListJobsRequest request;
    request.set_page_token(token);
    v1::ListJobsResponse response;
    absl::Status status = FromGrpc((*stub)->ListJobs(&context, request, &response));
    if (!status.ok()) return status;
    for (const v1::Job& job : response.jobs()) jobs.push_back(job);
    token = response.next_page_token();
  } while (!token.empty());
  return jobs;
}

absl::StatusOr<v1::UploadGeometryResponse> UploadGeometryRemote(
    const RemoteOptions& options, const std::filesystem::path& geometry) {
  auto stub = MakeStub(options);
  if (!stub.ok()) return stub.status();
  absl::StatusOr<v1::FileFormat> format = FileFormatFromPath(geometry);
  if (!format.ok()) return format.status();
  grpc::ClientContext context;
  PrepareContext(options, &context);
  v1::UploadGeometryResponse response;
  auto writer = (*stub)->UploadGeometry(&context, &response);
  bool broken = false;
  absl::Status sent = SendFile(geometry, *format, [&writer](const v1::DataChunk& chunk) {
    v1::UploadGeometryRequest request;
    *request.mutable_upload()->mutable_geometry() = chunk;
    return writer->Write(request);
  }, &broken);
  if (!sent.ok()) {
    context.TryCancel();
    writer->Finish();
    return sent;
  }
  writer->WritesDone();
  absl::Status status = FromGrpc(writer->Finish());
  if (!status.ok()) return status;
  return response;
}

absl::StatusOr<bool> HealthRemote(const RemoteOptions& options) {
  absl::StatusOr<std::shared_ptr<grpc::Channel>> channel = MakeChannel(options);
  if (!channel.ok()) return channel.status();
  auto stub = grpc::health::v1::Health::NewStub(*channel);
  grpc::ClientContext context;
  PrepareContext(options, &context, /*default_deadline_s=*/5.0);
  grpc::health::v1::HealthCheckRequest request;
  grpc::health::v1::HealthCheckResponse response;
  absl::Status status = FromGrpc(stub->Check(&context, request, &response));
  if (!status.ok()) return status;
  return response.status() == grpc::health::v1::HealthCheckResponse::SERVING;
}

}  // namespace shellsmooth::remote
