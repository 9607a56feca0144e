#include "core/common/gzip.h"

#include <zlib.h>

#include <algorithm>
#include <array>
#include <limits>
#include <streambuf>

#include "absl/strings/str_cat.h"

namespace shellsmooth {
namespace {

// ISIZE of the last member (the inflated size modulo 2^32): a capacity hint only.
size_t TrailerSizeHint(std::string_view compressed) {
  if (compressed.size() < 18) return 0;
  const auto* p = reinterpret_cast<const unsigned char*>(compressed.data() + compressed.size() - 4);
  return static_cast<size_t>(p[0]) | (static_cast<size_t>(p[1]) << 8) |
         (static_cast<size_t>(p[2]) << 16) | (static_cast<size_t>(p[3]) << 24);
}

}  // namespace

bool IsGzip(std::string_view bytes) {
  return bytes.size() >= 2 && static_cast<unsigned char>(bytes[0]) == 0x1f &&
         static_cast<unsigned char>(bytes[1]) == 0x8b;
}

absl::StatusOr<std::string> InflateGzip(std::string_view compressed, int64_t max_output_bytes,
                                        std::string_view source) {
  const std::string source_name(source);
  z_stream stream{};
  if (inflateInit2(&stream, 15 + 16) != Z_OK) {  // 15 + 16: gzip wrapper only
    return absl::InternalError(absl::StrCat(source_name, ": cannot start gzip decompression"));
  }
  struct Closer {
    z_stream* s;
    ~Closer() { inflateEnd(s); }
  } closer{&stream};

  if (compressed.size() > std::numeric_limits<uInt>::max()) {
    return absl::ResourceExhaustedError(absl::StrCat(
        source_name, ": gzip input of ", compressed.size(), " bytes is larger than 4 GiB"));
  }
  std::string out;
  const size_t limit = max_output_bytes < 0 ? std::numeric_limits<size_t>::max()
                                            : static_cast<size_t>(max_output_bytes);
  // The trailer's size is what the input claims: reserve no more than the ratio bound allows.
  const size_t ratio_bound = std::max(static_cast<size_t>(kGzipMinAllowance),
                                      compressed.size() * static_cast<size_t>(kGzipMaxRatio));
  out.reserve(std::min({limit, ratio_bound,
                        std::max(TrailerSizeHint(compressed), compressed.size())}));
  std::array<char, 1 << 18> buffer;
  stream.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(compressed.data()));
  stream.avail_in = static_cast<uInt>(compressed.size());
  // Offset in `compressed` of the next byte zlib has not consumed.
  const auto offset = [&] { return compressed.size() - stream.avail_in; };
  for (;;) {
    stream.next_out = reinterpret_cast<Bytef*>(buffer.data());
    stream.avail_out = static_cast<uInt>(buffer.size());
    const int rc = inflate(&stream, Z_NO_FLUSH);
    const size_t produced = buffer.size() - stream.avail_out;
    if (produced > limit - out.size()) {
      return absl::ResourceExhaustedError(absl::StrCat(
          source_name, ": gzip data inflates to more than ", limit,
          " bytes, the limit for this input (compressed ", compressed.size(), " bytes)"));
    }
    const size_t total = out.size() + produced;
    if (total > static_cast<size_t>(kGzipMinAllowance) &&
        total / static_cast<size_t>(kGzipMaxRatio) > offset()) {
      return absl::ResourceExhaustedError(absl::StrCat(
          source_name, ": gzip data inflates more than ", kGzipMaxRatio,
          " times (", total, " bytes from the first ", offset(),
          "), which no mesh file does: refused as a possible gzip bomb (decompress the file "
          "first if it is genuine)"));
    }
    out.append(buffer.data(), produced);
    if (rc == Z_STREAM_END) {
      if (stream.avail_in == 0) return out;
      // Another member follows (concatenated .gz files), or trailing bytes.
      if (!IsGzip(compressed.substr(offset()))) {
        return absl::InvalidArgumentError(absl::StrCat(
            source_name, ": unexpected data after the end of the gzip stream at byte ",
            offset()));
      }
      if (inflateReset(&stream) != Z_OK) {
        return absl::InternalError(absl::StrCat(source_name, ": gzip reset failed"));
      }
      continue;
    }
    if (rc == Z_OK) continue;
    // Z_BUF_ERROR: no progress was possible although the output buffer was empty.
    if (rc == Z_BUF_ERROR && stream.avail_in == 0) {
      return absl::InvalidArgumentError(absl::StrCat(
          source_name, ": gzip data ends before the end of its stream (truncated?)"));
    }
    return absl::InvalidArgumentError(absl::StrCat(
        source_name, ": corrupt gzip data at byte ", offset(),
        stream.msg != nullptr ? absl::StrCat(" (", stream.msg, ")") : std::string()));
  }
}

absl::Status InflateIfGzip(std::string& bytes, int64_t max_output_bytes,
                           std::string_view source_name) {
  if (!IsGzip(bytes)) return absl::OkStatus();
  absl::StatusOr<std::string> inflated = InflateGzip(bytes, max_output_bytes, source_name);
  if (!inflated.ok()) return inflated.status();
  bytes = std::move(*inflated);
  return absl::OkStatus();
}

// Collects written bytes and deflates them into the sink whenever the buffer is full.
class GzipOutputStream::Buffer : public std::streambuf {
 public:
  explicit Buffer(std::ostream& sink) : sink_(sink) {
    ok_ = deflateInit2(&stream_, 6, Z_DEFLATED, 15 + 16, 8, Z_DEFAULT_STRATEGY) == Z_OK;
    setp(input_.data(), input_.data() + input_.size());
  }
  ~Buffer() override {
    if (!finished_) deflateEnd(&stream_);
  }

  bool Finish() {
    if (finished_) return ok_;
    finished_ = true;
    ok_ = ok_ && Deflate(Z_FINISH);
    deflateEnd(&stream_);
    ok_ = ok_ && static_cast<bool>(sink_.flush());
    return ok_;
  }

 protected:
  int_type overflow(int_type ch) override {
    if (finished_ || !Deflate(Z_NO_FLUSH)) return traits_type::eof();
    if (!traits_type::eq_int_type(ch, traits_type::eof())) {
      *pptr() = traits_type::to_char_type(ch);
      pbump(1);
    }
    return traits_type::not_eof(ch);
  }
  int sync() override { return finished_ || Deflate(Z_NO_FLUSH) ? 0 : -1; }

 private:
  // Compresses the pending input with `flush`, writing every output block to the sink.
  bool Deflate(int flush) {
    if (!ok_) return false;
    stream_.next_in = reinterpret_cast<Bytef*>(pbase());
    stream_.avail_in = static_cast<uInt>(pptr() - pbase());
    for (;;) {
      stream_.next_out = reinterpret_cast<Bytef*>(output_.data());
      stream_.avail_out = static_cast<uInt>(output_.size());
      const int rc = deflate(&stream_, flush);
      if (rc == Z_STREAM_ERROR) return ok_ = false;
      const size_t produced = output_.size() - stream_.avail_out;
      if (produced > 0 &&
          !sink_.write(output_.data(), static_cast<std::streamsize>(produced))) {
        return ok_ = false;
      }
      if (flush == Z_FINISH ? rc == Z_STREAM_END : stream_.avail_out != 0) break;
    }
    setp(input_.data(), input_.data() + input_.size());
    return true;
  }

  std::ostream& sink_;
  z_stream stream_{};
  bool ok_ = false;
  bool finished_ = false;
  std::array<char, 1 << 16> input_;
  std::array<char, 1 << 16> output_;
};

GzipOutputStream::GzipOutputStream(std::ostream& sink)
    : std::ostream(nullptr), buffer_(std::make_unique<Buffer>(sink)) {
  rdbuf(buffer_.get());
}

GzipOutputStream::~GzipOutputStream() = default;

absl::Status GzipOutputStream::Finish() {
  flush();
  const bool stream_ok = static_cast<bool>(*this);
  if (!buffer_->Finish() || !stream_ok) {
    setstate(std::ios::badbit);
    return absl::DataLossError("gzip output failed (compression or writing the file)");
  }
  return absl::OkStatus();
}

}  // namespace shellsmooth
