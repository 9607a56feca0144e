// gzip (RFC 1952) on input and output, through zlib: every reader accepts compressed bytes,
// recognised by their magic number (not by a file name), and `.gz` outputs are written
// compressed. Decompression is bounded: the output may not exceed a byte limit, and it stops
// as soon as it would, so a small "gzip bomb" costs at most the limit in memory and time.
#pragma once

#include <cstdint>
#include <memory>
#include <ostream>
#include <string>
#include <string_view>

#include "absl/status/statusor.h"

namespace shellsmooth {

// True when `bytes` starts with the gzip magic number 0x1f 0x8b.
bool IsGzip(std::string_view bytes);

// Bounds on decompression, whatever the caller's byte limit: the output may not outgrow
// kGzipMaxRatio × the compressed bytes consumed so far once it is past kGzipMinAllowance. Mesh
// files compress 2–10× and evenly; a gzip bomb (deflate reaches about 1032×) is thus stopped
// after at most a few MiB of output, in milliseconds.
inline constexpr int64_t kGzipMaxRatio = 64;
inline constexpr int64_t kGzipMinAllowance = int64_t{16} << 20;  // 16 MiB

// Inflates the gzip stream `compressed` (several concatenated members allowed, as gzip(1)
// writes them). At most `max_output_bytes` are produced (negative: no limit but the ratio
// bound above). Errors name `source_name`: RESOURCE_EXHAUSTED when the data would inflate
// beyond the limit or the ratio, INVALID_ARGUMENT for a corrupt or truncated stream or
// trailing garbage.
absl::StatusOr<std::string> InflateGzip(std::string_view compressed, int64_t max_output_bytes,
                                        std::string_view source_name);

// If `bytes` is gzip, replaces it by its inflated content (InflateGzip's bounds); otherwise
// leaves it unchanged.
absl::Status InflateIfGzip(std::string& bytes, int64_t max_output_bytes,
                           std::string_view source_name);

// An output stream that writes gzip (deflate level 6, no file name, modification time 0, so
// equal content gives equal bytes) into `sink`. Call Finish() once after the last write: it
// flushes the stream end and reports whether everything reached `sink`. `sink` must outlive it.
class GzipOutputStream : public std::ostream {
 public:
  explicit GzipOutputStream(std::ostream& sink);
  ~GzipOutputStream() override;
  GzipOutputStream(const GzipOutputStream&) = delete;
  GzipOutputStream& operator=(const GzipOutputStream&) = delete;

  // DATA_LOSS when compression or the sink failed.
  absl::Status Finish();

 private:
  class Buffer;
  std::unique_ptr<Buffer> buffer_;
};

}  // namespace shellsmooth
