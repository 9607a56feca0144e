// Slow in-process service tests on the largest shared case (label: slow).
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

// Jobs on the largest shared case: cancellation mid-job and a full queue.
TEST(ServiceSlow, CancelMidJobAndQueueFull) {
  SHELLSMOOTH_REQUIRE_CASE(dir, "casting_ribs_large");
  ServiceOptions options = SmallOptions();
  options.threads = 1;
  options.max_queue = 0;
  InProcessServer server(options);
  v1::UploadSpec spec = DefaultSpec();
  const auto parts =
      MakeParts(&spec, ReadBytes(dir / "geometry.msh"), ReadBytes(dir / "mesh.msh"), 1 << 20);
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

}  // namespace
}  // namespace shellsmooth::server::testing
