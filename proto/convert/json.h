// Protobuf JSON as the project prints it everywhere (docs/report.md "Printing conventions"): proto
// field names kept, every field printed (zeros included), one object.
#pragma once

#include <string>

#include "absl/status/statusor.h"
#include "google/protobuf/message.h"

namespace shellsmooth {

// `pretty` adds newlines and two-space indentation.
absl::StatusOr<std::string> ToJson(const google::protobuf::Message& message, bool pretty);

// Parses JSON into `message` (unknown fields rejected).
absl::Status FromJson(const std::string& json, google::protobuf::Message* message);

}  // namespace shellsmooth
