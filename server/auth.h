// Optional bearer-token check (--auth-token-file): a call must carry the metadata
// `authorization: Bearer <token>`. The health service stays open (container probes).
#pragma once

#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "grpcpp/server_context.h"

namespace shellsmooth::server {

// OK when `expected_token` is empty (auth disabled) or the call carries it; UNAUTHENTICATED
// otherwise (missing or wrong token). Compares in constant time.
absl::Status CheckBearerToken(const grpc::ServerContext& context,
                              const std::string& expected_token);

// Reads a token file: its content without surrounding whitespace. NOT_FOUND when unreadable,
// INVALID_ARGUMENT when empty.
absl::StatusOr<std::string> ReadTokenFile(const std::string& path);

}  // namespace shellsmooth::server
