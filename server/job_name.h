// Job names (docs/api.md "Jobs"): "jobs/<instance>-<id>", with the id of the server instance
// that accepted the job (--instance-id, default 12 random hex digits) and 32 hex digits of a
// random 128-bit id (OpenSSL RAND_bytes), so names are unique across replicas and restarts and
// cannot be guessed; a name is never reused.
#pragma once

#include <string>
#include <string_view>

#include "absl/status/status.h"

namespace shellsmooth::server {

// 12 random lower-case hex digits.
std::string RandomInstanceId();
// OK for 1-63 characters of [A-Za-z0-9._] and '-' (a pod name qualifies); INVALID_ARGUMENT.
absl::Status ValidateInstanceId(std::string_view id);
// A new name on `instance`.
std::string NewJobName(std::string_view instance);

// The instance part of a well-formed job name, or "" when `name` is not a job name.
std::string JobNameInstance(std::string_view name);

}  // namespace shellsmooth::server
