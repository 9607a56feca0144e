// Authentication and tenants (docs/api.md "TLS, tokens and tenants"). A call's tenant is the
// name its bearer token maps to (--auth-tokens-file: lines "TENANT TOKEN"; --auth-token-file:
// one token, tenant "default"), or, with mutual TLS and no tokens, the common name (CN) of the
// client certificate's subject. Without either, every call is tenant "" (one tenant). A tenant
// sees only its own jobs and geometries. Tokens are compared in constant time (SHA-256 of the
// presented token against each known one, every entry compared). The health service stays
// open; reflection needs a token like the service when tokens are configured.
#pragma once

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "grpcpp/security/auth_context.h"
#include "grpcpp/server_context.h"
#include "grpcpp/support/server_interceptor.h"

namespace shellsmooth::server {

struct TenantToken {
  std::string tenant;
  std::string token;
};

inline constexpr char kDefaultTenant[] = "default";

class Authenticator {
 public:
  // No tokens and `mtls_tenants` false: authentication off (one tenant, "").
  Authenticator(const std::vector<TenantToken>& tokens, bool mtls_tenants);

  bool tokens_required() const { return !digests_.empty(); }
  // More than one tenant may call (several tokens, or tenants from client certificates).
  bool multi_tenant() const { return digests_.size() > 1 || (mtls_tenants_ && digests_.empty()); }

  // The tenant of a call from its metadata and transport: UNAUTHENTICATED for a missing or
  // wrong token (or a client certificate without a common name).
  absl::StatusOr<std::string> Authenticate(
      const std::multimap<grpc::string_ref, grpc::string_ref>& metadata,
      const grpc::AuthContext* auth_context) const;
  absl::StatusOr<std::string> Authenticate(const grpc::ServerContext& context) const {
    return Authenticate(context.client_metadata(), context.auth_context().get());
  }

 private:
  struct Entry {
    std::string tenant;
    std::string digest;  // SHA-256 of the token (32 bytes)
  };
  std::vector<Entry> digests_;
  bool mtls_tenants_ = false;
};

// Reads a single-token file: its content without surrounding whitespace. NOT_FOUND when
// unreadable, INVALID_ARGUMENT when empty.
absl::StatusOr<std::string> ReadTokenFile(const std::string& path);

// Reads a tenants file: one "TENANT TOKEN" pair a line (blank lines and lines starting with '#'
// ignored). INVALID_ARGUMENT naming the line for a malformed line, a repeated tenant or token.
absl::StatusOr<std::vector<TenantToken>> ReadTokensFile(const std::string& path);

// Rejects calls to server reflection without a valid token when tokens are required (the
// service's own handlers authenticate themselves; health is never checked).
class ReflectionAuthInterceptorFactory
    : public grpc::experimental::ServerInterceptorFactoryInterface {
 public:
  explicit ReflectionAuthInterceptorFactory(std::shared_ptr<const Authenticator> auth)
      : auth_(std::move(auth)) {}
  grpc::experimental::Interceptor* CreateServerInterceptor(
      grpc::experimental::ServerRpcInfo* info) override;

 private:
  std::shared_ptr<const Authenticator> auth_;
};

}  // namespace shellsmooth::server
