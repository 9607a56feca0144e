#include "proto/convert/json.h"

#include "google/protobuf/util/json_util.h"

namespace shellsmooth {

absl::StatusOr<std::string> ToJson(const google::protobuf::Message& message, bool pretty) {
  google::protobuf::util::JsonPrintOptions options;
  options.preserve_proto_field_names = true;
  options.always_print_primitive_fields = true;
  options.add_whitespace = pretty;
  std::string out;
  auto status = google::protobuf::util::MessageToJsonString(message, &out, options);
  if (!status.ok()) {
    return absl::InternalError("cannot print " + message.GetTypeName() +
                               " as JSON: " + std::string(status.message()));
  }
  return out;
}

absl::Status FromJson(const std::string& json, google::protobuf::Message* message) {
  google::protobuf::util::JsonParseOptions options;
  options.ignore_unknown_fields = false;
  auto status = google::protobuf::util::JsonStringToMessage(json, message, options);
  if (!status.ok()) {
    return absl::InvalidArgumentError("invalid JSON for " + message->GetTypeName() + ": " +
                                      std::string(status.message()));
  }
  return absl::OkStatus();
}

}  // namespace shellsmooth
