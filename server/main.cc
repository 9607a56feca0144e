// shellsmooth-server: the gRPC smoothing service (docs/api.md). Prints "listening on HOST:PORT"
// once ready. SIGTERM / SIGINT (docs/api.md "Drain"): health NOT_SERVING, new jobs refused
// UNAVAILABLE, running jobs get up to --grace-period seconds to finish; then what is left is
// cancelled — with --state-dir it stays on disk (queued jobs are not started) and runs again
// after a restart — open calls are ended and the process exits 0. Every flag and its default:
// docs/api.md "Server flags" (and --help).
#include <malloc.h>
#include <pthread.h>
#include <signal.h>

#include <cstdint>
#include <iostream>
#include <string>
#include <thread>

#include "CLI/CLI.hpp"
#include "absl/strings/str_cat.h"
#include "absl/time/clock.h"
#include "absl/time/time.h"
#include "server/auth.h"
#include "server/byte_size.h"
#include "server/drain.h"
#include "server/job_name.h"
#include "server/json_log.h"
#include "server/metrics_http.h"
#include "server/server_limits.h"
#include "server/server_setup.h"
#include "server/smoothing_service.h"
#include "server/state_store.h"

namespace {

// CLI11 validator for byte sizes (server/byte_size.h).
struct ByteSizeValidator : public CLI::Validator {
  ByteSizeValidator() {
    name_ = "BYTES";
    func_ = [](const std::string& text) {
      auto parsed = shellsmooth::server::ParseByteSize(text);
      return parsed.ok() ? std::string() : std::string(parsed.status().message());
    };
  }
};

}  // namespace

using shellsmooth::server::LogEvent;

int main(int argc, char** argv) {
  using shellsmooth::server::ParseByteSize;
  using shellsmooth::server::ServiceOptions;
  using shellsmooth::server::TransportOptions;
  // Block the shutdown signals in every thread (gRPC's included) before any gRPC call; a
  // dedicated thread takes them with sigwait.
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGTERM);
  sigaddset(&signals, SIGINT);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);
  // The allocator must give freed memory back, or the process's RSS drifts above what the
  // budget counts: few arenas (one per handler thread keeps freed upload and job memory in
  // arenas no other thread reuses), a fixed mmap threshold (glibc raises it to the size of each
  // freed large block, so later upload buffers and meshes would come from arenas that are never
  // trimmed) and a low trim threshold.
  mallopt(M_ARENA_MAX, 2);
  mallopt(M_MMAP_THRESHOLD, 256 << 10);
  mallopt(M_TRIM_THRESHOLD, 1 << 20);

  const shellsmooth::server::MemoryLimitSource detected = shellsmooth::server::DetectMemoryLimit();
  const int64_t default_budget = shellsmooth::server::DefaultMemoryBudget(detected);

  CLI::App app{"shellsmooth-server — gRPC service smoothing shell meshes on faceted B-reps"};
  app.footer(absl::StrCat(
      "Byte sizes: 1073741824, 512MiB, 4Gi, 2G (Ki Mi Gi Ti = 1024^n, k M G T = 1000^n).\n"
      "Memory here: ", detected.bytes, " bytes (", detected.source, "); default --memory-budget ",
      default_budget, " bytes. docs/api.md \"Server flags\" explains every flag."));
  TransportOptions transport;
  ServiceOptions service_options;
  double result_ttl_s = 3600.0;
  // Matches deploy/base: terminationGracePeriodSeconds 600 = preStop 5 s + this + 25 s for the
  // checkpoint and the end of open calls (tests/deploy checks the three agree).
  double grace_period_s = shellsmooth::server::kDefaultGracePeriodSeconds;
  std::string state_dir;
  std::string metrics_listen;
  double upload_idle_s = 30.0, write_timeout_s = 60.0, max_job_s = 3600.0;
  double keepalive_time_s = 60.0, keepalive_timeout_s = 20.0;
  std::string memory_budget = absl::StrCat(default_budget);
  std::string max_upload = "", max_retained = "", cache_bytes = "";
  std::string token_file, tokens_file;
  bool print_config = false;
  const ByteSizeValidator bytes;
  app.add_option("--listen", transport.listen, "host:port to listen on (port 0: pick a free one)")
      ->capture_default_str();
  app.add_option("--threads", service_options.threads, "Job worker threads")
      ->check(CLI::Range(1, 1024))
      ->capture_default_str();
  app.add_option("--max-queue", service_options.max_queue,
                 "Jobs that may wait for a worker; beyond: RESOURCE_EXHAUSTED (busy)")
      ->check(CLI::Range(0, 1000000))
      ->capture_default_str();
  app.add_option("--decode-threads", service_options.decode_threads,
                 "Threads decoding uploads (their queue: --max-queue)")
      ->check(CLI::Range(1, 1024))
      ->capture_default_str();
  app.add_option("--memory-budget", memory_budget,
                 "Memory all uploads, decoding, jobs, results and the geometry cache may hold "
                 "together (default: 75% of the cgroup limit, else 50% of RAM)")
      ->check(bytes)
      ->capture_default_str();
  app.add_option("--max-upload-bytes", max_upload,
                 "Largest upload (geometry + mesh, inflated) per call (default: budget / 4)")
      ->check(bytes);
  app.add_option("--max-retained-bytes", max_retained,
                 "Memory for results, kept and streamed (default: budget / 4)")
      ->check(bytes);
  app.add_option("--geometry-cache-bytes", cache_bytes,
                 "Memory of the initialised-geometry cache (default: budget / 4; 0 disables it)")
      ->check(bytes);
  app.add_option("--tenant-share", service_options.tenant_share,
                 "With several tenants: the fraction of the budget, of each cap and of the queue "
                 "one tenant may hold")
      ->check(CLI::Range(0.01, 1.0))
      ->capture_default_str();
  app.add_option("--result-ttl", result_ttl_s, "Seconds a finished job's result is kept")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_option("--upload-idle-timeout", upload_idle_s,
                 "Seconds an upload may go without a message; then DEADLINE_EXCEEDED (0: none)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_option("--write-timeout", write_timeout_s,
                 "Seconds a client may leave a streamed message unread; then DEADLINE_EXCEEDED "
                 "(0: none)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_option("--max-job-seconds", max_job_s,
                 "Run time of one job; then it fails DEADLINE_EXCEEDED (0: no limit)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_option("--max-concurrent-calls", service_options.max_concurrent_calls,
                 "Streaming calls (uploads, watchers, results) served at once; beyond: busy")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  app.add_option("--max-streams-per-connection", transport.max_streams_per_connection,
                 "Concurrent calls on one HTTP/2 connection")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  app.add_option("--max-watchers-per-job", service_options.max_watchers_per_job,
                 "WatchJob streams on one job; beyond: busy (0: no limit)")
      ->check(CLI::Range(0, 100000))
      ->capture_default_str();
  app.add_option("--keepalive-time", keepalive_time_s,
                 "Seconds of connection idleness before the server pings the client")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--keepalive-timeout", keepalive_timeout_s,
                 "Seconds a keepalive ping may go unanswered before the connection is closed")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--instance-id", service_options.instance_id,
                 "This instance's id in job names jobs/<instance>-<id> (default: 12 random hex "
                 "digits; e.g. the pod name)");
  app.add_option("--tls-cert", transport.tls_cert, "PEM server certificate chain (enables TLS)");
  app.add_option("--tls-key", transport.tls_key, "PEM server private key");
  app.add_option("--tls-client-ca", transport.tls_client_ca,
                 "PEM CA of client certificates (enables mutual TLS; without tokens the "
                 "certificate's subject CN is the tenant)");
  app.add_option("--auth-token-file", token_file,
                 "File holding the bearer token clients must send (one tenant, 'default')");
  app.add_option("--auth-tokens-file", tokens_file,
                 "File of 'TENANT TOKEN' lines: each token is a tenant that sees only its jobs");
  app.add_option("--grace-period", grace_period_s,
                 "Seconds running jobs may take to finish after SIGTERM")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_option("--state-dir", state_dir,
                 "Directory keeping accepted jobs' inputs, states and results across restarts "
                 "(a PersistentVolume; default: none, in memory only)");
  app.add_option(
      "--metrics-listen", metrics_listen,
      "HOST:PORT (or PORT, on 127.0.0.1) serving Prometheus metrics at GET /metrics over "
      "plain HTTP (default: none)");
  app.add_flag("--print-config", print_config,
               "Print the effective limits (one 'name value' a line) and exit");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  }
  auto seconds = [](double s) {
    return s > 0 ? absl::Seconds(s) : absl::InfiniteDuration();
  };
  service_options.result_ttl = absl::Seconds(result_ttl_s);
  service_options.upload_idle_timeout = seconds(upload_idle_s);
  service_options.write_timeout = seconds(write_timeout_s);
  service_options.max_job_time = seconds(max_job_s);
  transport.keepalive_time = absl::Seconds(keepalive_time_s);
  transport.keepalive_timeout = absl::Seconds(keepalive_timeout_s);
  const int64_t total = *ParseByteSize(memory_budget);
  // gRPC's own buffers get a sixth of the budget (at most 512 MiB), and a twelfth (at most
  // 256 MiB) is left to the process itself (code, thread stacks, allocator slack);
  // reservations may take the rest, so the RSS stays within the budget.
  transport.grpc_memory_bytes = std::min<int64_t>(total / 6, int64_t{512} << 20);
  const int64_t headroom = std::min<int64_t>(total / 12, int64_t{256} << 20);
  service_options.memory_budget = total - transport.grpc_memory_bytes - headroom;
  service_options.configured_memory_budget = total;
  if (!max_upload.empty()) service_options.max_upload_bytes = *ParseByteSize(max_upload);
  if (!max_retained.empty()) service_options.max_retained_bytes = *ParseByteSize(max_retained);
  if (!cache_bytes.empty()) service_options.geometry_cache_bytes = *ParseByteSize(cache_bytes);
  if (!service_options.instance_id.empty()) {
    if (absl::Status valid = shellsmooth::server::ValidateInstanceId(service_options.instance_id);
        !valid.ok()) {
      std::cerr << "shellsmooth-server: error: " << valid.message() << "\n";
      return 2;
    }
  }
  if (!token_file.empty()) {
    auto token = shellsmooth::server::ReadTokenFile(token_file);
    if (!token.ok()) {
      std::cerr << "shellsmooth-server: error: " << token.status().message() << "\n";
      return 2;
    }
    service_options.auth_token = *token;
  }
  if (!tokens_file.empty()) {
    auto tenants = shellsmooth::server::ReadTokensFile(tokens_file);
    if (!tenants.ok()) {
      std::cerr << "shellsmooth-server: error: " << tenants.status().message() << "\n";
      return 2;
    }
    service_options.tenants = *tenants;
  }
  service_options.mtls_tenants = !transport.tls_client_ca.empty() &&
                                 service_options.auth_token.empty() &&
                                 service_options.tenants.empty();
  // Handler threads: the streaming calls, plus room for unary calls and health probes.
  transport.max_threads = service_options.max_concurrent_calls + 32;

  const ServiceOptions effective = shellsmooth::server::ResolvedOptions(service_options);
  if (print_config) {
    std::cout << "memory_limit " << detected.bytes << "\n"
              << "memory_limit_source " << detected.source << "\n"
              << "memory_budget " << total << "\n"
              << "grpc_memory_bytes " << transport.grpc_memory_bytes << "\n"
              << "headroom_bytes " << headroom << "\n"
              << "reservable_bytes " << effective.memory_budget << "\n"
              << "max_upload_bytes " << effective.max_upload_bytes << "\n"
              << "max_retained_bytes " << effective.max_retained_bytes << "\n"
              << "geometry_cache_bytes " << effective.geometry_cache_bytes << "\n"
              << "threads " << effective.threads << "\n"
              << "decode_threads " << effective.decode_threads << "\n"
              << "max_queue " << effective.max_queue << "\n"
              << "max_concurrent_calls " << effective.max_concurrent_calls << "\n"
              << "tenants " << effective.tenants.size() << "\n";
    return 0;
  }

  std::unique_ptr<shellsmooth::server::StateStore> store;
  if (!state_dir.empty()) {
    auto opened = shellsmooth::server::StateStore::Open(state_dir);
    if (!opened.ok()) {
      std::cerr << "shellsmooth-server: error: " << opened.status().message() << "\n";
      return 2;
    }
    store = std::move(*opened);
    service_options.state_store = store.get();
  }
  shellsmooth::server::SmoothingServiceImpl service(service_options);
  for (const std::string& problem : service.RestoreState()) {
    LogEvent("state_dir_problem", {{"error", problem}});
  }
  transport.auth = service.authenticator();
  int port = 0;
  auto server = shellsmooth::server::StartServer(transport, &service, &port);
  if (!server.ok()) {
    std::cerr << "shellsmooth-server: error: " << server.status().message() << "\n";
    return 5;
  }
  std::unique_ptr<shellsmooth::server::MetricsEndpoint> metrics;
  if (!metrics_listen.empty()) {
    auto started = shellsmooth::server::MetricsEndpoint::Start(
        metrics_listen, [&service] { return service.MetricsText(); });
    if (!started.ok()) {
      std::cerr << "shellsmooth-server: error: " << started.status().message() << "\n";
      return 5;
    }
    metrics = std::move(*started);
    // Before "listening on": a caller that waits for that line finds both addresses.
    std::cout << "metrics on " << metrics->address() << std::endl;
  }
  const std::string host = transport.listen.substr(0, transport.listen.rfind(':'));
  std::cout << "listening on " << host << ":" << port << std::endl;
  LogEvent("server_started",
           {{"instance", service.options().instance_id},
            {"listen", absl::StrCat(host, ":", port)},
            {"metrics", metrics != nullptr ? metrics->address() : std::string()},
            {"tls", transport.tls_cert.empty() ? 0 : 1},
            {"auth", service_options.mtls_tenants ? "mtls"
                     : !service_options.auth_token.empty() || !service_options.tenants.empty()
                         ? "token"
                         : "none"},
            {"memory_budget_bytes", total},
            {"threads", effective.threads},
            {"state_dir", state_dir},
            {"grace_period_s", grace_period_s}});

  grpc::Server* running = server->get();
  std::thread signal_thread([&] {
    int signal_number = 0;
    sigwait(&signals, &signal_number);
    LogEvent("drain_started", {{"signal", signal_number}, {"grace_period_s", grace_period_s}});
    shellsmooth::server::SetServing(*running, false);
    // Jobs first (new ones are refused UNAVAILABLE from now on): the grace period is theirs,
    // not gRPC's. Then the open calls (watchers, result streams of finished jobs) get a few
    // seconds and the listener closes.
    const absl::Time drain_start = absl::Now();
    const bool finished = service.DrainJobs(absl::Seconds(grace_period_s));
    LogEvent("drain_finished",
             {{"result", finished ? "all running jobs finished"
                                  : (store != nullptr ? "grace period over; unfinished jobs kept "
                                                        "in the state dir"
                                                      : "grace period over; jobs cancelled")},
              {"drain_s", absl::ToDoubleSeconds(absl::Now() - drain_start)}});
    running->Shutdown(absl::ToChronoTime(absl::Now() + absl::Seconds(5)));
  });
  running->Wait();
  signal_thread.join();
  LogEvent("server_stopped", {{"instance", service.options().instance_id}});
  return 0;
}
