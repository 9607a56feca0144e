// shellsmooth-server: the gRPC smoothing service (docs/api.md). Prints "listening on HOST:PORT"
// once ready. SIGTERM / SIGINT: health NOT_SERVING, no new calls, running jobs get up to
// --grace-period seconds to finish, then they are cancelled.
#include <pthread.h>
#include <signal.h>

#include <cstdint>
#include <iostream>
#include <string>
#include <thread>

#include "CLI/CLI.hpp"
#include "absl/time/clock.h"
#include "absl/time/time.h"
#include "server/auth.h"
#include "server/server_setup.h"
#include "server/smoothing_service.h"

int main(int argc, char** argv) {
  using shellsmooth::server::ServiceOptions;
  using shellsmooth::server::TransportOptions;
  // Block the shutdown signals in every thread (gRPC's included) before any gRPC call; a
  // dedicated thread takes them with sigwait.
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGTERM);
  sigaddset(&signals, SIGINT);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);

  CLI::App app{"shellsmooth-server — gRPC service smoothing shell meshes on faceted B-reps"};
  TransportOptions transport;
  ServiceOptions service_options;
  double result_ttl_s = 3600.0;
  double grace_period_s = 30.0;
  std::string token_file;
  app.add_option("--listen", transport.listen, "host:port to listen on (port 0: pick a free one)")
      ->capture_default_str();
  app.add_option("--threads", service_options.threads, "Job worker threads")
      ->check(CLI::Range(1, 1024))
      ->capture_default_str();
  app.add_option("--max-queue", service_options.max_queue,
                 "Jobs that may wait for a worker; beyond: RESOURCE_EXHAUSTED")
      ->check(CLI::Range(0, 1000000))
      ->capture_default_str();
  app.add_option("--max-upload-bytes", service_options.max_upload_bytes,
                 "Largest upload (geometry + mesh) per call, bytes")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--result-ttl", result_ttl_s, "Seconds a finished job's result is kept")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_option("--max-retained-bytes", service_options.max_retained_bytes,
                 "Memory budget for finished results, bytes (oldest dropped first)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_option("--geometry-cache-bytes", service_options.geometry_cache_bytes,
                 "Memory budget of the initialised-geometry cache (LRU), bytes")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_option("--tls-cert", transport.tls_cert, "PEM server certificate chain (enables TLS)");
  app.add_option("--tls-key", transport.tls_key, "PEM server private key");
  app.add_option("--tls-client-ca", transport.tls_client_ca,
                 "PEM CA of client certificates (enables mutual TLS)");
  app.add_option("--auth-token-file", token_file,
                 "File holding the bearer token clients must send (authorization metadata)");
  app.add_option("--grace-period", grace_period_s,
                 "Seconds running jobs may take to finish after SIGTERM")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  }
  service_options.result_ttl = absl::Seconds(result_ttl_s);
  if (!token_file.empty()) {
    auto token = shellsmooth::server::ReadTokenFile(token_file);
    if (!token.ok()) {
      std::cerr << "shellsmooth-server: error: " << token.status().message() << "\n";
      return 2;
    }
    service_options.auth_token = *token;
  }

  shellsmooth::server::SmoothingServiceImpl service(service_options);
  int port = 0;
  auto server = shellsmooth::server::StartServer(transport, &service, &port);
  if (!server.ok()) {
    std::cerr << "shellsmooth-server: error: " << server.status().message() << "\n";
    return 5;
  }
  const std::string host = transport.listen.substr(0, transport.listen.rfind(':'));
  std::cout << "listening on " << host << ":" << port << std::endl;

  grpc::Server* running = server->get();
  std::thread signal_thread([&] {
    int signal_number = 0;
    sigwait(&signals, &signal_number);
    std::cerr << "shellsmooth-server: signal " << signal_number << ": draining (grace "
              << grace_period_s << " s)" << std::endl;
    shellsmooth::server::SetServing(*running, false);
    const absl::Time deadline = absl::Now() + absl::Seconds(grace_period_s);
    // Stop accepting calls; in-flight calls get until the deadline, then are cancelled
    // (Smooth handlers cancel their jobs).
    running->Shutdown(absl::ToChronoTime(deadline));
    // Jobs submitted with SubmitJob: what the grace period has left, then cancel.
    const bool finished = service.DrainJobs(std::max(absl::ZeroDuration(), deadline - absl::Now()));
    std::cerr << "shellsmooth-server: "
              << (finished ? "all jobs finished" : "grace period over; jobs cancelled")
              << std::endl;
  });
  running->Wait();
  signal_thread.join();
  return 0;
}
