// Reading an input file whole, inflating it when it is gzip-compressed (recognised by its magic
// number, whatever its name). Every file reader of the core goes through here.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

#include "absl/status/statusor.h"

namespace shellsmooth {

// The bytes of `path`, inflated if gzip (at most `max_inflated_bytes`, negative = no limit but
// the ratio bound of core/common/gzip.h). `what` names the file's role in errors ("MSH file",
// "Nastran file"). Errors: NOT_FOUND when it cannot be opened, DATA_LOSS on a read error, and
// InflateGzip's errors (RESOURCE_EXHAUSTED for data inflating beyond the limit, INVALID_ARGUMENT
// for corrupt or truncated gzip), each naming the path.
absl::StatusOr<std::string> ReadInputFile(const std::filesystem::path& path, std::string_view what,
                                          int64_t max_inflated_bytes = -1);

// `path` without a final `.gz` (any case): the name whose extension says the format.
std::filesystem::path WithoutGzipSuffix(const std::filesystem::path& path);

// True when the file name ends in `.gz` (any case): such outputs are written compressed.
bool HasGzipSuffix(const std::filesystem::path& path);

}  // namespace shellsmooth
