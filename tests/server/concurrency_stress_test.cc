// Concurrency stress of the server's job machinery: many threads at once on Job, JobRunner,
// MemoryBudget, JobManager (with the geometry cache and a state directory) and, through an
// in-process channel, the RPCs. Real small jobs (the bundled sample). Each test asserts the
// invariants the server promises: every job ends in exactly one terminal state, its finish hook
// (the stored outcome) runs once and before the end is visible, watcher streams end, results
// are byte-identical to a single-threaded run, and no memory stays booked. Runs in the normal
// build and under ThreadSanitizer (.ci/tsan, tests/server/tsan.supp).
#include <algorithm>
#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <unistd.h>

#include "absl/strings/str_cat.h"
#include "core/brep/brep_builder.h"
#include "core/geometry/prepared_geometry.h"
#include "core/io/msh_reader.h"
#include "core/mesh/mesh_builder.h"
#include "proto/convert/smoothing_convert.h"
#include "server/content_hash.h"
#include "server/geometry_cache.h"
#include "server/job.h"
#include "server/job_manager.h"
#include "server/job_runner.h"
#include "server/memory_budget.h"
#include "server/state_store.h"
#include "server/status_mapping.h"
#include "tests/server/service_test_support.h"

namespace shellsmooth::server::testing {
namespace {

using ::shellsmooth::testing::BundledSampleDir;
using Clock = std::chrono::steady_clock;

bool Terminal(v1::JobState s) {
  return s == v1::JOB_STATE_SUCCEEDED || s == v1::JOB_STATE_FAILED ||
         s == v1::JOB_STATE_CANCELLED;
}
// Position of a state on the path queued → running → (one) terminal state.
int Rank(v1::JobState s) {
  if (s == v1::JOB_STATE_QUEUED) return 0;
  if (s == v1::JOB_STATE_RUNNING) return 1;
  return Terminal(s) ? 2 : -1;
}

// Lets a group of threads start at the same moment (the races are the point).
class StartLine {
 public:
  explicit StartLine(int threads) : waiting_(threads) {}
  void Arrive() {
    waiting_.fetch_sub(1);
    while (waiting_.load() > 0) std::this_thread::yield();
  }

 private:
  std::atomic<int> waiting_;
};

// A temporary state directory, removed at the end.
class TempDir {
 public:
  explicit TempDir(const std::string& what)
      : path_(std::filesystem::temp_directory_path() /
              absl::StrCat("shellsmooth_", what, "_", ::getpid())) {
    std::filesystem::remove_all(path_);
  }
  ~TempDir() { std::filesystem::remove_all(path_); }
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

// Terminal state recorded in the state directory for `name` ("jobs/<id>" → D/jobs/<id>.outcome,
// server/state_store.h), nullopt when there is none.
std::optional<int> StoredOutcomeState(const std::filesystem::path& dir, const std::string& name) {
  const std::filesystem::path path = dir / "jobs" / (name.substr(5) + ".outcome");
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  std::ostringstream bytes;
  bytes << in.rdbuf();
  absl::StatusOr<std::vector<std::string>> fields = DecodeRecord(bytes.str(), path.string());
  EXPECT_TRUE(fields.ok()) << fields.status();  // renamed into place whole, never torn
  if (!fields.ok() || fields->empty()) return std::nullopt;
  return std::stoi((*fields)[0]);
}

// The bundled sample, read and decoded once.
struct Sample {
  std::string geometry;  // MSH file bytes
  std::string mesh;
  std::string hash;  // of the geometry (the cache key)
  Brep brep;
  ShellMesh shell;
  SmoothOptions options;  // the service's defaults (an empty v1::SmoothOptions)
};

const Sample& TheSample() {
  static const Sample* const sample = [] {
    auto* s = new Sample;
    s->geometry = ReadFileContent(CaseGeometry(BundledSampleDir()));
    s->mesh = ReadFileContent(CaseMesh(BundledSampleDir()));
    s->hash = Sha256Hex(s->geometry);
    auto geometry_doc = ReadMsh(s->geometry, "geometry");
    EXPECT_TRUE(geometry_doc.ok()) << geometry_doc.status();
    auto brep = BuildBrep(*geometry_doc, "geometry");
    EXPECT_TRUE(brep.ok()) << brep.status();
    s->brep = std::move(*brep);
    auto mesh_doc = ReadMsh(s->mesh, "mesh");
    EXPECT_TRUE(mesh_doc.ok()) << mesh_doc.status();
    auto mesh = BuildShellMesh(*mesh_doc, "mesh");
    EXPECT_TRUE(mesh.ok()) << mesh.status();
    s->shell = std::move(*mesh);
    auto options = FromProto(v1::SmoothOptions());
    EXPECT_TRUE(options.ok()) << options.status();
    s->options = *options;
    return s;
  }();
  return *sample;
}

// A job on the sample: the cached geometry when `cache` has it, else the B-rep (the job then
// initialises it and caches it).
JobInput SampleInput(GeometryCache* cache) {
  const Sample& sample = TheSample();
  JobInput input;
  input.label = "stress";
  input.options = sample.options;
  input.mesh = sample.shell;
  input.geometry_hash = sample.hash;
  if (cache != nullptr) input.prepared = cache->Find("", sample.hash);
  if (input.prepared == nullptr) input.brep = sample.brep;
  input.stored_upload = "stress upload";  // stored at acceptance (never reloaded here)
  return input;
}

// The result bytes of the sample run alone on one worker, without a cache hit.
const std::string& ReferenceResult() {
  static const std::string* const result = [] {
    // The service's order: the runner (joined at its destruction) goes before the budget its
    // tasks still release memory to once the job is visibly done.
    MemoryBudget budget(MemoryLimits{});
    GeometryCache cache(&budget);
    JobRunner runner(/*threads=*/1, /*max_queue=*/1);
    JobManager jobs(&runner, &cache, &budget, JobManagerOptions{});
    absl::StatusOr<std::shared_ptr<Job>> job = jobs.Start(SampleInput(nullptr), "", true);
    EXPECT_TRUE(job.ok()) << job.status();
    auto* bytes = new std::string;
    if (job.ok()) {
      EXPECT_TRUE((*job)->WaitDone(absl::Seconds(120)));
      EXPECT_EQ((*job)->state(), v1::JOB_STATE_SUCCEEDED) << (*job)->error();
      *bytes = *(*job)->result();
    }
    EXPECT_FALSE(bytes->empty());
    return bytes;
  }();
  return *result;
}

// Succeed, Fail and RequestCancel race on one job while readers watch it: one end wins, the
// finish hook runs exactly once with it, and nobody sees the end before the hook returned.
TEST(JobStress, OneEndPerJobAndTheHookBeforeItIsVisible) {
  constexpr int kRounds = 300;
  std::map<v1::JobState, int> ends;
  for (int round = 0; round < kRounds; ++round) {
    auto job = std::make_shared<Job>(absl::StrCat("jobs/s-", round), "", "lbl",
                                     v1::FILE_FORMAT_MSH);
    std::atomic<int> hook_calls{0};
    std::atomic<bool> hook_returned{false};
    std::atomic<int> hook_state{v1::JOB_STATE_UNSPECIFIED};
    job->SetFinishHook([&](const std::string&, const JobOutcome& outcome) {
      hook_calls.fetch_add(1);
      hook_state.store(outcome.state);
      std::this_thread::yield();  // widen the window between the claim and the publication
      hook_returned.store(true);
    });
    StartLine start(5);
    std::vector<std::thread> threads;
    threads.emplace_back([&] {  // the worker
      start.Arrive();
      if (!job->MarkRunning()) return;  // cancelled while queued: skipped
      v1::Progress progress;
      progress.set_stage("stress");
      job->AddProgress(progress);
      job->Succeed(v1::SmoothingReport(), absl::StrCat("result ", round));
    });
    threads.emplace_back([&] {  // a failure (as Resubmit reports one)
      start.Arrive();
      if (round % 3 == 0) job->Fail(absl::InternalError("stress failure"));
    });
    threads.emplace_back([&] {  // a client's cancel
      start.Arrive();
      if (round % 2 == 0) job->RequestCancel();
    });
    threads.emplace_back([&] {  // GetJob polling
      start.Arrive();
      int rank = 0;
      for (;;) {
        const v1::Job snapshot = job->Snapshot();
        const int now = Rank(snapshot.state());
        ASSERT_GE(now, rank) << "state went back to " << v1::JobState_Name(snapshot.state());
        rank = now;
        if (snapshot.done()) {
          EXPECT_TRUE(Terminal(snapshot.state()));
          EXPECT_TRUE(hook_returned.load()) << "end visible before the finish hook returned";
          break;
        }
        std::this_thread::yield();
      }
    });
    threads.emplace_back([&] {  // WatchJob
      start.Arrive();
      size_t next = 0;
      std::vector<v1::Progress> seen;
      const Clock::time_point give_up = Clock::now() + std::chrono::seconds(30);
      while (!job->WaitProgress(&next, &seen, absl::Milliseconds(50))) {
        ASSERT_LT(Clock::now(), give_up) << "the watcher never saw the end";
      }
      EXPECT_TRUE(hook_returned.load());
      EXPECT_LE(seen.size(), 1u);
    });
    for (std::thread& t : threads) t.join();

    ASSERT_TRUE(job->done());
    EXPECT_EQ(hook_calls.load(), 1) << "round " << round;
    const v1::JobState state = job->state();
    EXPECT_EQ(static_cast<int>(state), hook_state.load()) << "round " << round;
    if (state == v1::JOB_STATE_SUCCEEDED) {
      EXPECT_EQ(*job->result(), absl::StrCat("result ", round));
      EXPECT_TRUE(job->error().ok());
    } else {
      EXPECT_TRUE(job->result()->empty());
      EXPECT_FALSE(job->error().ok());
      EXPECT_EQ(state == v1::JOB_STATE_CANCELLED, absl::IsCancelled(job->error()));
    }
    EXPECT_FALSE(job->MarkRunning());
    ++ends[state];
  }
  // Neither a cancel nor a failure: the worker's end.
  EXPECT_GT(ends[v1::JOB_STATE_SUCCEEDED], 0);
  EXPECT_GT(ends[v1::JOB_STATE_CANCELLED], 0);
}

// Eight threads offer tasks to a small pool: every accepted task runs exactly once, every
// refused one never, and a refusal is RESOURCE_EXHAUSTED.
TEST(JobRunnerStress, EveryAcceptedTaskRunsExactlyOnce) {
  constexpr int kThreads = 8, kTasksEach = 250;
  std::vector<std::atomic<int>> runs(kThreads * kTasksEach);
  std::vector<std::atomic<bool>> accepted(kThreads * kTasksEach);
  {
    JobRunner runner(/*threads=*/2, /*max_queue=*/4);
    std::atomic<bool> stop_polling{false};
    std::thread poller([&] {
      while (!stop_polling.load()) {
        EXPECT_LE(runner.running(), 2);
        // The queue also holds, for a moment, the tasks idle workers are about to take.
        EXPECT_LE(runner.queued(), 4 + 2);
        (void)runner.HasRoom();
        std::this_thread::yield();
      }
    });
    StartLine start(kThreads);
    std::vector<std::thread> submitters;
    for (int t = 0; t < kThreads; ++t) {
      submitters.emplace_back([&, t] {
        start.Arrive();
        for (int i = 0; i < kTasksEach; ++i) {
          const int id = t * kTasksEach + i;
          absl::Status status = runner.Submit([&runs, id] {
            runs[id].fetch_add(1);
            if (id % 7 == 0) std::this_thread::sleep_for(std::chrono::microseconds(200));
          });
          if (status.ok()) {
            accepted[id].store(true);
          } else {
            EXPECT_TRUE(absl::IsResourceExhausted(status)) << status;
            std::this_thread::yield();
          }
        }
      });
    }
    for (std::thread& t : submitters) t.join();
    EXPECT_TRUE(runner.WaitIdle(absl::Seconds(60)));
    stop_polling.store(true);
    poller.join();
  }  // the destructor runs what is still queued
  int ran = 0;
  for (size_t id = 0; id < runs.size(); ++id) {
    EXPECT_EQ(runs[id].load(), accepted[id].load() ? 1 : 0) << "task " << id;
    ran += runs[id].load();
  }
  EXPECT_GT(ran, 0);
}

// Threads of three tenants reserve, grow, shrink, convert and release at once: the budget never
// exceeds its total, a refusal is a busy error (never TOO_LARGE for what fits an idle server),
// and everything is given back at the end.
TEST(MemoryBudgetStress, ConcurrentReservationsNeverExceedTheTotal) {
  MemoryLimits limits;
  limits.total = 1 << 20;
  limits.results = 1 << 19;
  limits.cache = 1 << 19;
  MemoryBudget budget(limits);
  constexpr int kThreads = 6, kRounds = 1500;
  std::atomic<bool> stop{false};
  std::thread reader([&] {
    while (!stop.load()) {
      EXPECT_LE(budget.used(), limits.total);
      EXPECT_LE(budget.used(MemoryUse::kResult), limits.results);
      (void)budget.Summary();
      std::this_thread::yield();
    }
  });
  StartLine start(kThreads);
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t) {
    threads.emplace_back([&, t] {
      start.Arrive();
      const std::string tenant = absl::StrCat("tenant-", t % 3);
      std::vector<MemoryBudget::Reservation> held;
      for (int i = 0; i < kRounds; ++i) {
        const int64_t bytes = 1024 * (1 + (i * 7 + t) % 48);
        const MemoryUse use = i % 3 == 0 ? MemoryUse::kResult : MemoryUse::kDecode;
        absl::StatusOr<MemoryBudget::Reservation> r = budget.Reserve(use, tenant, bytes, "stress");
        if (!r.ok()) {
          EXPECT_TRUE(IsServerBusy(r.status())) << r.status();
          if (!held.empty()) held.erase(held.begin());
          continue;
        }
        if (i % 5 == 0) (void)r->Grow(4096, "stress growth");  // may be refused: unchanged
        if (i % 5 == 1) {
          EXPECT_TRUE(r->Resize(bytes / 2, "stress shrink").ok());
        }
        if (use == MemoryUse::kDecode && i % 4 == 1) r->Convert(MemoryUse::kJob);
        held.push_back(std::move(*r));
        if (held.size() > 4) held.erase(held.begin());
      }
    });
  }
  for (std::thread& t : threads) t.join();
  stop.store(true);
  reader.join();
  EXPECT_EQ(budget.used(), 0);
  for (int t = 0; t < 3; ++t) EXPECT_EQ(budget.tenant_used(absl::StrCat("tenant-", t)), 0);
}

// Three tenants' threads find, insert and hold entries of one small cache at once, while the
// budget's reclaimer (wired as the service wires it) evicts idle entries for other uses: the
// cache stays within its cap, a found geometry stays valid while held, and everything is
// released with the cache.
TEST(GeometryCacheStress, FindInsertAndReclaimAtOnceStayWithinTheCap) {
  absl::StatusOr<std::shared_ptr<const PreparedGeometry>> prepared =
      PrepareGeometry(TheSample().brep);
  ASSERT_TRUE(prepared.ok()) << prepared.status();
  const size_t faces = (*prepared)->brep.faces.size();
  MemoryLimits limits;
  limits.total = 1 << 20;
  // Room for six 40 KiB entries of nine keys: evictions all the time, hits too.
  limits.cache = 256 << 10;
  {
    MemoryBudget budget(limits);
    GeometryCache cache(&budget);
    budget.SetReclaimer([&cache](MemoryUse, const std::string& tenant, int64_t bytes) {
      return cache.Reclaim(tenant, bytes);
    });
    constexpr int kThreads = 6, kRounds = 400;
    StartLine start(kThreads + 1);
    std::atomic<bool> stop{false};
    std::thread other_use([&] {  // decoding uploads: presses the total, the reclaimer evicts
      start.Arrive();
      while (!stop.load()) {
        absl::StatusOr<MemoryBudget::Reservation> r =
            budget.Reserve(MemoryUse::kDecode, "tenant-0", 800 << 10, "stress decode");
        if (!r.ok()) {
          EXPECT_TRUE(IsServerBusy(r.status())) << r.status();
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
      }
    });
    std::vector<std::thread> threads;
    for (int t = 0; t < kThreads; ++t) {
      threads.emplace_back([&, t] {
        start.Arrive();
        const std::string tenant = absl::StrCat("tenant-", t % 3);
        std::vector<std::shared_ptr<const PreparedGeometry>> held;
        for (int i = 0; i < kRounds; ++i) {
          const std::string hash = absl::StrCat("geometry-", (i * 5 + t) % 3);
          std::shared_ptr<const PreparedGeometry> hit = cache.Find(tenant, hash);
          if (hit == nullptr) {
            cache.Insert(tenant, hash, *prepared, 40 << 10);
          } else {
            EXPECT_EQ(hit->brep.faces.size(), faces);  // intact while held
            held.push_back(std::move(hit));
            if (held.size() > 3) held.erase(held.begin());
          }
          EXPECT_LE(budget.used(MemoryUse::kCache), limits.cache);
          (void)cache.Contains(tenant, hash);
          (void)cache.tenant_bytes(tenant);
        }
      });
    }
    for (std::thread& t : threads) t.join();
    stop.store(true);
    other_use.join();
    const GeometryCacheStats stats = cache.stats();
    EXPECT_GT(stats.hits, 0);
    EXPECT_GT(stats.evictions, 0);
    EXPECT_EQ(stats.bytes, budget.used(MemoryUse::kCache));
    EXPECT_LE(stats.bytes, limits.cache);
    budget.SetReclaimer(nullptr);
  }
}

// Many threads submit real jobs to one JobManager (two workers, the geometry cache, a state
// directory) and, at once, watch them, cancel them queued or running, delete them, poll and
// list them. Every job ends in exactly one terminal state, a job seen finished already has that
// outcome on disk, every watcher sees the end, every success is byte-identical to the
// single-threaded run, and no job memory stays booked.
TEST(JobManagerStress, SubmitWatchCancelDeleteAtOnce) {
  const std::string& reference = ReferenceResult();
  ASSERT_FALSE(reference.empty());
  TempDir dir("stress_state");
  absl::StatusOr<std::unique_ptr<StateStore>> store = StateStore::Open(dir.path());
  ASSERT_TRUE(store.ok()) << store.status();
  constexpr int kSubmitters = 4, kJobsEach = 8, kJobs = kSubmitters * kJobsEach;

  struct Tracked {
    std::shared_ptr<Job> job;
    int action = 0;
    std::atomic<bool> deleted{false};  // set before Delete is called
    std::atomic<bool> watcher_ended{false};
  };
  {
    MemoryBudget budget(MemoryLimits{});
    GeometryCache cache(&budget);
    JobRunner runner(/*threads=*/2, /*max_queue=*/kJobs);  // joined before the budget goes
    JobManagerOptions options;
    options.store = store->get();
    JobManager jobs(&runner, &cache, &budget, options);
    // After the budget: the jobs (and their reservations) go before it.
    std::vector<Tracked> tracked(kJobs);
    std::atomic<int> registered{0};

    std::atomic<bool> all_done{false};
    // GetJob / ListJobs / CountStates pollers: states only move forward, and a job seen done
    // (and not deleted) has its outcome in the state directory with the same state.
    auto poll = [&] {
      std::vector<int> rank(kJobs, 0);
      while (!all_done.load()) {
        const int n = registered.load();
        for (int i = 0; i < n; ++i) {
          const Tracked& t = tracked[i];
          const v1::Job snapshot = t.job->Snapshot();
          const int now = Rank(snapshot.state());
          ASSERT_GE(now, rank[i]) << snapshot.name();
          rank[i] = now;
          if (t.action == 3) continue;  // deleted: its files go, and Find answers NOT_FOUND
          if (snapshot.done()) {
            EXPECT_EQ(StoredOutcomeState(dir.path(), snapshot.name()),
                      static_cast<int>(snapshot.state()))
                << snapshot.name() << " seen " << v1::JobState_Name(snapshot.state())
                << " without that outcome on disk";
          }
          absl::StatusOr<std::shared_ptr<Job>> found = jobs.Find(snapshot.name(), "");
          EXPECT_TRUE(found.ok()) << found.status();
        }
        std::string next;
        absl::StatusOr<std::vector<v1::Job>> page = jobs.List("", 7, "", &next);
        EXPECT_TRUE(page.ok()) << page.status();
        int counted = 0;
        for (const auto& [state, count] : jobs.CountStates()) counted += count;
        EXPECT_LE(counted, kJobs);
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
      }
    };
    std::vector<std::thread> pollers;
    for (int p = 0; p < 2; ++p) pollers.emplace_back(poll);

    std::mutex register_mu;  // tracked[] slots are handed out in order
    int next_slot = 0;
    std::vector<std::thread> watchers(kJobs);
    StartLine start(kSubmitters);
    std::vector<std::thread> submitters;
    for (int s = 0; s < kSubmitters; ++s) {
      submitters.emplace_back([&, s] {
        start.Arrive();
        for (int k = 0; k < kJobsEach; ++k) {
          // Every other submitter names the cached geometry once it is there (a cache hit).
          absl::StatusOr<std::shared_ptr<Job>> job =
              jobs.Start(SampleInput(s % 2 == 0 ? &cache : nullptr), "", /*listed=*/true);
          ASSERT_TRUE(job.ok()) << job.status();
          int slot;
          {
            std::lock_guard<std::mutex> lock(register_mu);
            slot = next_slot++;
            tracked[slot].job = *job;
            tracked[slot].action = (s + k) % 5;
            registered.store(next_slot);
          }
          Tracked& t = tracked[slot];
          watchers[slot] = std::thread([&t] {  // WatchJob: replays the history, sees the end
            size_t next = 0;
            std::vector<v1::Progress> seen;
            const Clock::time_point give_up = Clock::now() + std::chrono::seconds(300);
            while (!t.job->WaitProgress(&next, &seen, absl::Milliseconds(100))) {
              ASSERT_LT(Clock::now(), give_up) << t.job->name() << ": the watcher never ended";
            }
            t.watcher_ended.store(true);
          });
          switch (t.action) {
            case 0:  // runs to its end
              break;
            case 1:  // cancelled at once (most likely still queued)
              t.job->RequestCancel();
              break;
            case 2: {  // cancelled once it reports progress (running), racing its end
              size_t next = 0;
              std::vector<v1::Progress> seen;
              while (seen.empty() && !t.job->WaitProgress(&next, &seen, absl::Milliseconds(20))) {
              }
              t.job->RequestCancel();
              break;
            }
            case 3:  // deleted while queued or running
              t.deleted.store(true);
              EXPECT_TRUE(jobs.Delete(t.job->name(), "").ok());
              EXPECT_TRUE(absl::IsNotFound(jobs.Find(t.job->name(), "").status()));
              break;
            case 4:  // cancelled racing the end: after 5·k ms (queued, running or finished)
              t.job->WaitDone(absl::Milliseconds(5 * k));
              t.job->RequestCancel();
              break;
          }
        }
      });
    }
    for (std::thread& t : submitters) t.join();
    for (std::thread& t : watchers) t.join();
    ASSERT_EQ(registered.load(), kJobs);
    for (Tracked& t : tracked) EXPECT_TRUE(t.job->WaitDone(absl::Seconds(300))) << t.job->name();
    ASSERT_TRUE(runner.WaitIdle(absl::Seconds(60)));
    all_done.store(true);
    for (std::thread& t : pollers) t.join();

    std::map<v1::JobState, int> ends;
    for (Tracked& t : tracked) {
      const std::string& name = t.job->name();
      EXPECT_TRUE(t.watcher_ended.load()) << name;
      const v1::JobState state = t.job->state();
      ASSERT_TRUE(Terminal(state)) << name;
      ++ends[state];
      if (!t.deleted.load()) {
        EXPECT_EQ(StoredOutcomeState(dir.path(), name), static_cast<int>(state)) << name;
      }
      switch (state) {
        case v1::JOB_STATE_SUCCEEDED:
          EXPECT_EQ(*t.job->result(), reference) << name << ": differs from the single run";
          break;
        case v1::JOB_STATE_CANCELLED:
          EXPECT_NE(t.action, 0) << name << " was never cancelled";
          EXPECT_TRUE(absl::IsCancelled(t.job->error())) << t.job->error();
          break;
        default:
          ADD_FAILURE() << name << " failed: " << t.job->error();
      }
    }
    EXPECT_GT(ends[v1::JOB_STATE_SUCCEEDED], 0);
    EXPECT_GT(ends[v1::JOB_STATE_CANCELLED], 0);
    // Inputs freed as jobs ended; the results booked are exactly the successes' bytes (held
    // while their Job lives, deleted ones included: `tracked` still holds them).
    EXPECT_EQ(budget.used(MemoryUse::kJob), 0);
    int64_t results = 0;
    for (Tracked& t : tracked) results += static_cast<int64_t>(t.job->result()->size());
    EXPECT_EQ(budget.used(MemoryUse::kResult), results);
  }
}

// Several gRPC clients at once on an in-process channel: each submits jobs, watches them, and
// cancels, deletes or polls them while other clients do the same; then fetches the results.
// Watch streams end with the job's end, GetJob agrees with it, and every result is byte-identical
// to a Smooth call made alone.
TEST(ServiceStress, ClientsSubmitWatchCancelDeleteAtOnce) {
  ServiceOptions options;
  options.threads = 2;
  options.max_queue = 32;
  options.max_upload_bytes = int64_t{64} << 20;
  InProcessServer server(options);
  v1::UploadSpec spec;
  spec.set_label("stress");
  const std::vector<v1::UploadPart> parts =
      MakeParts(&spec, TheSample().geometry, TheSample().mesh);
  const SmoothCall alone = CallSmooth(server.stub(), parts);
  ASSERT_TRUE(alone.status.ok()) << alone.status.error_message();
  ASSERT_FALSE(alone.result.empty());

  constexpr int kClients = 4, kJobsEach = 4;
  struct Outcome {
    std::string name;
    int action = 0;
    grpc::Status watch;
    v1::JobState state = v1::JOB_STATE_UNSPECIFIED;
    std::string result;
    bool deleted = false;
  };
  std::vector<Outcome> outcomes(kClients * kJobsEach);
  StartLine start(kClients);
  std::vector<std::thread> clients;
  for (int c = 0; c < kClients; ++c) {
    clients.emplace_back([&, c] {
      auto stub = v1::SmoothingService::NewStub(server.channel());
      start.Arrive();
      std::vector<std::thread> watchers;
      for (int k = 0; k < kJobsEach; ++k) {
        Outcome& out = outcomes[c * kJobsEach + k];
        out.action = (c + k) % 4;
        v1::Job job;
        grpc::Status submitted = Submit(*stub, parts, &job);
        ASSERT_TRUE(submitted.ok()) << submitted.error_message();
        out.name = job.name();
        watchers.emplace_back([&out, &stub] {
          grpc::ClientContext context;
          context.set_deadline(std::chrono::system_clock::now() + std::chrono::minutes(5));
          v1::WatchJobRequest request;
          request.set_name(out.name);
          auto reader = stub->WatchJob(&context, request);
          v1::WatchJobResponse response;
          while (reader->Read(&response)) {
          }
          out.watch = reader->Finish();
        });
        if (out.action == 1 || out.action == 2) {
          if (out.action == 2) std::this_thread::sleep_for(std::chrono::milliseconds(20 * k));
          grpc::ClientContext context;
          v1::CancelJobRequest request;
          request.set_name(out.name);
          v1::CancelJobResponse response;
          EXPECT_TRUE(stub->CancelJob(&context, request, &response).ok());
        } else if (out.action == 3) {
          grpc::ClientContext context;
          v1::DeleteJobRequest request;
          request.set_name(out.name);
          v1::DeleteJobResponse response;
          out.deleted = stub->DeleteJob(&context, request, &response).ok();
          EXPECT_TRUE(out.deleted);
        }
      }
      for (std::thread& w : watchers) w.join();
      // Every watch has ended; the jobs are done: GetJob, and the result of the successes.
      for (int k = 0; k < kJobsEach; ++k) {
        Outcome& out = outcomes[c * kJobsEach + k];
        grpc::ClientContext context;
        v1::GetJobRequest request;
        request.set_name(out.name);
        v1::GetJobResponse response;
        grpc::Status got = stub->GetJob(&context, request, &response);
        if (out.deleted) {
          EXPECT_EQ(got.error_code(), grpc::StatusCode::NOT_FOUND) << out.name;
          continue;
        }
        ASSERT_TRUE(got.ok()) << got.error_message();
        EXPECT_TRUE(response.job().done()) << out.name << " not done after its watch ended";
        out.state = response.job().state();
        if (out.state != v1::JOB_STATE_SUCCEEDED) continue;
        grpc::ClientContext result_context;
        v1::GetResultRequest result_request;
        result_request.set_name(out.name);
        auto reader = stub->GetResult(&result_context, result_request);
        v1::GetResultResponse part;
        while (reader->Read(&part)) {
          if (part.event().has_result()) out.result += part.event().result().file_bytes();
        }
        EXPECT_TRUE(reader->Finish().ok()) << out.name;
      }
    });
  }
  for (std::thread& c : clients) c.join();

  int succeeded = 0;
  for (const Outcome& out : outcomes) {
    if (out.deleted) {
      // The watch ended with the job (cancelled by the delete, or finished before it), or the
      // job was already gone when the watch started.
      EXPECT_TRUE(out.watch.ok() || out.watch.error_code() == grpc::StatusCode::CANCELLED ||
                  out.watch.error_code() == grpc::StatusCode::NOT_FOUND)
          << out.name << ": " << out.watch.error_message();
      continue;
    }
    if (out.state == v1::JOB_STATE_SUCCEEDED) {
      ++succeeded;
      EXPECT_TRUE(out.watch.ok()) << out.name << ": " << out.watch.error_message();
      EXPECT_EQ(out.result, alone.result) << out.name << ": differs from the Smooth call alone";
    } else {
      EXPECT_EQ(out.state, v1::JOB_STATE_CANCELLED) << out.name;
      EXPECT_NE(out.action, 0) << out.name << " was never cancelled";
      EXPECT_EQ(out.watch.error_code(), grpc::StatusCode::CANCELLED) << out.name;
    }
  }
  EXPECT_GT(succeeded, 0);
}

}  // namespace
}  // namespace shellsmooth::server::testing
