#include "server/status_mapping.h"

#include <string>

#include "absl/strings/str_cat.h"
#include "server/metrics.h"
#include "shellsmooth/v1/service.pb.h"

namespace shellsmooth::server {
namespace {

absl::Cord Serialized(const google::protobuf::Message& message) {
  return absl::Cord(message.SerializeAsString());
}

}  // namespace

absl::Status ServerBusyError(absl::string_view message, absl::string_view limit,
                             absl::Duration retry_after) {
  absl::Status status(absl::StatusCode::kResourceExhausted,
                      absl::string_view(message.data(), message.size()));
  v1::RetryInfo retry;
  const int64_t ms = absl::ToInt64Milliseconds(retry_after);
  retry.mutable_retry_delay()->set_seconds(ms / 1000);
  retry.mutable_retry_delay()->set_nanos(static_cast<int32_t>(ms % 1000) * 1000000);
  status.SetPayload(kRetryInfoTypeUrl, Serialized(retry));
  v1::ErrorInfo info;
  info.set_reason("SERVER_BUSY");
  info.set_domain(kErrorDomain);
  (*info.mutable_metadata())["limit"] = std::string(limit);
  status.SetPayload(kErrorInfoTypeUrl, Serialized(info));
  return status;
}

absl::Status TooLargeError(absl::string_view message, absl::string_view limit, int64_t requested,
                           int64_t limit_bytes) {
  absl::Status status(absl::StatusCode::kResourceExhausted,
                      absl::string_view(message.data(), message.size()));
  v1::ErrorInfo info;
  info.set_reason("TOO_LARGE");
  info.set_domain(kErrorDomain);
  (*info.mutable_metadata())["limit"] = std::string(limit);
  if (requested >= 0) (*info.mutable_metadata())["requested_bytes"] = absl::StrCat(requested);
  if (limit_bytes >= 0) (*info.mutable_metadata())["limit_bytes"] = absl::StrCat(limit_bytes);
  status.SetPayload(kErrorInfoTypeUrl, Serialized(info));
  return status;
}

bool IsServerBusy(const absl::Status& status) {
  return status.GetPayload(kRetryInfoTypeUrl).has_value();
}

grpc::Status ToGrpcStatus(const absl::Status& status) {
  if (status.ok()) return grpc::Status::OK;
  Metrics().CallRejected(status);
  grpc::Status out = ToGrpcStatus(status.raw_code(), std::string(status.message()));
  v1::RpcStatus details;
  status.ForEachPayload([&details](absl::string_view type_url, const absl::Cord& payload) {
    v1::AnyDetail* detail = details.add_details();
    detail->set_type_url(std::string(type_url));
    detail->set_value(std::string(payload));
  });
  if (details.details_size() == 0) return out;
  details.set_code(static_cast<int32_t>(out.error_code()));
  details.set_message(out.error_message());
  return grpc::Status(out.error_code(), out.error_message(), details.SerializeAsString());
}

grpc::Status ToGrpcStatus(int code, const std::string& message) {
  // absl::StatusCode and grpc::StatusCode both follow google.rpc.Code (0..16).
  if (code == 0) return grpc::Status::OK;
  if (code < 0 || code > 16) return grpc::Status(grpc::StatusCode::UNKNOWN, message);
  return grpc::Status(static_cast<grpc::StatusCode>(code), message);
}

}  // namespace shellsmooth::server
