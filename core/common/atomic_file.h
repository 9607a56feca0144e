// Writing an output file atomically: the content goes to a temporary file in the same folder,
// which is renamed onto the target only when everything was written. On any error the
// temporary file is removed and the target is left as it was — never a partial output. The
// write is durable: the file is fsynced before the rename and its folder after it, so a crash
// leaves either the old or the whole new file.
// A target whose name ends in `.gz` is written gzip-compressed (core/common/gzip.h).
#pragma once

#include <filesystem>
#include <ostream>
#include <string_view>

#include "absl/functional/function_ref.h"
#include "absl/status/status.h"

namespace shellsmooth {

// Calls `write` with a stream on the temporary file; its error (or a stream failure) aborts.
// Errors: PERMISSION_DENIED when the file cannot be created or renamed (naming the path),
// DATA_LOSS when writing fails, or the error `write` returned.
absl::Status WriteFileAtomically(const std::filesystem::path& path,
                                 absl::FunctionRef<absl::Status(std::ostream&)> write);

// The same with the bytes `content` (gzip-compressed when `path` ends in `.gz`).
absl::Status WriteFileAtomically(const std::filesystem::path& path, std::string_view content);

}  // namespace shellsmooth
