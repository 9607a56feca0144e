// A gzip "bomb" for the tests of bounded decompression: a small stream that claims `mebibytes`
// MiB of zeros, built without compressing them all. After a full flush deflate starts afresh,
// so the compressed bytes of every further MiB are the same block, repeated.
#pragma once

#include <gtest/gtest.h>
#include <zlib.h>

#include <string>

namespace shellsmooth::testing {

inline std::string GzipZeroBomb(int mebibytes) {
  z_stream s{};
  EXPECT_EQ(deflateInit2(&s, 9, Z_DEFLATED, 15 + 16, 9, Z_DEFAULT_STRATEGY), Z_OK);
  const std::string zeros(1 << 20, '\0');
  std::string out(1 << 16, '\0');
  auto step = [&](int flush) {
    s.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(zeros.data()));
    s.avail_in = static_cast<uInt>(flush == Z_FINISH ? 0 : zeros.size());
    s.next_out = reinterpret_cast<Bytef*>(out.data());
    s.avail_out = static_cast<uInt>(out.size());
    deflate(&s, flush);
    return out.substr(0, out.size() - s.avail_out);
  };
  std::string bomb = step(Z_FULL_FLUSH);
  const std::string block = step(Z_FULL_FLUSH);
  EXPECT_EQ(step(Z_FULL_FLUSH), block);  // the repetition the construction relies on
  for (int i = 3; i < mebibytes; ++i) bomb += block;
  bomb += step(Z_FINISH);
  deflateEnd(&s);
  return bomb;
}

}  // namespace shellsmooth::testing
