// In-process server fixture and upload helpers for the service tests.
#pragma once

#include <chrono>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "grpcpp/grpcpp.h"
#include "gtest/gtest.h"
#include "server/server_setup.h"
#include "server/smoothing_service.h"
#include "shellsmooth/v1/service.grpc.pb.h"
#include "tests/common/test_data.h"
#include "tests/common/test_files.h"

namespace shellsmooth::server::testing {

using ::shellsmooth::testing::CaseDir;
using ::shellsmooth::testing::CaseGeometry;
using ::shellsmooth::testing::CaseMesh;
using ::shellsmooth::testing::ReadFileContent;

// A service behind an in-process channel, or (listen = true) on a free loopback port with a
// real HTTP/2 channel (flow control, keepalive).
class InProcessServer {
 public:
  explicit InProcessServer(const ServiceOptions& options, bool listen = false,
                           grpc::ChannelArguments client_args = grpc::ChannelArguments())
      : service_(options) {
    TransportOptions transport;
    transport.listen = listen ? "127.0.0.1:0" : "";
    transport.auth = service_.authenticator();
    int port = 0;
    auto server = StartServer(transport, &service_, &port);
    EXPECT_TRUE(server.ok()) << server.status();
    server_ = std::move(*server);
    if (listen) {
      address_ = "127.0.0.1:" + std::to_string(port);
      channel_ =
          grpc::CreateCustomChannel(address_, grpc::InsecureChannelCredentials(), client_args);
    } else {
      channel_ = server_->InProcessChannel(client_args);
    }
    stub_ = v1::SmoothingService::NewStub(channel_);
  }
  ~InProcessServer() { server_->Shutdown(std::chrono::system_clock::now()); }

  SmoothingServiceImpl& service() { return service_; }
  v1::SmoothingService::Stub& stub() { return *stub_; }
  std::shared_ptr<grpc::Channel> channel() { return channel_; }
  const std::string& address() const { return address_; }

 private:
  SmoothingServiceImpl service_;
  std::unique_ptr<grpc::Server> server_;
  std::string address_;
  std::shared_ptr<grpc::Channel> channel_;
  std::unique_ptr<v1::SmoothingService::Stub> stub_;
};

// Upload parts: the spec (when given), then geometry and mesh file bytes in `chunk` sized parts.
inline std::vector<v1::UploadPart> MakeParts(const v1::UploadSpec* spec,
                                             const std::string& geometry, const std::string& mesh,
                                             size_t chunk = 64 << 10,
                                             v1::FileFormat mesh_format = v1::FILE_FORMAT_MSH) {
  std::vector<v1::UploadPart> parts;
  if (spec != nullptr) *parts.emplace_back().mutable_spec() = *spec;
  auto add = [&](const std::string& bytes, bool is_geometry, v1::FileFormat format) {
    for (size_t offset = 0; offset < bytes.size(); offset += chunk) {
      v1::UploadPart& part = parts.emplace_back();
      v1::DataChunk* c = is_geometry ? part.mutable_geometry() : part.mutable_mesh();
      c->set_file_bytes(bytes.substr(offset, chunk));
      if (offset == 0) c->set_format(format);
    }
  };
  add(geometry, true, v1::FILE_FORMAT_MSH);
  add(mesh, false, mesh_format);
  return parts;
}

// Sends `parts` on a client-streaming call and returns its status.
template <typename Request, typename Response, typename StartFn>
grpc::Status ClientStream(const std::vector<v1::UploadPart>& parts, Response* response,
                          const StartFn& start, const std::string& token = "") {
  grpc::ClientContext context;
  if (!token.empty()) context.AddMetadata("authorization", "Bearer " + token);
  auto writer = start(&context, response);
  for (const v1::UploadPart& part : parts) {
    Request request;
    *request.mutable_upload() = part;
    if (!writer->Write(request)) break;
  }
  writer->WritesDone();
  return writer->Finish();
}

inline grpc::Status Submit(v1::SmoothingService::Stub& stub,
                           const std::vector<v1::UploadPart>& parts, v1::Job* job,
                           const std::string& token = "") {
  v1::SubmitJobResponse response;
  grpc::Status status = ClientStream<v1::SubmitJobRequest>(
      parts, &response,
      [&](grpc::ClientContext* c, v1::SubmitJobResponse* r) { return stub.SubmitJob(c, r); },
      token);
  *job = response.job();
  return status;
}

inline grpc::Status Evaluate(v1::SmoothingService::Stub& stub,
                             const std::vector<v1::UploadPart>& parts,
                             v1::EvaluateQualityResponse* response, const std::string& token = "") {
  return ClientStream<v1::EvaluateQualityRequest>(
      parts, response,
      [&](grpc::ClientContext* c, v1::EvaluateQualityResponse* r) {
        return stub.EvaluateQuality(c, r);
      },
      token);
}

inline grpc::Status Upload(v1::SmoothingService::Stub& stub,
                           const std::vector<v1::UploadPart>& parts,
                           v1::UploadGeometryResponse* response, const std::string& token = "") {
  return ClientStream<v1::UploadGeometryRequest>(
      parts, response,
      [&](grpc::ClientContext* c, v1::UploadGeometryResponse* r) {
        return stub.UploadGeometry(c, r);
      },
      token);
}

// Result of one Smooth call.
struct SmoothCall {
  grpc::Status status;
  int progress_events = 0;
  bool accepted = false;
  v1::SmoothingReport report;
  std::string result;
};

inline SmoothCall CallSmooth(v1::SmoothingService::Stub& stub,
                             const std::vector<v1::UploadPart>& parts) {
  SmoothCall call;
  grpc::ClientContext context;
  auto stream = stub.Smooth(&context);
  for (const v1::UploadPart& part : parts) {
    v1::SmoothRequest request;
    *request.mutable_upload() = part;
    if (!stream->Write(request)) break;
  }
  stream->WritesDone();
  v1::SmoothResponse response;
  while (stream->Read(&response)) {
    const v1::SmoothEvent& e = response.event();
    if (e.has_accepted()) call.accepted = true;
    if (e.has_progress()) ++call.progress_events;
    if (e.has_report()) call.report = e.report();
    if (e.has_result()) call.result += e.result().file_bytes();
  }
  call.status = stream->Finish();
  return call;
}

// Waits (polling GetJob every 50 ms, up to `max_polls` times) for job `name` to finish, then
// streams its result: the result bytes, and the report into `report` when not null. "" when the
// job failed or was cancelled, or a call failed: `error` says why.
inline std::string AwaitResult(v1::SmoothingService::Stub& stub, const std::string& name,
                               std::string* error, v1::SmoothingReport* report = nullptr,
                               int max_polls = 2400) {
  for (int i = 0; i < max_polls; ++i) {
    grpc::ClientContext context;
    v1::GetJobRequest request;
    request.set_name(name);
    v1::GetJobResponse response;
    const grpc::Status status = stub.GetJob(&context, request, &response);
    if (!status.ok()) {
      *error = status.error_message();
      return "";
    }
    const v1::JobState state = response.job().state();
    if (state == v1::JOB_STATE_SUCCEEDED) break;
    if (state == v1::JOB_STATE_FAILED || state == v1::JOB_STATE_CANCELLED) {
      *error = response.job().DebugString();
      return "";
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  grpc::ClientContext context;
  v1::GetResultRequest request;
  request.set_name(name);
  auto reader = stub.GetResult(&context, request);
  std::string bytes;
  v1::GetResultResponse response;
  while (reader->Read(&response)) {
    if (report != nullptr && response.event().has_report()) *report = response.event().report();
    if (response.event().has_result()) bytes += response.event().result().file_bytes();
  }
  const grpc::Status status = reader->Finish();
  if (!status.ok()) *error = status.error_message();
  return bytes;
}

}  // namespace shellsmooth::server::testing
