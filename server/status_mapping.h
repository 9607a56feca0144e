// The one place where statuses cross the transport boundary (docs/api.md "Errors"): absl::Status
// from the core and the server's own checks become grpc::Status. Canonical codes are the same
// numbers in Abseil and gRPC; messages pass unchanged (they name the node / element / entity at
// fault).
//
// RESOURCE_EXHAUSTED comes in two kinds that a client must tell apart: the server is busy now
// (ServerBusyError: a RetryInfo and an ErrorInfo "SERVER_BUSY" detail) or the input exceeds a
// limit of this server even when it is idle (TooLargeError: an ErrorInfo "TOO_LARGE" detail).
// The details travel as absl payloads inside the server and as an RpcStatus (service.proto,
// wire-compatible with google.rpc.Status) in the `grpc-status-details-bin` trailer.
#pragma once

#include <cstdint>
#include <string>
#include "absl/strings/string_view.h"

#include "absl/status/status.h"
#include "absl/time/time.h"
#include "grpcpp/support/status.h"

namespace shellsmooth::server {

inline constexpr char kRetryInfoTypeUrl[] = "type.googleapis.com/google.rpc.RetryInfo";
inline constexpr char kErrorInfoTypeUrl[] = "type.googleapis.com/google.rpc.ErrorInfo";
inline constexpr char kErrorDomain[] = "shellsmooth.v1";

// RESOURCE_EXHAUSTED, retry after `retry_after`: `limit` names the flag of the budget or queue
// that is full ("--max-queue", "--memory-budget", ...).
absl::Status ServerBusyError(absl::string_view message, absl::string_view limit,
                             absl::Duration retry_after = absl::Seconds(2));
// RESOURCE_EXHAUSTED that no retry on this server cures; `requested` / `limit_bytes` are the
// sizes in bytes (negative: not about bytes).
absl::Status TooLargeError(absl::string_view message, absl::string_view limit,
                           int64_t requested = -1, int64_t limit_bytes = -1);
// True for a ServerBusyError (a RetryInfo payload).
bool IsServerBusy(const absl::Status& status);

grpc::Status ToGrpcStatus(const absl::Status& status);

// A status from a job's stored failure (canonical code number + message), e.g. for GetResult of
// a failed job. Unknown code numbers become UNKNOWN.
grpc::Status ToGrpcStatus(int code, const std::string& message);

}  // namespace shellsmooth::server
