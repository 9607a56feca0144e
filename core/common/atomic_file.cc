#include "core/common/atomic_file.h"

#include <unistd.h>

#include <atomic>
#include <fstream>
#include <string>

#include "absl/strings/str_cat.h"
#include "core/common/gzip.h"
#include "core/common/input_file.h"

namespace shellsmooth {

absl::Status WriteFileAtomically(const std::filesystem::path& path,
                                 absl::FunctionRef<absl::Status(std::ostream&)> write) {
  // Unique per process and call, hidden (dot) name in the target's folder so the rename is
  // atomic (same file system).
  static std::atomic<uint64_t> counter{0};
  std::filesystem::path temp = path.parent_path() /
      absl::StrCat(".", path.filename().string(), ".tmp-", ::getpid(), "-", counter++);
  absl::Status status;
  {
    std::ofstream out(temp, std::ios::binary | std::ios::trunc);
    if (!out) {
      return absl::PermissionDeniedError(
          absl::StrCat("cannot write ", path.string(), ": cannot create a file in its folder"));
    }
    if (HasGzipSuffix(path)) {
      GzipOutputStream compressed(out);
      status = write(compressed);
      if (status.ok()) status = compressed.Finish();
    } else {
      status = write(out);
    }
    out.close();
    if (status.ok() && !out) {
      status = absl::DataLossError(absl::StrCat("cannot write ", path.string(),
                                                ": writing failed (disk full?)"));
    }
  }
  std::error_code ec;
  if (status.ok()) {
    std::filesystem::rename(temp, path, ec);
    if (ec) {
      status = absl::PermissionDeniedError(
          absl::StrCat("cannot write ", path.string(), ": ", ec.message()));
    }
  }
  if (!status.ok()) std::filesystem::remove(temp, ec);
  return status;
}

}  // namespace shellsmooth
