#include "server/status_mapping.h"

#include <string>

namespace shellsmooth::server {

grpc::Status ToGrpcStatus(const absl::Status& status) {
  if (status.ok()) return grpc::Status::OK;
  return ToGrpcStatus(status.raw_code(), std::string(status.message()));
}

grpc::Status ToGrpcStatus(int code, const std::string& message) {
  // absl::StatusCode and grpc::StatusCode both follow google.rpc.Code (0..16).
  if (code == 0) return grpc::Status::OK;
  if (code < 0 || code > 16) return grpc::Status(grpc::StatusCode::UNKNOWN, message);
  return grpc::Status(static_cast<grpc::StatusCode>(code), message);
}

}  // namespace shellsmooth::server
