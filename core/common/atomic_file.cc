#include "core/common/atomic_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <fstream>
#include <string>

#include "absl/strings/str_cat.h"
#include "core/common/gzip.h"
#include "core/common/input_file.h"

namespace shellsmooth {
namespace {

// fsync of the file or folder `path`; false when it cannot be opened or synced.
bool Sync(const std::filesystem::path& path, bool folder) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | (folder ? O_DIRECTORY : 0));
  if (fd < 0) return false;
  const bool synced = ::fsync(fd) == 0;
  ::close(fd);
  return synced;
}

}  // namespace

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
  if (status.ok() && !Sync(temp, false)) {
    status = absl::DataLossError(
        absl::StrCat("cannot write ", path.string(), ": fsync failed (disk full or I/O error?)"));
  }
  std::error_code ec;
  if (status.ok()) {
    std::filesystem::rename(temp, path, ec);
    if (ec) {
      status = absl::PermissionDeniedError(
          absl::StrCat("cannot write ", path.string(), ": ", ec.message()));
    }
  }
  if (!status.ok()) {
    std::filesystem::remove(temp, ec);
    return status;
  }
  // The rename is durable once the folder is; a folder that cannot be synced (some network
  // file systems) does not undo a complete write.
  (void)Sync(path.has_parent_path() ? path.parent_path() : std::filesystem::path("."), true);
  return status;
}

absl::Status WriteFileAtomically(const std::filesystem::path& path, std::string_view content) {
  return WriteFileAtomically(path, [&](std::ostream& out) {
    out.write(content.data(), static_cast<std::streamsize>(content.size()));
    return absl::OkStatus();
  });
}

}  // namespace shellsmooth
