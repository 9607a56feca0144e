// gzip input and output (core/common/gzip.h, input_file.h, atomic_file.h): round trips, the
// stream errors a reader must name, and the bound that stops a gzip bomb early.
#include "core/common/gzip.h"

#include <gtest/gtest.h>
#include <sys/resource.h>
#include <zlib.h>

#include <ctime>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>

#include "core/common/atomic_file.h"
#include "core/common/input_file.h"
#include "tests/common/gzip_bomb.h"
#include "tests/common/test_files.h"

namespace shellsmooth {
namespace {

namespace fs = std::filesystem;

std::string Gzip(const std::string& text) {
  std::ostringstream sink;
  GzipOutputStream gz(sink);
  gz << text;
  EXPECT_TRUE(gz.Finish().ok());
  return sink.str();
}

std::string SomeText(size_t n) {
  std::mt19937 rng(7);
  std::string text;
  text.reserve(n);
  while (text.size() < n) text += std::to_string(rng() % 100000) + (rng() % 9 == 0 ? "\n" : " ");
  return text;
}

fs::path Scratch(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("shellsmooth_gzip_test_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

TEST(Gzip, RoundTripIsExactAndDeterministic) {
  const std::string text = SomeText(3'000'000);
  const std::string packed = Gzip(text);
  EXPECT_TRUE(IsGzip(packed));
  EXPECT_LT(packed.size(), text.size() / 2);
  EXPECT_EQ(Gzip(text), packed);  // no time stamp or name in the header
  absl::StatusOr<std::string> back = InflateGzip(packed, text.size(), "t");
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_EQ(*back, text);
  // One byte less than needed is refused, naming the limit.
  absl::StatusOr<std::string> tight = InflateGzip(packed, text.size() - 1, "t");
  EXPECT_TRUE(absl::IsResourceExhausted(tight.status())) << tight.status();
  EXPECT_NE(tight.status().message().find(std::to_string(text.size() - 1)), std::string::npos);
}

TEST(Gzip, EmptyInputAndConcatenatedMembers) {
  absl::StatusOr<std::string> empty = InflateGzip(Gzip(""), 10, "t");
  ASSERT_TRUE(empty.ok()) << empty.status();
  EXPECT_EQ(*empty, "");
  absl::StatusOr<std::string> two = InflateGzip(Gzip("abc") + Gzip("def"), 100, "t");
  ASSERT_TRUE(two.ok()) << two.status();
  EXPECT_EQ(*two, "abcdef");
}

TEST(Gzip, BrokenStreamsAreNamedErrors) {
  const std::string packed = Gzip(SomeText(100'000));
  absl::StatusOr<std::string> truncated =
      InflateGzip(packed.substr(0, packed.size() / 2), 1 << 30, "cut.msh.gz");
  EXPECT_TRUE(absl::IsInvalidArgument(truncated.status())) << truncated.status();
  EXPECT_NE(truncated.status().message().find("cut.msh.gz"), std::string::npos);
  EXPECT_NE(truncated.status().message().find("truncated"), std::string::npos);

  std::string corrupt = packed;
  for (size_t i = 20; i < 60; ++i) corrupt[i] = static_cast<char>(~corrupt[i]);
  EXPECT_TRUE(absl::IsInvalidArgument(InflateGzip(corrupt, 1 << 30, "c").status()));

  absl::StatusOr<std::string> trailing = InflateGzip(packed + "junk", 1 << 30, "t");
  EXPECT_TRUE(absl::IsInvalidArgument(trailing.status())) << trailing.status();
  EXPECT_NE(trailing.status().message().find("after the end"), std::string::npos);

  std::string bad_crc = Gzip("hello world");
  bad_crc[bad_crc.size() - 6] ^= 1;
  EXPECT_TRUE(absl::IsInvalidArgument(InflateGzip(bad_crc, 100, "t").status()));
}

// Peak resident memory of this process so far, MiB.
double PeakRssMiB() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<double>(usage.ru_maxrss) / 1024.0;
}

TEST(Gzip, BombIsRefusedEarlyWithoutAnyLimit) {
  const std::string bomb = testing::GzipZeroBomb(10 * 1024);  // claims 10 GiB of zeros
  ASSERT_LT(bomb.size(), size_t{12} << 20);
  const double rss_before = PeakRssMiB();
  const std::clock_t start = std::clock();  // CPU time: not inflated by a loaded machine
  absl::StatusOr<std::string> out = InflateGzip(bomb, /*max_output_bytes=*/-1, "bomb.msh.gz");
  const double seconds = static_cast<double>(std::clock() - start) / CLOCKS_PER_SEC;
  EXPECT_TRUE(absl::IsResourceExhausted(out.status())) << out.status();
  EXPECT_NE(out.status().message().find("bomb.msh.gz"), std::string::npos);
  EXPECT_NE(out.status().message().find("gzip bomb"), std::string::npos);
  EXPECT_LT(seconds, 1.0);
  // The ratio bound stops the output a little past kGzipMinAllowance (16 MiB).
  EXPECT_LT(PeakRssMiB() - rss_before, 64.0);
}

TEST(Gzip, HighlyCompressibleButGenuineDataPasses) {
  // 40 MiB of a repetitive table compresses about 50x, far better than mesh files (2-10x), but
  // stays within the ratio bound all along.
  std::string text;
  for (int i = 0; text.size() < (size_t{40} << 20); ++i) {
    text += std::to_string(i % 200) + " 0 0 " + std::to_string((i / 200) % 7) + ".5\n";
  }
  const std::string packed = Gzip(text);
  ASSERT_GT(text.size(), packed.size() * 30);
  absl::StatusOr<std::string> back = InflateGzip(packed, -1, "t");
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_EQ(back->size(), text.size());
}

TEST(InputFile, ReadsPlainAndGzipFilesAlike) {
  const fs::path dir = Scratch("input");
  const std::string text = SomeText(200'000);
  { std::ofstream(dir / "plain.msh", std::ios::binary) << text; }
  { std::ofstream(dir / "packed.msh", std::ios::binary) << Gzip(text); }  // no .gz in the name
  absl::StatusOr<std::string> plain = ReadInputFile(dir / "plain.msh", "MSH file");
  absl::StatusOr<std::string> packed = ReadInputFile(dir / "packed.msh", "MSH file");
  ASSERT_TRUE(plain.ok() && packed.ok());
  EXPECT_EQ(*plain, text);
  EXPECT_EQ(*packed, text);
  absl::StatusOr<std::string> missing = ReadInputFile(dir / "none.msh", "MSH file");
  EXPECT_TRUE(absl::IsNotFound(missing.status()));
  EXPECT_NE(missing.status().message().find("none.msh"), std::string::npos);
  EXPECT_EQ(WithoutGzipSuffix("a/b.msh.GZ"), fs::path("a/b.msh"));
  EXPECT_EQ(WithoutGzipSuffix("a/b.msh"), fs::path("a/b.msh"));
  fs::remove_all(dir);
}

TEST(AtomicFile, GzNamesAreWrittenCompressed) {
  const fs::path dir = Scratch("atomic");
  const std::string text = SomeText(100'000);
  for (const char* name : {"out.msh.gz", "out.msh"}) {
    ASSERT_TRUE(WriteFileAtomically(dir / name, [&](std::ostream& out) {
                  out << text;
                  return absl::OkStatus();
                }).ok());
    const std::string raw = ::shellsmooth::testing::ReadFileBytes(dir / name);
    EXPECT_EQ(IsGzip(raw), std::string(name).ends_with(".gz")) << name;
    absl::StatusOr<std::string> back = ReadInputFile(dir / name, "file");
    ASSERT_TRUE(back.ok());
    EXPECT_EQ(*back, text);
  }
  // A failing writer leaves nothing, compressed or not.
  EXPECT_FALSE(WriteFileAtomically(dir / "bad.msh.gz", [](std::ostream& out) {
                 out << "partial";
                 return absl::InvalidArgumentError("stop");
               }).ok());
  EXPECT_FALSE(fs::exists(dir / "bad.msh.gz"));
  size_t files = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir)) ++files;
  EXPECT_EQ(files, 2u);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace shellsmooth
