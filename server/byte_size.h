// Byte sizes on the command line and in messages: "512MiB", "3Gi", "2G", "1073741824".
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

#include "absl/status/statusor.h"

namespace shellsmooth::server {

// A non-negative byte count: digits (optionally with a fraction) and an optional suffix, as
// Kubernetes writes quantities: Ki Mi Gi Ti (also KiB MiB GiB TiB) are powers of 1024, k K M G T
// (also KB MB GB TB) powers of 1000, B or none bytes. INVALID_ARGUMENT naming `text` otherwise.
absl::StatusOr<int64_t> ParseByteSize(std::string_view text);

// "512 MiB", "1.5 GiB", "800 B": for messages.
std::string FormatBytes(int64_t bytes);

}  // namespace shellsmooth::server
