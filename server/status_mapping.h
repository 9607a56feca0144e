// The one place where statuses cross the transport boundary (docs/api.md "Errors"): absl::Status
// from the core and the server's own checks become grpc::Status. Canonical codes are the same
// numbers in Abseil and gRPC; messages pass unchanged (they name the node / element / entity at
// fault).
#pragma once

#include "absl/status/status.h"
#include "grpcpp/support/status.h"

namespace shellsmooth::server {

grpc::Status ToGrpcStatus(const absl::Status& status);

// A status from a job's stored failure (canonical code number + message), e.g. for GetResult of
// a failed job. Unknown code numbers become UNKNOWN.
grpc::Status ToGrpcStatus(int code, const std::string& message);

}  // namespace shellsmooth::server
