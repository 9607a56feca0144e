// Peak heap of gzip inflation (counting allocator): a gzip bomb costs at most the ratio bound
// of core/common/gzip.h or the caller's limit, whichever is smaller, and a forged size in the
// gzip trailer reserves nothing beyond that bound (docs/formats.md "Memory").
#include <string>

#include "core/common/gzip.h"
#include "gtest/gtest.h"
#include "tests/common/gzip_bomb.h"
#include "tests/io_memory/counting_allocator.h"

namespace shellsmooth::testing {
namespace {

TEST(GzipMemory, BombCostsAtMostTheRatioBound) {
  const std::string bomb = GzipZeroBomb(1024);  // 1 GiB of zeros in ~1 MB
  const HeapPeak peak;
  absl::StatusOr<std::string> out = InflateGzip(bomb, -1, "bomb.gz");
  EXPECT_EQ(out.status().code(), absl::StatusCode::kResourceExhausted);
  // The output string (doubling) up to the bound, and zlib's buffer.
  const int64_t bound = std::max<int64_t>(kGzipMinAllowance,
                                          kGzipMaxRatio * static_cast<int64_t>(bomb.size()));
  std::cout << "bomb " << bomb.size() << " bytes: peak heap " << peak.PeakGrowth() << "\n";
  EXPECT_LE(peak.PeakGrowth(), 2 * bound + (int64_t{1} << 20));
}

TEST(GzipMemory, ByteLimitBoundsThePeak) {
  const std::string bomb = GzipZeroBomb(64);
  const HeapPeak peak;
  absl::StatusOr<std::string> out = InflateGzip(bomb, int64_t{4} << 20, "bomb.gz");
  EXPECT_EQ(out.status().code(), absl::StatusCode::kResourceExhausted);
  EXPECT_LE(peak.PeakGrowth(), 2 * (int64_t{4} << 20) + (int64_t{2} << 20));  // doubling
}

// The trailer's ISIZE claims 4 GiB - 1: the output is not sized from it.
TEST(GzipMemory, ForgedTrailerSizeIsNotTrusted) {
  std::string small = GzipZeroBomb(4);
  for (int k = 1; k <= 4; ++k) small[small.size() - k] = static_cast<char>(0xff);
  const HeapPeak peak;
  absl::StatusOr<std::string> out = InflateGzip(small, -1, "forged.gz");
  EXPECT_FALSE(out.ok());  // the trailer no longer matches the data
  EXPECT_LE(peak.PeakGrowth(), 2 * kGzipMinAllowance + (int64_t{1} << 20));
}

}  // namespace
}  // namespace shellsmooth::testing
