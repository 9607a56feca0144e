// Transport set-up shared by shellsmooth-server and the in-process tests: credentials
// (plaintext, TLS, mutual TLS), the gRPC health service (grpc.health.v1, compiled into
// shellsmooth_proto so it shows in reflection) and server reflection (v1alpha).
#pragma once

#include <memory>
#include <string>

#include "absl/status/statusor.h"
#include "absl/time/time.h"
#include "grpcpp/server.h"
#include "grpcpp/security/server_credentials.h"
#include "server/auth.h"

namespace shellsmooth::server {

struct TransportOptions {
  std::string listen = "127.0.0.1:50051";  // host:port; port 0 picks a free one; "" = none
  std::string tls_cert;       // PEM file: server certificate chain (enables TLS with tls_key)
  std::string tls_key;        // PEM file: server private key
  std::string tls_client_ca;  // PEM file: CA of client certificates (enables mutual TLS)
  // Concurrent streams per HTTP/2 connection (GRPC_ARG_MAX_CONCURRENT_STREAMS).
  int max_streams_per_connection = 32;
  // Server keepalive pings on idle connections, and how long a ping may go unanswered before
  // the connection is closed; clients may ping every keepalive_min_ping (not more often).
  absl::Duration keepalive_time = absl::Seconds(60);
  absl::Duration keepalive_timeout = absl::Seconds(20);
  absl::Duration keepalive_min_ping = absl::Seconds(10);
  // Handler threads gRPC may start (ResourceQuota); beyond, calls are refused. 0: gRPC's default.
  int max_threads = 0;
  // Memory gRPC's own buffers may take (ResourceQuota); 0: gRPC's default.
  int64_t grpc_memory_bytes = 0;
  // When set and tokens are required, server reflection requires one too.
  std::shared_ptr<const Authenticator> auth;
};

// Credentials for `options`: insecure without certificates, TLS with cert + key, mutual TLS
// (client certificate required and verified) with tls_client_ca too. INVALID_ARGUMENT for an
// incomplete set, NOT_FOUND for an unreadable file.
absl::StatusOr<std::shared_ptr<grpc::ServerCredentials>> MakeServerCredentials(
    const TransportOptions& options);

// Builds and starts a server with `service`, health (set SERVING) and reflection, listening on
// options.listen (none when empty: in-process channels only). `selected_port` (may be null)
// receives the bound port. UNAVAILABLE when the address cannot be bound.
absl::StatusOr<std::unique_ptr<grpc::Server>> StartServer(const TransportOptions& options,
                                                          grpc::Service* service,
                                                          int* selected_port);

// Sets the health status of the whole server and of shellsmooth.v1.SmoothingService.
void SetServing(grpc::Server& server, bool serving);

}  // namespace shellsmooth::server
