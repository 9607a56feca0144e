// Slow in-process service tests on the largest bundled case (label: slow).
#include <chrono>
#include <iostream>
#include <thread>

#include "tests/server/service_test_support.h"

namespace shellsmooth::server::testing {
namespace {

v1::UploadSpec DefaultSpec() {
  v1::UploadSpec spec;
  spec.set_label("slow");
  return spec;
}

ServiceOptions SmallOptions() {
  ServiceOptions options;
  options.max_upload_bytes = int64_t{200} << 20;
  return options;
}

// Jobs on the largest bundled case: cancellation mid-job and a full queue.
TEST(ServiceSlow, CancelMidJobAndQueueFull) {
  SHELLSMOOTH_REQUIRE_CASE(dir, "casting_ribs_large");
  ServiceOptions options = SmallOptions();
  options.threads = 1;
  options.max_queue = 0;
  InProcessServer server(options);
  v1::UploadSpec spec = DefaultSpec();
  const auto parts =
      MakeParts(&spec, testing::ReadFileContent(testing::CaseGeometry(dir)), testing::ReadFileContent(testing::CaseMesh(dir)), 1 << 20);
  v1::Job running;
  ASSERT_TRUE(Submit(server.stub(), parts, &running).ok());
  v1::Job refused;
  grpc::Status full = Submit(server.stub(), parts, &refused);
  EXPECT_EQ(full.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED) << full.error_message();
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  grpc::ClientContext cancel_context;
  v1::CancelJobRequest cancel;
  cancel.set_name(running.name());
  v1::CancelJobResponse cancelled;
  const auto start = std::chrono::steady_clock::now();
  ASSERT_TRUE(server.stub().CancelJob(&cancel_context, cancel, &cancelled).ok());
  v1::GetJobRequest get;
  get.set_name(running.name());
  v1::GetJobResponse got;
  for (;;) {
    grpc::ClientContext context;
    ASSERT_TRUE(server.stub().GetJob(&context, get, &got).ok());
    if (got.job().done()) break;
    ASSERT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(10));
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  EXPECT_EQ(got.job().state(), v1::JOB_STATE_CANCELLED);
  EXPECT_EQ(got.job().error_code(), static_cast<int>(grpc::StatusCode::CANCELLED));
  std::cout << "cancelled after "
            << std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count()
            << " s\n";
}

double SecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// Polls GetJob until the job is done (or `limit` passes); returns the last snapshot.
v1::Job WaitJob(v1::SmoothingService::Stub& stub, const std::string& name,
                std::chrono::seconds limit) {
  const auto start = std::chrono::steady_clock::now();
  v1::GetJobRequest get;
  get.set_name(name);
  v1::GetJobResponse got;
  for (;;) {
    grpc::ClientContext context;
    EXPECT_TRUE(stub.GetJob(&context, get, &got).ok());
    if (got.job().done() || std::chrono::steady_clock::now() - start > limit) return got.job();
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

// A Smooth call whose client deadline passes while the large job runs ends with
// DEADLINE_EXCEEDED promptly, and the server stops the work: with one worker and no queue, a
// following job is accepted (the worker is free again) and completes.
TEST(ServiceSlow, SmoothDeadlineStopsTheJobAndFreesTheWorker) {
  SHELLSMOOTH_REQUIRE_CASE(dir, "casting_ribs_large");
  ServiceOptions options = SmallOptions();
  options.threads = 1;
  options.max_queue = 0;
  InProcessServer server(options);
  // Initialise the geometry first (no deadline) so the deadline falls inside the smoothing.
  v1::UploadGeometryResponse uploaded;
  ASSERT_TRUE(Upload(server.stub(), MakeParts(nullptr, testing::ReadFileContent(testing::CaseGeometry(dir)), "",
                                              1 << 20),
                     &uploaded)
                  .ok());
  v1::UploadSpec spec = DefaultSpec();
  spec.set_geometry_hash(uploaded.geometry_hash());
  // Long enough to outlast the deadline on any machine: 30 global iterations of the local scheme
  // with a convergence threshold no entity reaches (every curve and face stays active in every
  // iteration), then the local stage. The default job on this case takes ≈ 2 s.
  spec.mutable_options()->set_stage(v1::STAGE_BOTH);
  spec.mutable_options()->set_scheme(v1::SCHEME_LOCAL);
  spec.mutable_options()->set_iterations(30);
  spec.mutable_options()->set_convergence(1e-9);
  const std::string mesh = testing::ReadFileContent(testing::CaseMesh(dir));
  const auto parts = MakeParts(&spec, "", mesh, 1 << 20);

  constexpr double kDeadlineS = 3.0;
  grpc::ClientContext context;
  const auto start = std::chrono::steady_clock::now();
  context.set_deadline(std::chrono::system_clock::now() +
                       std::chrono::milliseconds(static_cast<int>(kDeadlineS * 1000)));
  auto stream = server.stub().Smooth(&context);
  for (const v1::UploadPart& part : parts) {
    v1::SmoothRequest request;
    *request.mutable_upload() = part;
    if (!stream->Write(request)) break;
  }
  stream->WritesDone();
  bool accepted = false;
  bool report = false;
  v1::SmoothResponse response;
  while (stream->Read(&response)) {
    accepted = accepted || response.event().has_accepted();
    report = report || response.event().has_report();
  }
  const grpc::Status status = stream->Finish();
  const double ended_s = SecondsSince(start);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::DEADLINE_EXCEEDED) << status.error_message();
  EXPECT_TRUE(accepted) << "the deadline passed before the job started; the test is void";
  EXPECT_FALSE(report) << "the job finished within the deadline; the test is void";
  EXPECT_LT(ended_s, kDeadlineS + 1.0);

  // The worker is freed: a following job is accepted (max_queue 0 → only when a worker is
  // idle) within a few seconds of the deadline and runs to completion.
  const std::string sample_geometry =
      testing::ReadFileContent(testing::CaseGeometry(shellsmooth::testing::BundledSampleDir()));
  const std::string sample_mesh =
      testing::ReadFileContent(testing::CaseMesh(shellsmooth::testing::BundledSampleDir()));
  v1::UploadSpec small_spec = DefaultSpec();
  const auto small_parts = MakeParts(&small_spec, sample_geometry, sample_mesh);
  v1::Job next;
  grpc::Status submitted;
  for (;;) {
    submitted = Submit(server.stub(), small_parts, &next);
    if (submitted.error_code() != grpc::StatusCode::RESOURCE_EXHAUSTED) break;
    ASSERT_LT(SecondsSince(start), kDeadlineS + 5.0) << "the worker was not freed";
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  const double freed_s = SecondsSince(start);
  ASSERT_TRUE(submitted.ok()) << submitted.error_message();
  const v1::Job finished = WaitJob(server.stub(), next.name(), std::chrono::seconds(60));
  EXPECT_EQ(finished.state(), v1::JOB_STATE_SUCCEEDED) << finished.error_message();
  std::cout << "Smooth deadline " << kDeadlineS << " s: call ended after " << ended_s
            << " s, worker free again after " << freed_s << " s\n";
}

// A WatchJob call with a short deadline on a long job ends with DEADLINE_EXCEEDED promptly;
// the watched job is not owned by the watcher, so it keeps running until cancelled.
TEST(ServiceSlow, WatchJobDeadline) {
  SHELLSMOOTH_REQUIRE_CASE(dir, "casting_ribs_large");
  ServiceOptions options = SmallOptions();
  options.threads = 1;
  options.max_queue = 0;
  InProcessServer server(options);
  v1::UploadSpec spec = DefaultSpec();
  const auto parts =
      MakeParts(&spec, testing::ReadFileContent(testing::CaseGeometry(dir)), testing::ReadFileContent(testing::CaseMesh(dir)), 1 << 20);
  v1::Job job;
  ASSERT_TRUE(Submit(server.stub(), parts, &job).ok());

  constexpr double kDeadlineS = 1.0;
  grpc::ClientContext context;
  const auto start = std::chrono::steady_clock::now();
  context.set_deadline(std::chrono::system_clock::now() +
                       std::chrono::milliseconds(static_cast<int>(kDeadlineS * 1000)));
  v1::WatchJobRequest watch;
  watch.set_name(job.name());
  auto reader = server.stub().WatchJob(&context, watch);
  v1::WatchJobResponse event;
  bool report = false;
  while (reader->Read(&event)) report = report || event.event().has_report();
  const grpc::Status status = reader->Finish();
  const double ended_s = SecondsSince(start);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::DEADLINE_EXCEEDED) << status.error_message();
  EXPECT_FALSE(report);
  EXPECT_LT(ended_s, kDeadlineS + 0.5);

  v1::GetJobRequest get;
  get.set_name(job.name());
  v1::GetJobResponse got;
  grpc::ClientContext get_context;
  ASSERT_TRUE(server.stub().GetJob(&get_context, get, &got).ok());
  EXPECT_FALSE(got.job().done()) << "a watcher's deadline must not end the job";

  grpc::ClientContext cancel_context;
  v1::CancelJobRequest cancel;
  cancel.set_name(job.name());
  v1::CancelJobResponse cancelled;
  ASSERT_TRUE(server.stub().CancelJob(&cancel_context, cancel, &cancelled).ok());
  const v1::Job finished = WaitJob(server.stub(), job.name(), std::chrono::seconds(10));
  EXPECT_EQ(finished.state(), v1::JOB_STATE_CANCELLED);
  std::cout << "WatchJob deadline " << kDeadlineS << " s: call ended after " << ended_s
            << " s\n";
}

}  // namespace
}  // namespace shellsmooth::server::testing
