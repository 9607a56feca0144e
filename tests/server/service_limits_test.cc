// Every limit of the server hit and answered with the right code and details while the server
// keeps serving (docs/api.md "Memory and admission", "Limits and deadlines", "Errors"): memory
// budget (too large vs busy), upload size, result budget at acceptance, queue and per-tenant
// share, idle uploads, clients that stop reading, run-time limit, concurrent calls, watchers,
// iteration bounds, report caps; job names across instances; tenants.
#include <chrono>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <future>
#include <sstream>
#include <string>
#include <set>
#include <thread>

#include "absl/strings/str_cat.h"
#include "client/cli_common.h"
#include "core/io/msh_reader.h"
#include "google/protobuf/util/message_differencer.h"
#include "client/remote/remote_client.h"
#include "grpcpp/generic/generic_stub.h"
#include "proto/convert/smoothing_convert.h"
#include "server/content_hash.h"
#include "server/geometry_cache.h"
#include "server/memory_budget.h"
#include "server/job_manager.h"
#include "server/job_name.h"
#include "server/server_limits.h"
#include "server/status_mapping.h"
#include "shellsmooth/v1/service.pb.h"
#include "tests/server/service_test_support.h"

namespace shellsmooth::server::testing {
namespace {

// The memory the budget holds once the server has finished with a call: the client gets the
// status before the server thread has released the call's reservations, so this waits up to
// 10 s for them to reach 0 and returns what is held then.
int64_t UsedAfterTheCallEnds(InProcessServer& server) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (server.service().budget().used() != 0 && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return server.service().budget().used();
}

using ::shellsmooth::testing::BundledSampleDir;

std::string SampleGeometry() { return ReadFileContent(CaseGeometry(BundledSampleDir())); }
std::string SampleMesh() { return ReadFileContent(CaseMesh(BundledSampleDir())); }

v1::UploadSpec Spec() {
  v1::UploadSpec spec;
  spec.set_label("limits");
  return spec;
}

ServiceOptions Options() {
  ServiceOptions options;
  options.threads = 2;
  options.max_queue = 8;
  options.memory_budget = int64_t{1} << 30;
  options.instance_id = "test";
  return options;
}

// The reason of the ErrorInfo detail ("SERVER_BUSY", "TOO_LARGE") and the CLI's exit code.
struct Details {
  std::string reason;
  std::string limit;
  bool retry = false;
  int exit_code = 0;
};

Details DetailsOf(const grpc::Status& status) {
  Details d;
  const absl::Status s = remote::FromGrpc(status);
  d.exit_code = cli::ExitCodeFor(s);
  d.retry = s.GetPayload(kRetryInfoTypeUrl).has_value();
  if (auto info = s.GetPayload(kErrorInfoTypeUrl); info.has_value()) {
    v1::ErrorInfo parsed;
    EXPECT_TRUE(parsed.ParseFromString(std::string(*info)));
    d.reason = parsed.reason();
    d.limit = parsed.metadata().count("limit") ? parsed.metadata().at("limit") : "";
  }
  return d;
}

void ExpectBusy(const grpc::Status& status, const std::string& limit) {
  EXPECT_EQ(status.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED) << status.error_message();
  const Details d = DetailsOf(status);
  EXPECT_EQ(d.reason, "SERVER_BUSY") << status.error_message();
  EXPECT_TRUE(d.retry);
  EXPECT_EQ(d.limit, limit) << status.error_message();
  EXPECT_EQ(d.exit_code, cli::kExitBusy);
  EXPECT_NE(status.error_message().find(limit), std::string::npos) << status.error_message();
}

void ExpectTooLarge(const grpc::Status& status, const std::string& limit) {
  EXPECT_EQ(status.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED) << status.error_message();
  const Details d = DetailsOf(status);
  EXPECT_EQ(d.reason, "TOO_LARGE") << status.error_message();
  EXPECT_FALSE(d.retry);
  EXPECT_EQ(d.limit, limit) << status.error_message();
  EXPECT_EQ(d.exit_code, cli::kExitTooLarge);
  EXPECT_NE(status.error_message().find(limit), std::string::npos) << status.error_message();
}

// The server still answers a whole job.
void ExpectServing(v1::SmoothingService::Stub& stub, const std::string& token = "") {
  v1::EvaluateQualityResponse response;
  grpc::Status status =
      Evaluate(stub, MakeParts(nullptr, SampleGeometry(), SampleMesh()), &response, token);
  EXPECT_TRUE(status.ok()) << status.error_message();
  EXPECT_GT(response.report().elements(), 0);
}

// An ASCII MSH shell mesh of a structured grid of quads with about `bytes` bytes.
std::string GridMesh(size_t bytes) {
  const int n = static_cast<int>(std::sqrt(static_cast<double>(bytes) / 75.0)) + 2;
  std::ostringstream out;
  out << "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$Entities\n0 0 1 0\n"
      << "1 0 0 0 1 1 0 0 0\n$EndEntities\n";
  const int64_t nodes = int64_t{n} * n, quads = int64_t{n - 1} * (n - 1);
  out << "$Nodes\n1 " << nodes << " 1 " << nodes << "\n2 1 0 " << nodes << "\n";
  for (int64_t i = 1; i <= nodes; ++i) out << i << "\n";
  out.precision(12);
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) out << 0.123456789 * i << " " << 0.987654321 * j << " 0\n";
  }
  out << "$EndNodes\n$Elements\n1 " << quads << " 1 " << quads << "\n2 1 3 " << quads << "\n";
  int64_t tag = 1;
  for (int j = 0; j + 1 < n; ++j) {
    for (int i = 0; i + 1 < n; ++i) {
      const int64_t a = int64_t{j} * n + i + 1;
      out << tag++ << " " << a << " " << a + 1 << " " << a + n + 1 << " " << a + n << "\n";
    }
  }
  out << "$EndElements\n";
  return out.str();
}

// A 100 MB valid mesh into a server whose memory budget is 512 MiB (as --memory-budget 512MiB
// gives it: less gRPC's share and the process's headroom): refused TOO_LARGE before it is
// decoded; the server keeps serving.
TEST(Limits, MemoryBudgetRefusesAnUploadTooLargeToDecode) {
  ServiceOptions options = Options();
  options.memory_budget = (int64_t{512} << 20) * 3 / 4;  // less gRPC's share and headroom
  options.configured_memory_budget = int64_t{512} << 20;
  options.max_upload_bytes = int64_t{200} << 20;  // the budget, not the upload limit, refuses
  InProcessServer server(options);
  const std::string mesh = GridMesh(size_t{100} << 20);
  ASSERT_GT(mesh.size(), size_t{95} << 20);
  v1::UploadSpec spec = Spec();
  v1::Job job;
  const auto start = std::chrono::steady_clock::now();
  grpc::Status status =
      Submit(server.stub(), MakeParts(&spec, SampleGeometry(), mesh, size_t{1} << 20), &job);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ExpectTooLarge(status, "--memory-budget");
  EXPECT_NE(status.error_message().find("decoding the mesh upload"), std::string::npos)
      << status.error_message();
  std::cout << "refused in " << seconds << " s: " << status.error_message() << "\n";
  // Nothing stays reserved, nothing was registered.
  EXPECT_EQ(UsedAfterTheCallEnds(server), 0);
  EXPECT_EQ(server.service().jobs().jobs_started(), 0);
  ExpectServing(server.stub());
}

// The same upload limit per call: TOO_LARGE naming --max-upload-bytes at the chunk, before the
// rest is read.
TEST(Limits, UploadLimitIsTooLarge) {
  ServiceOptions options = Options();
  options.max_upload_bytes = 1 << 20;
  InProcessServer server(options);
  v1::UploadSpec spec = Spec();
  v1::Job job;
  grpc::Status status =
      Submit(server.stub(), MakeParts(&spec, std::string(3 << 20, ' '), SampleMesh()), &job);
  ExpectTooLarge(status, "--max-upload-bytes");
  ExpectServing(server.stub());
}

// Memory held by others: the same upload is busy (retry), and succeeds once it is free.
TEST(Limits, MemoryMomentarilyInUseIsBusy) {
  ServiceOptions options = Options();
  options.memory_budget = int64_t{64} << 20;
  InProcessServer server(options);
  absl::StatusOr<MemoryBudget::Reservation> held = server.service().budget().Reserve(
      MemoryUse::kJob, "", (int64_t{64} << 20) - (int64_t{64} << 10), "another job");
  ASSERT_TRUE(held.ok()) << held.status();
  v1::EvaluateQualityResponse response;
  const auto parts = MakeParts(nullptr, SampleGeometry(), SampleMesh());
  grpc::Status status = Evaluate(server.stub(), parts, &response);
  ExpectBusy(status, "--memory-budget");
  held->Release();
  EXPECT_EQ(server.service().budget().used(), 0);
  ExpectServing(server.stub());
}

// A result larger than the result budget is refused when the job is submitted, not after it
// ran; nothing is registered. A Smooth call's result counts in the same budget.
TEST(Limits, ResultLargerThanTheResultBudgetIsRefusedAtAcceptance) {
  ServiceOptions options = Options();
  options.max_retained_bytes = 16 << 10;
  InProcessServer server(options);
  v1::UploadSpec spec = Spec();
  spec.set_result_format(v1::FILE_FORMAT_VTU);
  v1::Job job;
  grpc::Status status = Submit(server.stub(), MakeParts(&spec, SampleGeometry(), SampleMesh()), &job);
  ExpectTooLarge(status, "--max-retained-bytes");
  SmoothCall call = CallSmooth(server.stub(), MakeParts(&spec, SampleGeometry(), SampleMesh()));
  ExpectTooLarge(call.status, "--max-retained-bytes");
  EXPECT_FALSE(call.accepted);
  EXPECT_EQ(server.service().jobs().jobs_started(), 0);
  grpc::ClientContext context;
  v1::ListJobsResponse list;
  ASSERT_TRUE(server.stub().ListJobs(&context, v1::ListJobsRequest(), &list).ok());
  EXPECT_EQ(list.jobs_size(), 0);
  ExpectServing(server.stub());
}

// A full queue is busy before the upload is read.
TEST(Limits, FullQueueIsBusy) {
  ServiceOptions options = Options();
  options.threads = 1;
  options.max_queue = 0;
  InProcessServer server(options);
  std::promise<void> release;
  std::shared_future<void> gate = release.get_future().share();
  std::atomic<bool> started{false};
  ASSERT_TRUE(server.service().runner().Submit([&started, gate] {
    started = true;
    gate.wait();
  }).ok());
  while (!started) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  v1::UploadSpec spec = Spec();
  v1::Job job;
  ExpectBusy(Submit(server.stub(), MakeParts(&spec, SampleGeometry(), SampleMesh()), &job),
             "--max-queue");
  release.set_value();
  ASSERT_TRUE(server.service().runner().WaitIdle(absl::Seconds(10)));
  EXPECT_TRUE(Submit(server.stub(), MakeParts(&spec, SampleGeometry(), SampleMesh()), &job).ok());
}

// Iteration counts beyond the bounds are INVALID_ARGUMENT naming the field, before the
// geometry and mesh are read.
TEST(Limits, IterationBounds) {
  InProcessServer server(Options());
  for (const bool local : {false, true}) {
    v1::UploadSpec spec = Spec();
    if (local) {
      spec.mutable_options()->set_local_iterations(::shellsmooth::kMaxLocalIterations + 1);
    } else {
      spec.mutable_options()->set_iterations(::shellsmooth::kMaxGlobalIterations + 1);
    }
    v1::Job job;
    grpc::Status status =
        Submit(server.stub(), MakeParts(&spec, SampleGeometry(), SampleMesh()), &job);
    EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
    EXPECT_NE(status.error_message().find(local ? "local_iterations" : "iterations"),
              std::string::npos)
        << status.error_message();
  }
  v1::UploadSpec spec = Spec();
  spec.mutable_options()->set_iterations(::shellsmooth::kMaxGlobalIterations);
  spec.mutable_options()->set_local_iterations(::shellsmooth::kMaxLocalIterations);
  EXPECT_TRUE(::shellsmooth::FromProto(spec.options()).ok());
}

// An upload that stops sending: DEADLINE_EXCEEDED naming --upload-idle-timeout, on loopback.
TEST(Limits, IdleUploadIsDeadlineExceeded) {
  ServiceOptions options = Options();
  options.upload_idle_timeout = absl::Milliseconds(300);
  InProcessServer server(options, /*listen=*/true);
  grpc::ClientContext context;
  auto stream = server.stub().Smooth(&context);
  v1::SmoothRequest request;
  *request.mutable_upload()->mutable_spec() = Spec();
  ASSERT_TRUE(stream->Write(request));
  const auto start = std::chrono::steady_clock::now();
  v1::SmoothResponse response;
  while (stream->Read(&response)) {
  }
  grpc::Status status = stream->Finish();
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_EQ(status.error_code(), grpc::StatusCode::DEADLINE_EXCEEDED) << status.error_message();
  EXPECT_NE(status.error_message().find("--upload-idle-timeout"), std::string::npos)
      << status.error_message();
  EXPECT_LT(seconds, 5.0);
  EXPECT_EQ(UsedAfterTheCallEnds(server), 0);
  ExpectServing(server.stub());
}

// Streaming calls beyond --max-concurrent-calls are busy; the slot is free again afterwards.
TEST(Limits, ConcurrentCallsAreCapped) {
  ServiceOptions options = Options();
  options.max_concurrent_calls = 1;
  InProcessServer server(options, /*listen=*/true);
  grpc::ClientContext held_context;
  auto held = server.stub().Smooth(&held_context);
  v1::SmoothRequest request;
  *request.mutable_upload()->mutable_spec() = Spec();
  ASSERT_TRUE(held->Write(request));
  // Once the first call holds the only slot, the next streaming call is busy.
  bool busy = false;
  for (int i = 0; i < 200 && !busy; ++i) {
    v1::EvaluateQualityResponse response;
    grpc::Status status =
        Evaluate(server.stub(), MakeParts(nullptr, SampleGeometry(), SampleMesh()), &response);
    if (!status.ok()) {
      ExpectBusy(status, "--max-concurrent-calls");
      busy = true;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  EXPECT_TRUE(busy);
  held_context.TryCancel();
  held->Finish();
  for (int i = 0; i < 100; ++i) {
    v1::EvaluateQualityResponse response;
    if (Evaluate(server.stub(), MakeParts(nullptr, SampleGeometry(), SampleMesh()), &response)
            .ok()) {
      return;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  ADD_FAILURE() << "the call slot was not given back";
}

// Report element lists are cut to kMaxReportElements (count kept, cut flagged), so the largest
// report stays within one 4 MiB message.
TEST(Limits, ReportElementListsAreCapped) {
  v1::SmoothingReport report;
  v1::LocalDiagnostics* d = report.mutable_local_diagnostics();
  for (int64_t i = 0; i < 400000; ++i) d->add_failing_elements(int64_t{1} << 40 | i);
  for (int64_t i = 0; i < 300000; ++i) d->add_locked_elements(int64_t{1} << 40 | i);
  d->set_failing_count(400000);
  d->set_locked_count(300000);
  ASSERT_GT(report.ByteSizeLong(), size_t{4} << 20);
  CapReportElements(&report);
  EXPECT_EQ(d->failing_elements_size(), kMaxReportElements);
  EXPECT_EQ(d->locked_elements_size(), kMaxReportElements);
  EXPECT_EQ(d->failing_count(), 400000);
  EXPECT_EQ(d->locked_count(), 300000);
  EXPECT_TRUE(d->elements_truncated());
  v1::SmoothResponse message;
  *message.mutable_event()->mutable_report() = report;
  EXPECT_LT(message.ByteSizeLong(), size_t{4} << 20);
  v1::SmoothingReport small;
  small.mutable_local_diagnostics()->add_failing_elements(7);
  CapReportElements(&small);
  EXPECT_FALSE(small.local_diagnostics().elements_truncated());
}

// Job names: jobs/<instance>-<32 hex digits>, all different.
TEST(Limits, JobNamesAreUniqueAndCarryTheInstance) {
  std::set<std::string> names;
  for (int i = 0; i < 1000; ++i) {
    const std::string name = NewJobName("pod-a.1");
    EXPECT_EQ(JobNameInstance(name), "pod-a.1") << name;
    EXPECT_EQ(name.size(), std::string("jobs/pod-a.1-").size() + 32);
    names.insert(name);
  }
  EXPECT_EQ(names.size(), 1000u);
  EXPECT_EQ(JobNameInstance("jobs/00000003"), "");
  EXPECT_EQ(JobNameInstance("jobs/x-" + std::string(31, 'a')), "");
  EXPECT_TRUE(ValidateInstanceId("shellsmooth-7d9f-abcde").ok());
  EXPECT_FALSE(ValidateInstanceId("a/b").ok());
}

// Two instances on two loopback ports: a job name from one asked on the other is NOT_FOUND
// naming both instances, never another job.
TEST(Instances, ANameFromAnotherInstanceIsNotFound) {
  ServiceOptions a = Options();
  a.instance_id = "alpha";
  ServiceOptions b = Options();
  b.instance_id = "beta";
  InProcessServer alpha(a, /*listen=*/true);
  InProcessServer beta(b, /*listen=*/true);
  v1::UploadSpec spec = Spec();
  v1::Job on_alpha, on_beta;
  ASSERT_TRUE(Submit(alpha.stub(), MakeParts(&spec, SampleGeometry(), SampleMesh()), &on_alpha).ok());
  ASSERT_TRUE(Submit(beta.stub(), MakeParts(&spec, SampleGeometry(), SampleMesh()), &on_beta).ok());
  EXPECT_EQ(JobNameInstance(on_alpha.name()), "alpha");
  EXPECT_EQ(JobNameInstance(on_beta.name()), "beta");
  grpc::ClientContext context;
  v1::GetJobRequest get;
  get.set_name(on_alpha.name());
  v1::GetJobResponse got;
  grpc::Status status = beta.stub().GetJob(&context, get, &got);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::NOT_FOUND);
  EXPECT_NE(status.error_message().find("'alpha'"), std::string::npos) << status.error_message();
  EXPECT_NE(status.error_message().find("'beta'"), std::string::npos) << status.error_message();
  EXPECT_EQ(got.job().name(), "");
  grpc::ClientContext own_context;
  EXPECT_TRUE(alpha.stub().GetJob(&own_context, get, &got).ok());
  EXPECT_EQ(got.job().name(), on_alpha.name());
}

// Two tenants: neither sees, fetches, watches, cancels or deletes the other's jobs (NOT_FOUND,
// as an unknown name), nor names the other's geometries; each lists its own.
TEST(Tenants, CannotSeeEachOthersJobs) {
  ServiceOptions options = Options();
  options.tenants = {{"alice", "token-a"}, {"bob", "token-b"}};
  InProcessServer server(options);
  v1::UploadSpec spec = Spec();
  v1::Job job;
  ASSERT_TRUE(Submit(server.stub(), MakeParts(&spec, SampleGeometry(), SampleMesh()), &job,
                     "token-a")
                  .ok());
  auto with = [](grpc::ClientContext* c, const std::string& token) {
    c->AddMetadata("authorization", "Bearer " + token);
  };
  for (const std::string token : {"token-a", "token-b"}) {
    const bool owner = token == "token-a";
    const grpc::StatusCode want = owner ? grpc::StatusCode::OK : grpc::StatusCode::NOT_FOUND;
    {
      grpc::ClientContext c;
      with(&c, token);
      v1::GetJobRequest r;
      r.set_name(job.name());
      v1::GetJobResponse out;
      EXPECT_EQ(server.stub().GetJob(&c, r, &out).error_code(), want) << token;
    }
    {
      grpc::ClientContext c;
      with(&c, token);
      v1::WatchJobRequest r;
      r.set_name(job.name());
      auto reader = server.stub().WatchJob(&c, r);
      v1::WatchJobResponse out;
      while (reader->Read(&out)) {
      }
      EXPECT_EQ(reader->Finish().error_code(), want) << token;
    }
    {
      grpc::ClientContext c;
      with(&c, token);
      v1::GetResultRequest r;
      r.set_name(job.name());
      auto reader = server.stub().GetResult(&c, r);
      v1::GetResultResponse out;
      while (reader->Read(&out)) {
      }
      EXPECT_EQ(reader->Finish().error_code(), want) << token;
    }
    {
      grpc::ClientContext c;
      with(&c, token);
      v1::ListJobsResponse out;
      ASSERT_TRUE(server.stub().ListJobs(&c, v1::ListJobsRequest(), &out).ok());
      EXPECT_EQ(out.jobs_size(), owner ? 1 : 0) << token;
    }
  }
  for (const std::string& rpc : {std::string("cancel"), std::string("delete")}) {
    grpc::ClientContext c;
    with(&c, "token-b");
    grpc::Status status;
    if (rpc == "cancel") {
      v1::CancelJobRequest r;
      r.set_name(job.name());
      v1::CancelJobResponse out;
      status = server.stub().CancelJob(&c, r, &out);
    } else {
      v1::DeleteJobRequest r;
      r.set_name(job.name());
      v1::DeleteJobResponse out;
      status = server.stub().DeleteJob(&c, r, &out);
    }
    EXPECT_EQ(status.error_code(), grpc::StatusCode::NOT_FOUND) << rpc;
  }
  // The job is intact for its owner.
  {
    grpc::ClientContext c;
    with(&c, "token-a");
    v1::GetJobRequest r;
    r.set_name(job.name());
    v1::GetJobResponse out;
    ASSERT_TRUE(server.stub().GetJob(&c, r, &out).ok());
    EXPECT_NE(out.job().state(), v1::JOB_STATE_CANCELLED);
  }
  // Geometries are per tenant too.
  v1::UploadGeometryResponse uploaded;
  ASSERT_TRUE(Upload(server.stub(), MakeParts(nullptr, SampleGeometry(), ""), &uploaded, "token-a")
                  .ok());
  v1::UploadSpec by_hash = Spec();
  by_hash.set_geometry_hash(uploaded.geometry_hash());
  v1::Job other;
  EXPECT_EQ(Submit(server.stub(), MakeParts(&by_hash, "", SampleMesh()), &other, "token-b")
                .error_code(),
            grpc::StatusCode::NOT_FOUND);
  EXPECT_TRUE(
      Submit(server.stub(), MakeParts(&by_hash, "", SampleMesh()), &other, "token-a").ok());
  // No token, a wrong one: UNAUTHENTICATED.
  v1::EvaluateQualityResponse response;
  EXPECT_EQ(Evaluate(server.stub(), MakeParts(nullptr, SampleGeometry(), SampleMesh()), &response)
                .error_code(),
            grpc::StatusCode::UNAUTHENTICATED);
  ExpectServing(server.stub(), "token-b");
}

// With several tenants one cannot take the whole queue: its share is --max-queue ×
// --tenant-share jobs waiting.
TEST(Tenants, ShareOfTheQueue) {
  ServiceOptions options = Options();
  options.tenants = {{"alice", "token-a"}, {"bob", "token-b"}};
  options.threads = 1;
  options.max_queue = 4;
  options.tenant_share = 0.5;
  InProcessServer server(options);
  std::promise<void> release;
  std::shared_future<void> gate = release.get_future().share();
  std::atomic<bool> started{false};
  ASSERT_TRUE(server.service().runner().Submit([&started, gate] {
    started = true;
    gate.wait();
  }).ok());
  while (!started) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  v1::UploadSpec spec = Spec();
  const auto parts = MakeParts(&spec, SampleGeometry(), SampleMesh());
  v1::Job job;
  ASSERT_TRUE(Submit(server.stub(), parts, &job, "token-a").ok());
  ASSERT_TRUE(Submit(server.stub(), parts, &job, "token-a").ok());
  ExpectBusy(Submit(server.stub(), parts, &job, "token-a"), "--tenant-share");
  EXPECT_TRUE(Submit(server.stub(), parts, &job, "token-b").ok());
  release.set_value();
  ASSERT_TRUE(server.service().runner().WaitIdle(absl::Seconds(30)));
}

// Reflection needs the token when tokens are configured; health never does.
TEST(Tenants, ReflectionNeedsATokenHealthDoesNot) {
  ServiceOptions options = Options();
  options.auth_token = "s3cret";
  InProcessServer server(options, /*listen=*/true);
  auto call_reflection = [&](const std::string& token) {
    grpc::ClientContext c;
    if (!token.empty()) c.AddMetadata("authorization", "Bearer " + token);
    grpc::GenericStub generic(server.channel());
    // ServerReflectionInfo with a list_services request (field 7, empty string).
    const std::string request("\x3a\x00", 2);
    grpc::Slice slice(request);
    grpc::ByteBuffer buffer(&slice, 1);
    grpc::CompletionQueue cq;
    auto call = generic.PrepareCall(&c, "/grpc.reflection.v1alpha.ServerReflection/ServerReflectionInfo", &cq);
    void* tag = nullptr;
    bool ok = false;
    call->StartCall(reinterpret_cast<void*>(1));
    cq.Next(&tag, &ok);
    call->Write(buffer, reinterpret_cast<void*>(2));
    cq.Next(&tag, &ok);
    call->WritesDone(reinterpret_cast<void*>(3));
    cq.Next(&tag, &ok);
    grpc::ByteBuffer reply;
    call->Read(&reply, reinterpret_cast<void*>(4));
    cq.Next(&tag, &ok);
    grpc::Status status;
    call->Finish(&status, reinterpret_cast<void*>(5));
    while (cq.Next(&tag, &ok) && tag != reinterpret_cast<void*>(5)) {
    }
    cq.Shutdown();
    while (cq.Next(&tag, &ok)) {
    }
    return status;
  };
  EXPECT_EQ(call_reflection("").error_code(), grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_EQ(call_reflection("wrong").error_code(), grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_TRUE(call_reflection("s3cret").ok());
  remote::RemoteOptions remote_options;
  remote_options.server = server.address();
  absl::StatusOr<bool> health = remote::HealthRemote(remote_options);
  ASSERT_TRUE(health.ok()) << health.status();
  EXPECT_TRUE(*health);
}

// A long job on the largest bundled case: every global iteration of the local scheme with a
// convergence no entity reaches (the default job there takes about 2 s).
v1::UploadSpec LongSpec() {
  v1::UploadSpec spec = Spec();
  spec.mutable_options()->set_stage(v1::STAGE_BOTH);
  spec.mutable_options()->set_scheme(v1::SCHEME_LOCAL);
  spec.mutable_options()->set_iterations(30);
  spec.mutable_options()->set_convergence(1e-9);
  return spec;
}

v1::Job WaitDone(v1::SmoothingService::Stub& stub, const std::string& name, double limit_s) {
  const auto start = std::chrono::steady_clock::now();
  v1::GetJobRequest get;
  get.set_name(name);
  v1::GetJobResponse got;
  for (;;) {
    grpc::ClientContext context;
    EXPECT_TRUE(stub.GetJob(&context, get, &got).ok());
    if (got.job().done() ||
        std::chrono::steady_clock::now() - start > std::chrono::duration<double>(limit_s)) {
      return got.job();
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

// A job running longer than --max-job-seconds fails DEADLINE_EXCEEDED naming the flag, and its
// worker is free again.
TEST(Deadlines, JobRunTimeLimit) {
  SHELLSMOOTH_REQUIRE_CASE(dir, "casting_ribs_large");
  ServiceOptions options = Options();
  options.threads = 1;
  options.max_job_time = absl::Milliseconds(500);
  InProcessServer server(options);
  v1::UploadSpec spec = LongSpec();
  v1::Job job;
  ASSERT_TRUE(Submit(server.stub(),
                     MakeParts(&spec, ReadFileContent(CaseGeometry(dir)),
                               ReadFileContent(CaseMesh(dir)), 1 << 20),
                     &job)
                  .ok());
  const v1::Job done = WaitDone(server.stub(), job.name(), 60);
  ASSERT_TRUE(done.done());
  EXPECT_EQ(done.state(), v1::JOB_STATE_FAILED);
  EXPECT_EQ(done.error_code(), static_cast<int>(grpc::StatusCode::DEADLINE_EXCEEDED));
  EXPECT_NE(done.error_message().find("--max-job-seconds"), std::string::npos)
      << done.error_message();
  EXPECT_LT(done.finished_unix_s() - done.created_unix_s(), 30.0);
  ExpectServing(server.stub());
}

// Watchers beyond --max-watchers-per-job are busy.
TEST(Limits, WatchersPerJobAreCapped) {
  SHELLSMOOTH_REQUIRE_CASE(dir, "casting_ribs_large");
  ServiceOptions options = Options();
  options.max_watchers_per_job = 1;
  InProcessServer server(options);
  v1::UploadSpec spec = LongSpec();
  v1::Job job;
  ASSERT_TRUE(Submit(server.stub(),
                     MakeParts(&spec, ReadFileContent(CaseGeometry(dir)),
                               ReadFileContent(CaseMesh(dir)), 1 << 20),
                     &job)
                  .ok());
  std::promise<void> watching;
  grpc::ClientContext first_context;
  std::thread first([&] {
    v1::WatchJobRequest r;
    r.set_name(job.name());
    auto reader = server.stub().WatchJob(&first_context, r);
    v1::WatchJobResponse out;
    bool signalled = false;
    while (reader->Read(&out)) {
      if (!signalled) watching.set_value();
      signalled = true;
    }
    if (!signalled) watching.set_value();
    reader->Finish();
  });
  watching.get_future().wait();
  grpc::ClientContext second_context;
  v1::WatchJobRequest r;
  r.set_name(job.name());
  auto reader = server.stub().WatchJob(&second_context, r);
  v1::WatchJobResponse out;
  while (reader->Read(&out)) {
  }
  ExpectBusy(reader->Finish(), "--max-watchers-per-job");
  grpc::ClientContext cancel_context;
  v1::CancelJobRequest cancel;
  cancel.set_name(job.name());
  v1::CancelJobResponse cancelled;
  ASSERT_TRUE(server.stub().CancelJob(&cancel_context, cancel, &cancelled).ok());
  first.join();
}

// A client that stops reading a result stream is cut after --write-timeout with
// DEADLINE_EXCEEDED naming the flag (real HTTP/2 flow control on loopback, a small client
// window); the server keeps serving.
TEST(Deadlines, ClientThatStopsReadingIsCut) {
  SHELLSMOOTH_REQUIRE_CASE(dir, "casting_ribs_large");
  ServiceOptions options = Options();
  options.write_timeout = absl::Milliseconds(500);
  grpc::ChannelArguments args;
  args.SetInt(GRPC_ARG_HTTP2_BDP_PROBE, 0);
  args.SetInt(GRPC_ARG_HTTP2_STREAM_LOOKAHEAD_BYTES, 64 << 10);
  args.SetMaxReceiveMessageSize(-1);
  InProcessServer server(options, /*listen=*/true, args);
  v1::UploadSpec spec = Spec();
  spec.mutable_options()->set_iterations(1);
  spec.set_result_format(v1::FILE_FORMAT_VTU);  // about 11 MB
  v1::Job job;
  ASSERT_TRUE(Submit(server.stub(),
                     MakeParts(&spec, ReadFileContent(CaseGeometry(dir)),
                               ReadFileContent(CaseMesh(dir)), 1 << 20),
                     &job)
                  .ok());
  const v1::Job done = WaitDone(server.stub(), job.name(), 120);
  ASSERT_EQ(done.state(), v1::JOB_STATE_SUCCEEDED) << done.error_message();
  ASSERT_GT(done.result_bytes(), 4 << 20);
  grpc::ClientContext context;
  v1::GetResultRequest request;
  request.set_name(job.name());
  auto reader = server.stub().GetResult(&context, request);
  v1::GetResultResponse part;
  ASSERT_TRUE(reader->Read(&part));  // the report; then nothing is read for a while
  std::this_thread::sleep_for(std::chrono::seconds(3));
  int64_t received = 0;
  while (reader->Read(&part)) received += static_cast<int64_t>(part.event().result().file_bytes().size());
  grpc::Status status = reader->Finish();
  EXPECT_EQ(status.error_code(), grpc::StatusCode::DEADLINE_EXCEEDED) << status.error_message();
  EXPECT_NE(status.error_message().find("--write-timeout"), std::string::npos)
      << status.error_message();
  EXPECT_LT(received, done.result_bytes());
  ExpectServing(server.stub());
}

// The default budget follows the container's limit: cgroup v2 memory.max, else cgroup v1
// memory.limit_in_bytes, else the RAM ("max" and v1's huge "no limit" are no limit).
TEST(Budget, DefaultFollowsTheCgroupLimit) {
  const std::filesystem::path root =
      std::filesystem::temp_directory_path() / absl::StrCat("cgroup-", getpid());
  std::filesystem::create_directories(root / "memory");
  auto write = [](const std::filesystem::path& p, const std::string& text) {
    std::ofstream(p) << text << "\n";
  };
  write(root / "memory.max", "4294967296");
  MemoryLimitSource v2 = DetectMemoryLimit(root.string());
  EXPECT_EQ(v2.bytes, int64_t{4} << 30);
  EXPECT_EQ(v2.source, "cgroup v2 memory.max");
  EXPECT_EQ(DefaultMemoryBudget(v2), int64_t{3} << 30);
  write(root / "memory.max", "max");
  write(root / "memory" / "memory.limit_in_bytes", "2147483648");
  MemoryLimitSource v1 = DetectMemoryLimit(root.string());
  EXPECT_EQ(v1.bytes, int64_t{2} << 30);
  EXPECT_EQ(v1.source, "cgroup v1 memory.limit_in_bytes");
  write(root / "memory" / "memory.limit_in_bytes", "9223372036854771712");
  MemoryLimitSource ram = DetectMemoryLimit(root.string());
  EXPECT_EQ(ram.source, "RAM");
  EXPECT_GT(ram.bytes, int64_t{1} << 28);
  EXPECT_EQ(DefaultMemoryBudget(ram), ram.bytes / 2);
  std::filesystem::remove_all(root);
}

// Packed documents are decoded chunk by chunk: the same blocks in one chunk or in several give
// the same report and, as a geometry, the same hash; entities after the first chunk are refused.
TEST(Documents, ChunkedDocumentsDecodeAndHashAlike) {
  InProcessServer server(Options());
  auto mesh_doc = ReadMsh(SampleMesh(), "m");
  auto geometry_doc = ReadMsh(SampleGeometry(), "g");
  ASSERT_TRUE(mesh_doc.ok() && geometry_doc.ok());
  auto chunked = [](const v1::MeshDocument& whole, bool geometry) {
    std::vector<v1::UploadPart> out;
    v1::MeshDocument first;
    *first.mutable_entities() = whole.entities();
    std::vector<v1::MeshDocument> chunks(1, first);
    for (const v1::NodeBlock& b : whole.node_blocks()) *chunks.emplace_back().add_node_blocks() = b;
    for (const v1::ElementBlock& b : whole.element_blocks()) {
      *chunks.emplace_back().add_element_blocks() = b;
    }
    for (const v1::MeshDocument& c : chunks) {
      v1::UploadPart& part = out.emplace_back();
      *(geometry ? part.mutable_geometry() : part.mutable_mesh())->mutable_document() = c;
    }
    return out;
  };
  auto single = [](const v1::MeshDocument& whole, bool geometry) {
    std::vector<v1::UploadPart> out(1);
    *(geometry ? out[0].mutable_geometry() : out[0].mutable_mesh())->mutable_document() = whole;
    return out;
  };
  const v1::MeshDocument mesh = ToProto(*mesh_doc), geometry = ToProto(*geometry_doc);
  std::vector<v1::UploadPart> one = single(geometry, true), many = chunked(geometry, true);
  ASSERT_GT(many.size(), 2u);
  v1::UploadGeometryResponse h1, h2;
  ASSERT_TRUE(Upload(server.stub(), one, &h1).ok());
  ASSERT_TRUE(Upload(server.stub(), many, &h2).ok());
  EXPECT_EQ(h1.geometry_hash(), h2.geometry_hash());
  EXPECT_TRUE(h2.cached());
  v1::EvaluateQualityResponse whole_report, chunked_report;
  std::vector<v1::UploadPart> parts = MakeParts(nullptr, SampleGeometry(), "");
  for (const v1::UploadPart& p : single(mesh, false)) parts.push_back(p);
  ASSERT_TRUE(Evaluate(server.stub(), parts, &whole_report).ok());
  parts = MakeParts(nullptr, SampleGeometry(), "");
  for (const v1::UploadPart& p : chunked(mesh, false)) parts.push_back(p);
  grpc::Status status = Evaluate(server.stub(), parts, &chunked_report);
  ASSERT_TRUE(status.ok()) << status.error_message();
  EXPECT_TRUE(google::protobuf::util::MessageDifferencer::Equals(whole_report, chunked_report));
  // Entities in a later chunk.
  v1::UploadPart late;
  *late.mutable_mesh()->mutable_document()->mutable_entities() = mesh.entities();
  parts.push_back(late);
  status = Evaluate(server.stub(), parts, &chunked_report);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(status.error_message().find("first chunk"), std::string::npos) << status.error_message();
}

// With several tenants one may hold at most its share of the budget: beyond the share is too
// large for it, within the share but over what is left busy.
TEST(Budget, TenantShare) {
  MemoryBudget budget(MemoryLimits{1000, 400, 400, 0.5});
  budget.SetMultiTenant(true);
  EXPECT_EQ(budget.Reserve(MemoryUse::kJob, "a", 600, "a job").status().code(),
            absl::StatusCode::kResourceExhausted);
  EXPECT_FALSE(IsServerBusy(budget.Reserve(MemoryUse::kJob, "a", 600, "a job").status()));
  auto a = budget.Reserve(MemoryUse::kJob, "a", 450, "a job");
  ASSERT_TRUE(a.ok());
  absl::Status more = budget.Reserve(MemoryUse::kUpload, "a", 100, "an upload").status();
  EXPECT_TRUE(IsServerBusy(more)) << more;  // a's share is 500
  auto b = budget.Reserve(MemoryUse::kJob, "b", 450, "b's job");
  ASSERT_TRUE(b.ok()) << b.status();
  EXPECT_TRUE(IsServerBusy(budget.Reserve(MemoryUse::kJob, "c", 200, "c's job").status()));
  EXPECT_EQ(budget.used(), 900);
  a->Release();
  EXPECT_TRUE(budget.Reserve(MemoryUse::kJob, "c", 200, "c's job").ok());
  EXPECT_EQ(budget.used(), 450);  // the temporary was released again
  // Caps of their own: results at most 400, 200 per tenant.
  EXPECT_FALSE(IsServerBusy(budget.Reserve(MemoryUse::kResult, "c", 250, "a result").status()));
}

// The geometry cache is fair: a tenant that keeps inserting evicts its own entries, and another
// tenant's only while that tenant holds more than its fair share.
TEST(Budget, GeometryCacheEvictsFairly) {
  MemoryBudget budget(MemoryLimits{int64_t{1} << 30, int64_t{1} << 20, 400, 1.0});
  GeometryCache cache(&budget);
  auto geometry = [] { return std::make_shared<const PreparedGeometry>(); };
  for (int i = 0; i < 4; ++i) cache.Insert("a", absl::StrCat("a", i), geometry(), 100);
  EXPECT_EQ(cache.tenant_bytes("a"), 400);
  // b enters: a is above its fair share (200 of 400), so a's oldest entries give way.
  cache.Insert("b", "b0", geometry(), 100);
  cache.Insert("b", "b1", geometry(), 100);
  EXPECT_EQ(cache.tenant_bytes("b"), 200);
  EXPECT_EQ(cache.tenant_bytes("a"), 200);
  EXPECT_FALSE(cache.Contains("a", "a0"));
  EXPECT_TRUE(cache.Contains("a", "a3"));
  // a inserts many more: it evicts its own, never b's (b is within its share).
  for (int i = 4; i < 20; ++i) cache.Insert("a", absl::StrCat("a", i), geometry(), 100);
  EXPECT_TRUE(cache.Contains("b", "b0"));
  EXPECT_TRUE(cache.Contains("b", "b1"));
  EXPECT_EQ(cache.tenant_bytes("a"), 200);
  EXPECT_TRUE(cache.Contains("a", "a19"));
  // Entries are per tenant: b does not find a's hash.
  EXPECT_EQ(cache.Find("b", "a19"), nullptr);
  EXPECT_NE(cache.Find("a", "a19"), nullptr);
  EXPECT_EQ(budget.used(MemoryUse::kCache), 400);
  // A held entry stays counted after its eviction, until it is let go.
  std::shared_ptr<const PreparedGeometry> held = cache.Find("b", "b0");
  EXPECT_EQ(cache.Reclaim("b", 100), 100);  // b1 (idle) goes, b0 is in use
  EXPECT_TRUE(cache.Contains("b", "b0"));
  held.reset();
}

// The content hash is OpenSSL's SHA-256: the FIPS 180-4 vectors, fed whole or in pieces.
TEST(ContentHash, KnownVectors) {
  EXPECT_EQ(Sha256Hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(Sha256Hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  Sha256 incremental;
  const std::string million(1000000, 'a');
  for (size_t i = 0; i < million.size(); i += 777) incremental.Update(million.substr(i, 777));
  EXPECT_EQ(incremental.HexDigest(),
            "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
}

}  // namespace
}  // namespace shellsmooth::server::testing
