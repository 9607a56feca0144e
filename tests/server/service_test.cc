// In-process tests of every RPC of shellsmooth.v1.SmoothingService (docs/api.md).
#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <future>
#include <iterator>
#include <optional>
#include <sstream>
#include <thread>

#include <unistd.h>

#include "client/remote/remote_client.h"
#include "core/brep/brep_builder.h"
#include "core/common/gzip.h"
#include "core/io/mesh_files.h"
#include "core/io/msh_reader.h"
#include "core/io/nastran_reader.h"
#include "core/mesh/mesh_builder.h"
#include "core/pipeline/smooth_mesh.h"
#include "google/protobuf/util/message_differencer.h"
#include "proto/convert/quality_convert.h"
#include "proto/convert/smoothing_convert.h"
#include "server/content_hash.h"
#include "server/state_store.h"
#include "tests/common/gzip_bomb.h"
#include "tests/common/test_files.h"
#include "tests/server/service_test_support.h"

namespace shellsmooth::server::testing {
namespace {

using ::shellsmooth::testing::BundledSampleDir;

std::string SampleGeometry() {
  return testing::ReadFileContent(testing::CaseGeometry(BundledSampleDir()));
}
std::string SampleMesh() { return testing::ReadFileContent(testing::CaseMesh(BundledSampleDir())); }

v1::UploadSpec DefaultSpec() {
  v1::UploadSpec spec;
  spec.set_label("smoke");
  return spec;
}

ServiceOptions SmallOptions() {
  ServiceOptions options;
  options.threads = 2;
  options.max_queue = 8;
  options.max_upload_bytes = int64_t{200} << 20;
  return options;
}

ShellMesh ParseMesh(const std::string& bytes) {
  auto doc = ReadMsh(bytes, "result");
  EXPECT_TRUE(doc.ok()) << doc.status();
  auto mesh = BuildShellMesh(*doc, "result");
  EXPECT_TRUE(mesh.ok()) << mesh.status();
  return *mesh;
}

TEST(Sha256, KnownVectors) {
  EXPECT_EQ(Sha256Hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(Sha256Hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(Sha256Hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  Sha256 incremental;  // same digest when fed in odd pieces
  const std::string million(1000000, 'a');
  for (size_t i = 0; i < million.size(); i += 777) incremental.Update(million.substr(i, 777));
  EXPECT_EQ(incremental.HexDigest(),
            "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
}

// A job cancelled while it waits in the queue ends CANCELLED at once, without waiting for a
// worker; the worker that later pops it skips it.
TEST(JobManager, CancelledQueuedJobEndsCancelledAtOnce) {
  JobRunner runner(/*threads=*/1, /*max_queue=*/2);
  MemoryBudget budget(MemoryLimits{});
  GeometryCache cache(&budget);
  JobManager jobs(&runner, &cache, &budget, JobManagerOptions{});
  std::promise<void> release;
  std::shared_future<void> gate = release.get_future().share();
  std::atomic<bool> blocker_started{false};
  ASSERT_TRUE(runner
                  .Submit([&blocker_started, gate] {
                    blocker_started = true;
                    gate.wait();
                  })
                  .ok());
  while (!blocker_started) std::this_thread::sleep_for(std::chrono::milliseconds(1));

  absl::StatusOr<std::shared_ptr<Job>> job = jobs.Start(JobInput(), "", /*listed=*/true);
  ASSERT_TRUE(job.ok()) << job.status();
  EXPECT_EQ((*job)->Snapshot().state(), v1::JOB_STATE_QUEUED);
  EXPECT_FALSE((*job)->done());
  (*job)->RequestCancel();
  const v1::Job snapshot = (*job)->Snapshot();  // no wait: the worker is still blocked
  EXPECT_TRUE(snapshot.done());
  EXPECT_EQ(snapshot.state(), v1::JOB_STATE_CANCELLED);
  EXPECT_EQ(snapshot.error_code(), static_cast<int>(absl::StatusCode::kCancelled));
  EXPECT_NE(snapshot.error_message().find((*job)->name()), std::string::npos);
  EXPECT_EQ(runner.queued(), 1);

  release.set_value();
  ASSERT_TRUE(runner.WaitIdle(absl::Seconds(10)));
  // Running the job (it has no geometry) would have ended it FAILED / INTERNAL.
  EXPECT_EQ((*job)->Snapshot().state(), v1::JOB_STATE_CANCELLED);
  EXPECT_EQ((*job)->error().code(), absl::StatusCode::kCancelled);
  EXPECT_FALSE((*job)->MarkRunning());
}

// The finish hook runs once, before the end is visible: a reader that sees the job finished
// may rely on what the hook did (the state directory's outcome on disk).
TEST(Job, FinishHookRunsOnceBeforeTheEndIsVisible) {
  for (int how = 0; how < 3; ++how) {
    auto job = std::make_shared<Job>("jobs/t-1", "", "lbl", v1::FILE_FORMAT_MSH);
    int calls = 0;
    bool seen_done = true;
    v1::JobState seen_state = v1::JOB_STATE_UNSPECIFIED, hook_state = v1::JOB_STATE_UNSPECIFIED;
    std::string hook_result;
    job->SetFinishHook([&](const std::string& name, const JobOutcome& outcome) {
      ++calls;
      EXPECT_EQ(name, "jobs/t-1");
      seen_done = job->done();  // the job's lock is not held during the hook
      seen_state = job->state();
      hook_state = outcome.state;
      hook_result = outcome.result;
    });
    if (how == 0) {
      ASSERT_TRUE(job->MarkRunning());
      job->Succeed(v1::SmoothingReport(), "result bytes");
      job->Fail(absl::InternalError("too late"));  // no effect, no second call
      EXPECT_EQ(hook_state, v1::JOB_STATE_SUCCEEDED);
      EXPECT_EQ(hook_result, "result bytes");
      EXPECT_EQ(seen_state, v1::JOB_STATE_RUNNING);
    } else if (how == 1) {
      ASSERT_TRUE(job->MarkRunning());
      job->Fail(absl::InvalidArgumentError("bad"));
      EXPECT_EQ(hook_state, v1::JOB_STATE_FAILED);
      EXPECT_EQ(seen_state, v1::JOB_STATE_RUNNING);
    } else {
      job->RequestCancel();  // queued: ends at once
      job->RequestCancel();
      EXPECT_EQ(hook_state, v1::JOB_STATE_CANCELLED);
      EXPECT_EQ(seen_state, v1::JOB_STATE_QUEUED);
      EXPECT_FALSE(job->MarkRunning());
    }
    EXPECT_EQ(calls, 1) << how;
    EXPECT_FALSE(seen_done) << how;
    EXPECT_TRUE(job->done()) << how;
    EXPECT_EQ(job->state(), hook_state) << how;
  }
}

// With a state directory, a job seen finished already has its outcome on disk: a crash right
// after GetJob said CANCELLED / FAILED cannot bring the job back as queued.
TEST(JobManager, StoredJobSeenFinishedHasItsOutcomeOnDisk) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() /
                                    ("shellsmooth_outcome_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  auto store = StateStore::Open(dir);
  ASSERT_TRUE(store.ok()) << store.status();
  JobRunner runner(/*threads=*/1, /*max_queue=*/4);
  MemoryBudget budget(MemoryLimits{});
  GeometryCache cache(&budget);
  JobManagerOptions options;
  options.store = store->get();
  JobManager jobs(&runner, &cache, &budget, options);
  std::promise<void> release;
  std::shared_future<void> gate = release.get_future().share();
  ASSERT_TRUE(runner.Submit([gate] { gate.wait(); }).ok());  // the worker is busy

  auto outcome_of = [&](const std::string& name) -> std::optional<v1::JobState> {
    std::vector<std::string> problems;
    for (LoadedJob& loaded : (*store)->LoadAll(&problems)) {
      if (loaded.job.name == name && loaded.outcome.has_value() && loaded.outcome->ok()) {
        return (*loaded.outcome)->state;
      }
    }
    return std::nullopt;
  };
  JobInput cancelled_input, failed_input;
  cancelled_input.stored_upload = failed_input.stored_upload = "upload bytes";
  absl::StatusOr<std::shared_ptr<Job>> cancelled = jobs.Start(std::move(cancelled_input), "", true);
  absl::StatusOr<std::shared_ptr<Job>> failed = jobs.Start(std::move(failed_input), "", true);
  ASSERT_TRUE(cancelled.ok() && failed.ok());
  EXPECT_FALSE(outcome_of((*cancelled)->name()).has_value());  // queued: no outcome
  (*cancelled)->RequestCancel();
  ASSERT_TRUE((*cancelled)->done());  // at once, while the worker is still busy
  EXPECT_EQ(outcome_of((*cancelled)->name()), v1::JOB_STATE_CANCELLED);

  release.set_value();
  ASSERT_TRUE((*failed)->WaitDone(absl::Seconds(30)));  // no geometry: FAILED / INTERNAL
  EXPECT_EQ(outcome_of((*failed)->name()), v1::JOB_STATE_FAILED);
  ASSERT_TRUE(runner.WaitIdle(absl::Seconds(10)));
  std::filesystem::remove_all(dir);
}

// The proto's min_edge_ratio floors both stages' shortest edges (--min-edge-ratio too).
TEST(Convert, MinEdgeRatioReachesBothStages) {
  v1::SmoothOptions in;
  in.set_min_edge_ratio(0.3);
  auto options = FromProto(in);
  ASSERT_TRUE(options.ok()) << options.status();
  EXPECT_EQ(options->min_edge_ratio, 0.3);
  EXPECT_EQ(GlobalStageOptions(*options).min_edge_ratio, 0.3);
  EXPECT_EQ(LocalStageOptions(*options).min_edge_ratio, 0.3);
  v1::SmoothOptions written;
  ToProto(*options, &written);
  EXPECT_EQ(written.min_edge_ratio(), 0.3);
  auto defaults = FromProto(v1::SmoothOptions());
  ASSERT_TRUE(defaults.ok()) << defaults.status();
  EXPECT_EQ(defaults->min_edge_ratio, kDefaultMinEdgeRatio);
}

// The proto's constraints_never_worse reaches the local stage and back (off by default).
TEST(Convert, ConstraintsNeverWorseRoundTrips) {
  v1::SmoothOptions in;
  in.set_constraints_never_worse(true);
  auto options = FromProto(in);
  ASSERT_TRUE(options.ok()) << options.status();
  EXPECT_TRUE(options->local.constraints_never_worse);
  v1::SmoothOptions back;
  ToProto(*options, &back);
  EXPECT_TRUE(back.constraints_never_worse());
  auto defaults = FromProto(v1::SmoothOptions());
  ASSERT_TRUE(defaults.ok()) << defaults.status();
  EXPECT_FALSE(defaults->local.constraints_never_worse);
}

TEST(Service, EvaluateQualityMatchesLocalReport) {
  InProcessServer server(SmallOptions());
  v1::EvaluateQualityResponse response;
  grpc::Status status =
      Evaluate(server.stub(), MakeParts(nullptr, SampleGeometry(), SampleMesh()), &response);
  ASSERT_TRUE(status.ok()) << status.error_message();
  auto brep = BuildBrep(*ReadMsh(SampleGeometry(), "g"), "g");
  auto mesh = BuildShellMesh(*ReadMsh(SampleMesh(), "m"), "m");
  ASSERT_TRUE(brep.ok() && mesh.ok());
  auto local = quality::EvaluateMesh(*mesh, &*brep, quality::Thresholds());
  ASSERT_TRUE(local.ok());
  v1::QualityReport expected;
  ToProto(local->report, &expected);
  EXPECT_TRUE(google::protobuf::util::MessageDifferencer::Equals(expected, response.report()));
  EXPECT_EQ(response.report().elements(), mesh->NumElements());
  EXPECT_TRUE(response.report().has_inverted());
}

// Gzip file bytes are inflated by the server: the same report as plain bytes. A gzip bomb is
// answered RESOURCE_EXHAUSTED with the upload-limit message, and the server keeps serving.
TEST(Service, GzipUploadsAreInflatedWithinTheUploadLimit) {
  InProcessServer server(SmallOptions());
  const std::string gz_geometry =
      ::shellsmooth::testing::ReadFileBytes(CaseGeometry(BundledSampleDir()));
  const std::string gz_mesh = ::shellsmooth::testing::ReadFileBytes(CaseMesh(BundledSampleDir()));
  ASSERT_TRUE(IsGzip(gz_geometry) && IsGzip(gz_mesh));
  v1::EvaluateQualityResponse plain, packed;
  ASSERT_TRUE(
      Evaluate(server.stub(), MakeParts(nullptr, SampleGeometry(), SampleMesh()), &plain).ok());
  grpc::Status status = Evaluate(server.stub(), MakeParts(nullptr, gz_geometry, gz_mesh), &packed);
  ASSERT_TRUE(status.ok()) << status.error_message();
  EXPECT_TRUE(google::protobuf::util::MessageDifferencer::Equals(plain.report(), packed.report()));

  v1::EvaluateQualityResponse refused;
  status = Evaluate(server.stub(),
                    MakeParts(nullptr, gz_geometry, ::shellsmooth::testing::GzipZeroBomb(1024)),
                    &refused);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED) << status.error_message();
  EXPECT_NE(status.error_message().find("--max-upload-bytes"), std::string::npos)
      << status.error_message();
  ASSERT_TRUE(Evaluate(server.stub(), MakeParts(nullptr, gz_geometry, gz_mesh), &packed).ok());
}

// EvaluateQuality runs on the bounded job pool, not on the handler thread: with the only worker
// busy and no queue it is refused RESOURCE_EXHAUSTED; once the worker is free it answers.
TEST(Service, EvaluateQualityRunsOnTheBoundedPool) {
  ServiceOptions options = SmallOptions();
  options.threads = 1;
  options.max_queue = 0;
  InProcessServer server(options);
  std::promise<void> release;
  std::shared_future<void> gate = release.get_future().share();
  std::atomic<bool> blocker_started{false};
  ASSERT_TRUE(server.service()
                  .runner()
                  .Submit([&blocker_started, gate] {
                    blocker_started = true;
                    gate.wait();
                  })
                  .ok());
  while (!blocker_started) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  const auto parts = MakeParts(nullptr, SampleGeometry(), SampleMesh());
  v1::EvaluateQualityResponse refused;
  grpc::Status busy = Evaluate(server.stub(), parts, &refused);
  EXPECT_EQ(busy.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED) << busy.error_message();
  release.set_value();
  ASSERT_TRUE(server.service().runner().WaitIdle(absl::Seconds(10)));
  v1::EvaluateQualityResponse answered;
  grpc::Status ok = Evaluate(server.stub(), parts, &answered);
  ASSERT_TRUE(ok.ok()) << ok.error_message();
  EXPECT_GT(answered.report().elements(), 0);
}

TEST(Service, SmoothMatchesLocalModeNodeForNode) {
  InProcessServer server(SmallOptions());
  v1::UploadSpec spec = DefaultSpec();
  SmoothCall call = CallSmooth(server.stub(), MakeParts(&spec, SampleGeometry(), SampleMesh()));
  ASSERT_TRUE(call.status.ok()) << call.status.error_message();
  EXPECT_TRUE(call.accepted);
  EXPECT_GT(call.progress_events, 0);
  ASSERT_FALSE(call.result.empty());
  // Local mode: the same core calls in-process.
  auto brep = BuildBrep(*ReadMsh(SampleGeometry(), "g"), "g");
  auto mesh = BuildShellMesh(*ReadMsh(SampleMesh(), "m"), "m");
  ASSERT_TRUE(brep.ok() && mesh.ok());
  auto prepared = PrepareGeometry(std::move(*brep));
  ASSERT_TRUE(prepared.ok());
  auto options = FromProto(v1::SmoothOptions());
  ASSERT_TRUE(options.ok());
  auto local = SmoothMesh(*mesh, *prepared, *options);
  ASSERT_TRUE(local.ok()) << local.status();
  const ShellMesh remote = ParseMesh(call.result);
  ASSERT_EQ(remote.NumNodes(), local->mesh.NumNodes());
  int moved = 0;
  for (int32_t i = 0; i < remote.NumNodes(); ++i) {
    EXPECT_EQ(remote.node_tags[i], local->mesh.node_tags[i]);
    EXPECT_EQ(remote.xyz[i], local->mesh.xyz[i]) << "node " << remote.node_tags[i];
    if (remote.xyz[i] != mesh->xyz[i]) ++moved;
  }
  EXPECT_GT(moved, 0) << "smoothing moved no node";
  EXPECT_EQ(call.report.after().elements(), mesh->NumElements());
  EXPECT_EQ(call.report.iterations_size(), static_cast<int>(local->iterations.size()));
  // The global stage's diagnostics reach the report.
  const v1::GlobalDiagnostics& d = call.report.global_diagnostics();
  EXPECT_EQ(d.restored_nodes(), local->global.restored_nodes);
  EXPECT_EQ(d.lift_undone(), local->global.lift_undone);
  EXPECT_EQ(d.held_face_nodes(), 0);
  EXPECT_EQ(d.face_errors(), 0);
  EXPECT_EQ(d.max_lift_deviation(), local->max_lift_deviation);
  EXPECT_GT(d.max_lift_deviation(), 0.0);
}

// SmoothOptions.fixed_node_tags: the anchored nodes come back bit-identical, the rest moves as
// in local mode with the same fixed nodes, the report counts them; a tag not in the mesh is
// INVALID_ARGUMENT naming it.
TEST(Service, FixedNodeTagsStayWhereTheyAre) {
  InProcessServer server(SmallOptions());
  auto mesh = BuildShellMesh(*ReadMsh(SampleMesh(), "m"), "m");
  ASSERT_TRUE(mesh.ok());
  v1::UploadSpec free_spec = DefaultSpec();
  SmoothCall free_call = CallSmooth(server.stub(),
                                    MakeParts(&free_spec, SampleGeometry(), SampleMesh()));
  ASSERT_TRUE(free_call.status.ok()) << free_call.status.error_message();
  const ShellMesh free_result = ParseMesh(free_call.result);
  // Anchor every third node that smoothing moves.
  std::vector<int32_t> anchored;
  for (int32_t i = 0; i < mesh->NumNodes(); ++i) {
    if (free_result.xyz[i] != mesh->xyz[i] && anchored.size() < 1000 && i % 3 == 0) {
      anchored.push_back(i);
    }
  }
  ASSERT_GT(anchored.size(), 3u);
  v1::UploadSpec spec = DefaultSpec();
  for (int32_t i : anchored) spec.mutable_options()->add_fixed_node_tags(mesh->node_tags[i]);
  spec.mutable_options()->add_fixed_node_tags(mesh->node_tags[anchored[0]]);  // repeats are fine
  SmoothCall call = CallSmooth(server.stub(), MakeParts(&spec, SampleGeometry(), SampleMesh()));
  ASSERT_TRUE(call.status.ok()) << call.status.error_message();
  const ShellMesh result = ParseMesh(call.result);
  for (int32_t i : anchored) EXPECT_EQ(result.xyz[i], mesh->xyz[i]) << "node " << mesh->node_tags[i];
  ASSERT_TRUE(call.report.has_fixed_nodes());
  EXPECT_EQ(call.report.fixed_nodes().total(), static_cast<int64_t>(anchored.size()));
  ASSERT_EQ(call.report.fixed_nodes().by_reason_size(), 1);
  EXPECT_EQ(call.report.fixed_nodes().by_reason(0).reason(), "fixed_node_tags");
  // Local mode with the same fixed nodes gives the same mesh.
  auto brep = BuildBrep(*ReadMsh(SampleGeometry(), "g"), "g");
  ASSERT_TRUE(brep.ok());
  auto prepared = PrepareGeometry(std::move(*brep));
  ASSERT_TRUE(prepared.ok());
  auto options = FromProto(spec.options());
  ASSERT_TRUE(options.ok());
  options->fixed_nodes = anchored;
  auto local = SmoothMesh(*mesh, *prepared, *options);
  ASSERT_TRUE(local.ok()) << local.status();
  for (int32_t i = 0; i < result.NumNodes(); ++i) {
    EXPECT_EQ(result.xyz[i], local->mesh.xyz[i]) << "node " << result.node_tags[i];
  }

  v1::UploadSpec bad = DefaultSpec();
  bad.mutable_options()->add_fixed_node_tags(mesh->node_tags[0]);
  bad.mutable_options()->add_fixed_node_tags(987654321);
  SmoothCall refused = CallSmooth(server.stub(), MakeParts(&bad, SampleGeometry(), SampleMesh()));
  EXPECT_EQ(refused.status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(refused.status.error_message().find("fixed_node_tags[1]: node tag 987654321"),
            std::string::npos)
      << refused.status.error_message();
}

// The local stage's diagnostics (the elements still failing, those no node move can fix)
// reach the report as in local mode. A target no element can meet makes every element fail.
TEST(Service, LocalDiagnosticsReachTheReport) {
  InProcessServer server(SmallOptions());
  v1::UploadSpec spec = DefaultSpec();
  v1::SmoothOptions* o = spec.mutable_options();
  o->set_stage(v1::STAGE_BOTH);
  o->mutable_target()->set_metric("min_edge_length");
  o->mutable_target()->set_comparison(v1::MetricBound::COMPARISON_GREATER);
  o->mutable_target()->set_value(1e9);
  o->set_local_iterations(1);
  SmoothCall call = CallSmooth(server.stub(), MakeParts(&spec, SampleGeometry(), SampleMesh()));
  ASSERT_TRUE(call.status.ok()) << call.status.error_message();
  auto brep = BuildBrep(*ReadMsh(SampleGeometry(), "g"), "g");
  auto mesh = BuildShellMesh(*ReadMsh(SampleMesh(), "m"), "m");
  ASSERT_TRUE(brep.ok() && mesh.ok());
  auto prepared = PrepareGeometry(std::move(*brep));
  ASSERT_TRUE(prepared.ok());
  auto options = FromProto(*o);
  ASSERT_TRUE(options.ok()) << options.status();
  auto local = SmoothMesh(*mesh, *prepared, *options);
  ASSERT_TRUE(local.ok()) << local.status();
  const v1::LocalDiagnostics& d = call.report.local_diagnostics();
  ASSERT_EQ(d.failing_elements_size(), mesh->NumElements());
  ASSERT_EQ(local->local.failing_elements.size(), static_cast<size_t>(mesh->NumElements()));
  for (int i = 0; i < d.failing_elements_size(); ++i) {
    EXPECT_EQ(d.failing_elements(i), local->local.failing_elements[i]);
    EXPECT_EQ(d.failing_elements(i), mesh->element_tags[i]);
  }
  // Every element of the bundled strip has a face node, so none is locked.
  EXPECT_EQ(d.locked_elements_size(), 0);
  EXPECT_TRUE(local->local.locked_elements.empty());
}

// A Nastran mesh (no classification) is classified by projection on the server as in local
// mode; the result comes back as Nastran (the input's format) with the same nodes as the .msh
// mesh gives, up to the 16 digits of the large-field GRID cards.
TEST(Service, SmoothAcceptsANastranMesh) {
  InProcessServer server(SmallOptions());
  auto mesh = BuildShellMesh(*ReadMsh(SampleMesh(), "m"), "m");
  ASSERT_TRUE(mesh.ok());
  std::ostringstream bdf;
  ASSERT_TRUE(WriteMesh(*mesh, MeshFileFormat::kNastran, bdf).ok());
  v1::UploadSpec spec = DefaultSpec();
  SmoothCall call = CallSmooth(server.stub(), MakeParts(&spec, SampleGeometry(), bdf.str(),
                                                        64 << 10, v1::FILE_FORMAT_NASTRAN));
  ASSERT_TRUE(call.status.ok()) << call.status.error_message();
  ASSERT_FALSE(call.result.empty());
  auto remote = ReadNastran(call.result, "result");
  ASSERT_TRUE(remote.ok()) << remote.status();
  SmoothCall reference =
      CallSmooth(server.stub(), MakeParts(&spec, SampleGeometry(), SampleMesh()));
  ASSERT_TRUE(reference.status.ok()) << reference.status.error_message();
  const ShellMesh want = ParseMesh(reference.result);
  ASSERT_EQ(remote->NumNodes(), want.NumNodes());
  double worst = 0.0;
  for (int32_t i = 0; i < want.NumNodes(); ++i) {
    const int32_t j = remote->NodeIndex(want.node_tags[i]);
    ASSERT_GE(j, 0);
    worst = std::max(worst, (remote->xyz[j] - want.xyz[i]).norm());
  }
  EXPECT_LT(worst, 1e-9);                               // the strip is ~20 units long
  EXPECT_EQ(remote->element_face, mesh->element_face);  // PIDs (= face tags here) kept
  EXPECT_EQ(call.report.after().inverted(), 0);
}

TEST(Service, JobLifecycleWithSeveralWatchers) {
  InProcessServer server(SmallOptions());
  v1::UploadSpec spec = DefaultSpec();
  v1::Job job;
  grpc::Status status =
      Submit(server.stub(), MakeParts(&spec, SampleGeometry(), SampleMesh()), &job);
  ASSERT_TRUE(status.ok()) << status.error_message();
  ASSERT_EQ(job.name().rfind("jobs/", 0), 0u);
  EXPECT_EQ(job.label(), "smoke");

  auto watch = [&](std::vector<std::string>* seen, bool* got_report) {
    grpc::ClientContext context;
    v1::WatchJobRequest request;
    request.set_name(job.name());
    auto reader = server.stub().WatchJob(&context, request);
    v1::WatchJobResponse response;
    while (reader->Read(&response)) {
      if (response.event().has_progress())
        seen->push_back(response.event().progress().SerializeAsString());
      if (response.event().has_report()) *got_report = true;
    }
    return reader->Finish();
  };
  std::vector<std::vector<std::string>> seen(3);
  bool reports[3] = {false, false, false};
  std::vector<std::thread> watchers;
  for (int i = 0; i < 3; ++i) {
    watchers.emplace_back([&, i] { EXPECT_TRUE(watch(&seen[i], &reports[i]).ok()); });
  }
  for (std::thread& t : watchers) t.join();
  // A late watcher (the job is done) gets the whole history.
  std::vector<std::string> late;
  bool late_report = false;
  ASSERT_TRUE(watch(&late, &late_report).ok());
  EXPECT_FALSE(late.empty());
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(seen[i], late) << "watcher " << i;
    EXPECT_TRUE(reports[i]);
  }
  EXPECT_TRUE(late_report);

  grpc::ClientContext get_context;
  v1::GetJobRequest get;
  get.set_name(job.name());
  v1::GetJobResponse got;
  ASSERT_TRUE(server.stub().GetJob(&get_context, get, &got).ok());
  EXPECT_EQ(got.job().state(), v1::JOB_STATE_SUCCEEDED);
  EXPECT_TRUE(got.job().done());
  EXPECT_GT(got.job().result_bytes(), 0);

  grpc::ClientContext result_context;
  v1::GetResultRequest result_request;
  result_request.set_name(job.name());
  auto reader = server.stub().GetResult(&result_context, result_request);
  v1::GetResultResponse part;
  std::string result;
  bool report = false;
  while (reader->Read(&part)) {
    if (part.event().has_report()) report = true;
    if (part.event().has_result()) result += part.event().result().file_bytes();
  }
  ASSERT_TRUE(reader->Finish().ok());
  EXPECT_TRUE(report);
  EXPECT_EQ(static_cast<int64_t>(result.size()), got.job().result_bytes());
  // Same bytes as the stateless call.
  SmoothCall call = CallSmooth(server.stub(), MakeParts(&spec, SampleGeometry(), SampleMesh()));
  EXPECT_EQ(call.result, result);

  grpc::ClientContext list_context;
  v1::ListJobsResponse list;
  ASSERT_TRUE(server.stub().ListJobs(&list_context, v1::ListJobsRequest(), &list).ok());
  ASSERT_EQ(list.jobs_size(), 1);  // the Smooth call is stateless: not listed
  EXPECT_EQ(list.jobs(0).name(), job.name());

  grpc::ClientContext delete_context;
  v1::DeleteJobRequest del;
  del.set_name(job.name());
  v1::DeleteJobResponse deleted;
  ASSERT_TRUE(server.stub().DeleteJob(&delete_context, del, &deleted).ok());
  grpc::ClientContext again;
  EXPECT_EQ(server.stub().GetJob(&again, get, &got).error_code(), grpc::StatusCode::NOT_FOUND);
}

TEST(Service, CacheHitSkipsGeometryInit) {
  InProcessServer server(SmallOptions());
  const std::string geometry = SampleGeometry();
  v1::UploadGeometryResponse first, second;
  ASSERT_TRUE(Upload(server.stub(), MakeParts(nullptr, geometry, ""), &first).ok());
  EXPECT_EQ(first.geometry_hash(), Sha256Hex(geometry));
  EXPECT_FALSE(first.cached());
  EXPECT_GT(first.t_init(), 0.0);
  ASSERT_TRUE(Upload(server.stub(), MakeParts(nullptr, geometry, ""), &second).ok());
  EXPECT_TRUE(second.cached());
  EXPECT_EQ(second.t_init(), 0.0);
  const int64_t hits_before = server.service().cache_stats().hits;

  // A job naming the hash: no geometry sent, init skipped.
  v1::UploadSpec spec = DefaultSpec();
  spec.set_geometry_hash(first.geometry_hash());
  SmoothCall by_hash = CallSmooth(server.stub(), MakeParts(&spec, "", SampleMesh()));
  ASSERT_TRUE(by_hash.status.ok()) << by_hash.status.error_message();
  EXPECT_EQ(server.service().cache_stats().hits, hits_before + 1);
  v1::UploadSpec inline_spec = DefaultSpec();
  InProcessServer cold(SmallOptions());
  SmoothCall miss = CallSmooth(cold.stub(), MakeParts(&inline_spec, geometry, SampleMesh()));
  ASSERT_TRUE(miss.status.ok());
  SmoothCall hit = CallSmooth(cold.stub(), MakeParts(&inline_spec, geometry, SampleMesh()));
  ASSERT_TRUE(hit.status.ok());
  // That init was skipped shows in the cache counters, not in wall times (t_init of a hit
  // against a miss is a few ms either way and flipped under load).
  EXPECT_EQ(cold.service().cache_stats().hits, 1);
  EXPECT_EQ(cold.service().cache_stats().misses, 1);
  EXPECT_EQ(hit.result, miss.result);

  v1::UploadSpec unknown = DefaultSpec();
  unknown.set_geometry_hash(std::string(64, '0'));
  EXPECT_EQ(CallSmooth(server.stub(), MakeParts(&unknown, "", SampleMesh())).status.error_code(),
            grpc::StatusCode::NOT_FOUND);
}

TEST(Service, LargeGeometryInChunks) {
  // >= 50 MB: the sample geometry followed by an unknown section the MSH reader skips.
  std::string geometry = SampleGeometry();
  geometry += "$ShellsmoothPadding\n";
  const std::string line(99, 'x');
  while (geometry.size() < (size_t{52} << 20)) geometry += line + "\n";
  geometry += "$EndShellsmoothPadding\n";
  InProcessServer server(SmallOptions());
  v1::UploadSpec spec = DefaultSpec();
  SmoothCall call =
      CallSmooth(server.stub(), MakeParts(&spec, geometry, SampleMesh(), size_t{1} << 20));
  ASSERT_TRUE(call.status.ok()) << call.status.error_message();
  EXPECT_GT(call.progress_events, 0);
  EXPECT_FALSE(call.result.empty());
}

TEST(Service, MalformedRequestsGetTheRightCode) {
  ServiceOptions options = SmallOptions();
  options.max_upload_bytes = 1 << 20;
  InProcessServer server(options);
  v1::UploadSpec spec = DefaultSpec();
  const std::string geometry = SampleGeometry(), mesh = SampleMesh();
  auto code = [&](const std::vector<v1::UploadPart>& parts) {
    v1::Job job;
    return Submit(server.stub(), parts, &job);
  };
  // Missing spec.
  grpc::Status s = code(MakeParts(nullptr, geometry, mesh));
  EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(s.error_message().find("spec"), std::string::npos) << s.error_message();
  // Missing mesh.
  EXPECT_EQ(code(MakeParts(&spec, geometry, "")).error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  // Missing geometry.
  EXPECT_EQ(code(MakeParts(&spec, "", mesh)).error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  // First chunk without a format.
  std::vector<v1::UploadPart> no_format = MakeParts(&spec, geometry, mesh);
  no_format[1].mutable_geometry()->clear_format();
  EXPECT_EQ(code(no_format).error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  // An empty part.
  std::vector<v1::UploadPart> empty = MakeParts(&spec, geometry, mesh);
  empty.insert(empty.begin() + 1, v1::UploadPart());
  EXPECT_EQ(code(empty).error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  // Truncated mesh stream: the last chunks never arrive.
  s = code(MakeParts(&spec, geometry, mesh.substr(0, mesh.size() / 2)));
  EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(s.error_message().find("mesh upload"), std::string::npos) << s.error_message();
  // Oversized upload.
  EXPECT_EQ(code(MakeParts(&spec, std::string(2 << 20, ' '), mesh)).error_code(),
            grpc::StatusCode::RESOURCE_EXHAUSTED);
  // Bad options (unknown metric).
  v1::UploadSpec bad = spec;
  bad.mutable_options()->mutable_target()->set_metric("no_such_metric");
  EXPECT_EQ(code(MakeParts(&bad, geometry, mesh)).error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  // Bad options (an edge-weights value this server does not know, from a newer client).
  bad = spec;
  bad.mutable_options()->set_edge_weights(static_cast<v1::EdgeWeights>(42));
  s = code(MakeParts(&bad, geometry, mesh));
  EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(s.error_message().find("edge_weights"), std::string::npos) << s.error_message();
  // Bad options (global tuning out of range).
  bad = spec;
  bad.mutable_options()->set_min_edge_ratio(1.5);
  s = code(MakeParts(&bad, geometry, mesh));
  EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(s.error_message().find("min_edge_ratio"), std::string::npos) << s.error_message();
  bad = spec;
  bad.mutable_options()->set_max_face_node_valence(-3);
  s = code(MakeParts(&bad, geometry, mesh));
  EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(s.error_message().find("max_face_node_valence"), std::string::npos)
      << s.error_message();
  // Packed document: NaN coordinate and an element node out of range.
  auto doc = ReadMsh(mesh, "m");
  ASSERT_TRUE(doc.ok());
  v1::MeshDocument packed = ToProto(*doc);
  auto with_document = [&](const v1::MeshDocument& d) {
    std::vector<v1::UploadPart> parts = MakeParts(&spec, geometry, "");
    *parts.emplace_back().mutable_mesh()->mutable_document() = d;
    return code(parts);
  };
  EXPECT_TRUE(with_document(packed).ok());
  v1::MeshDocument nan = packed;
  nan.mutable_node_blocks(0)->set_xyz(0, std::nan(""));
  EXPECT_EQ(with_document(nan).error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  v1::MeshDocument out_of_range = packed;
  v1::ElementBlock* block =
      out_of_range.mutable_element_blocks(out_of_range.element_blocks_size() - 1);
  block->set_node_tags(0, 99999999);
  s = with_document(out_of_range);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(s.error_message().find("element"), std::string::npos) << s.error_message();
  // Unknown jobs.
  grpc::ClientContext context;
  v1::GetResultRequest request;
  request.set_name("jobs/nope");
  auto reader = server.stub().GetResult(&context, request);
  v1::GetResultResponse ignored;
  while (reader->Read(&ignored)) {
  }
  EXPECT_EQ(reader->Finish().error_code(), grpc::StatusCode::NOT_FOUND);
  // The server keeps serving.
  v1::EvaluateQualityResponse quality;
  EXPECT_TRUE(Evaluate(server.stub(), MakeParts(nullptr, geometry, mesh), &quality).ok());
}

TEST(Service, BearerToken) {
  ServiceOptions options = SmallOptions();
  options.auth_token = "s3cret";
  InProcessServer server(options);
  const auto parts = MakeParts(nullptr, SampleGeometry(), SampleMesh());
  v1::EvaluateQualityResponse response;
  EXPECT_EQ(Evaluate(server.stub(), parts, &response).error_code(),
            grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_EQ(Evaluate(server.stub(), parts, &response, "wrong").error_code(),
            grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_TRUE(Evaluate(server.stub(), parts, &response, "s3cret").ok());
  grpc::ClientContext context;
  v1::ListJobsResponse list;
  EXPECT_EQ(server.stub().ListJobs(&context, v1::ListJobsRequest(), &list).error_code(),
            grpc::StatusCode::UNAUTHENTICATED);
}

TEST(Service, DisconnectMidUploadLeavesServerServing) {
  InProcessServer server(SmallOptions());
  {
    grpc::ClientContext context;
    auto stream = server.stub().Smooth(&context);
    v1::SmoothRequest request;
    *request.mutable_upload()->mutable_spec() = DefaultSpec();
    ASSERT_TRUE(stream->Write(request));
    auto parts = MakeParts(nullptr, SampleGeometry(), "");
    *request.mutable_upload() = parts[0];
    ASSERT_TRUE(stream->Write(request));
    context.TryCancel();  // the client goes away mid-upload
    EXPECT_EQ(stream->Finish().error_code(), grpc::StatusCode::CANCELLED);
  }
  v1::UploadSpec spec = DefaultSpec();
  EXPECT_TRUE(
      CallSmooth(server.stub(), MakeParts(&spec, SampleGeometry(), SampleMesh())).status.ok());
  grpc::ClientContext list_context;
  v1::ListJobsResponse list;
  ASSERT_TRUE(server.stub().ListJobs(&list_context, v1::ListJobsRequest(), &list).ok());
  EXPECT_EQ(list.jobs_size(), 0);
}

TEST(Service, RemoteClientLibraryOnInProcessChannel) {
  InProcessServer server(SmallOptions());
  remote::RemoteOptions options;
  int progress = 0;
  auto outcome =
      remote::SmoothOnChannel(server.channel(), options, testing::CaseGeometry(BundledSampleDir()),
                              "", testing::CaseMesh(BundledSampleDir()), v1::SmoothOptions(),
                              v1::FILE_FORMAT_VTU, [&](const v1::Progress&) { ++progress; });
  ASSERT_TRUE(outcome.ok()) << outcome.status();
  EXPECT_GT(progress, 0);
  EXPECT_EQ(outcome->result_format, v1::FILE_FORMAT_VTU);
  EXPECT_NE(outcome->result.find("<VTKFile"), std::string::npos);
  EXPECT_NE(outcome->result.find("failing_taper"), std::string::npos);
  EXPECT_FALSE(outcome->job_name.empty());
}

}  // namespace
}  // namespace shellsmooth::server::testing
