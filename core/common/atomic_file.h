// Writing an output file atomically: the content goes to a temporary file in the same folder,
// which is renamed onto the target only when everything was written. On any error the
// temporary file is removed and the target is left as it was — never a partial output.
// A target whose name ends in `.gz` is written gzip-compressed (core/common/gzip.h).
#pragma once

#include <filesystem>
#include <ostream>

#include "absl/functional/function_ref.h"
#include "absl/status/status.h"

namespace shellsmooth {

// Calls `write` with a stream on the temporary file; its error (or a stream failure) aborts.
// Errors: PERMISSION_DENIED when the file cannot be created or renamed (naming the path),
// DATA_LOSS when writing fails, or the error `write` returned.
absl::Status WriteFileAtomically(const std::filesystem::path& path,
                                 absl::FunctionRef<absl::Status(std::ostream&)> write);

}  // namespace shellsmooth
