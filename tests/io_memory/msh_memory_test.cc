// Peak heap of the MSH reader on adversarial files built here (counting allocator): declared
// counts cost nothing until their values arrive, floods of empty blocks and skipped sections
// cost nothing, and files of the smallest possible numbers cost a bounded multiple of the
// document they describe (docs/formats.md "Memory").
#include <cstring>
#include <string>

#include "absl/strings/str_cat.h"
#include "core/io/msh_reader.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/io_memory/counting_allocator.h"
#include "tests/io_memory/model_bytes.h"

namespace shellsmooth::testing {
namespace {

using ::testing::HasSubstr;

constexpr int64_t kAllowance = int64_t{1} << 20;
// Peak heap of the reader, at most this many times the document it returns.
constexpr double kMshPeakPerModel = 3.0;

constexpr char kAsciiHeader[] = "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n";

std::string BinaryHeader() {
  std::string s = "$MeshFormat\n4.1 1 8\n";
  const int32_t one = 1;
  s.append(reinterpret_cast<const char*>(&one), 4);
  s += "\n$EndMeshFormat\n";
  return s;
}

template <typename T>
void Put(std::string* s, T value) {
  s->append(reinterpret_cast<const char*>(&value), sizeof(T));
}

absl::Status ReadMeasured(const std::string& file, int64_t* peak_growth,
                          MshDocument* doc = nullptr) {
  const HeapPeak peak;
  absl::StatusOr<MshDocument> read = ReadMsh(file, "claims.msh");
  *peak_growth = peak.PeakGrowth();
  if (read.ok() && doc != nullptr) *doc = std::move(*read);
  return read.status();
}

// A count the rest of the file could hold (2 bytes a number in ASCII) but whose values never
// come: 20 MB of blanks follow. The reader fails at the first missing value having allocated
// nothing for the count.
TEST(MshMemory, DeclaredCountsCostNothingUntilTheirValuesArrive) {
  const std::string blanks(20 << 20, ' ');
  const std::string nodes = absl::StrCat(kAsciiHeader, "$Nodes\n1 2500000 1 2500000\n2 1 0 2500000\n",
                                         blanks);
  const std::string elements =
      absl::StrCat(kAsciiHeader, "$Nodes\n0 0 0 0\n$EndNodes\n$Elements\n1 2000000 1 2000000\n",
                   "2 1 3 2000000\n", blanks);
  const std::string parametrizations = absl::StrCat(
      kAsciiHeader, "$Parametrizations\n0 1\n1 900000 900000\n", blanks);
  const std::string physical_tags =
      absl::StrCat(kAsciiHeader, "$Entities\n1 0 0 0\n1 0 0 0 9000000\n", blanks);
  for (const std::string* file : {&nodes, &elements, &parametrizations, &physical_tags}) {
    int64_t peak = 0;
    absl::Status status = ReadMeasured(*file, &peak);
    EXPECT_EQ(status.code(), absl::StatusCode::kInvalidArgument);
    EXPECT_THAT(std::string(status.message()), HasSubstr("unexpected end of file"));
    EXPECT_LT(peak, kAllowance) << status.message();
  }
}

// Binary: a block of 600000 nodes whose data is all there, but whose first tag is 0. The
// reader stops at that tag having allocated no more than what it parsed.
TEST(MshMemory, BinaryCountsCostNothingBeforeTheirValues) {
  constexpr uint64_t kNodes = 600000;
  std::string file = BinaryHeader();
  file += "$Nodes\n";
  for (uint64_t v : {uint64_t{1}, kNodes, uint64_t{1}, kNodes}) Put(&file, v);
  for (int32_t v : {2, 1, 0}) Put(&file, v);
  Put(&file, kNodes);
  file.append(kNodes * 32, '\0');  // tag 0 first: invalid
  file += "\n$EndNodes\n";
  int64_t peak = 0;
  absl::Status status = ReadMeasured(file, &peak);
  EXPECT_THAT(std::string(status.message()), HasSubstr("node tag must be a positive integer"));
  EXPECT_LT(peak, kAllowance);
}

// Empty node and element blocks (8 bytes each) and small unknown sections carry nothing and
// cost nothing.
TEST(MshMemory, EmptyBlocksAndSkippedSectionsCostNothing) {
  constexpr int kBlocks = 1000000;
  std::string file = kAsciiHeader;
  absl::StrAppend(&file, "$Nodes\n", kBlocks, " 0 0 0\n");
  for (int i = 0; i < kBlocks; ++i) file += "2 1 0 0\n";
  file += "$EndNodes\n";
  absl::StrAppend(&file, "$Elements\n", kBlocks, " 0 0 0\n");
  for (int i = 0; i < kBlocks; ++i) file += "2 1 3 0\n";
  file += "$EndElements\n";
  for (int i = 0; i < kBlocks; ++i) file += "$Comments\n$EndComments\n";
  for (int i = 0; i < 1000; ++i) absl::StrAppend(&file, "$S", i, "\n$EndS", i, "\n");
  int64_t peak = 0;
  MshDocument doc;
  ASSERT_TRUE(ReadMeasured(file, &peak, &doc).ok());
  EXPECT_TRUE(doc.node_blocks.empty());
  EXPECT_TRUE(doc.element_blocks.empty());
  EXPECT_EQ(doc.skipped_sections.size(), 64u);
  EXPECT_EQ(doc.skipped_sections[0], "Comments");
  EXPECT_LT(peak, kAllowance);
}

// The smallest numbers ASCII allows ("1 " is 2 bytes, 8 in memory): the document is about 4
// times the file, and the reader's peak a bounded multiple of the document, not of any count.
TEST(MshMemory, SmallestNumbersCostABoundedMultipleOfTheDocument) {
  constexpr int kNodes = 1000000;
  std::string file = kAsciiHeader;
  absl::StrAppend(&file, "$Nodes\n1 ", kNodes, " 1 ", kNodes, "\n2 1 0 ", kNodes, "\n");
  for (int i = 1; i <= kNodes; ++i) absl::StrAppend(&file, i, "\n");
  for (int i = 1; i <= kNodes; ++i) file += "0 0 0\n";
  file += "$EndNodes\n";
  constexpr int kQuads = kNodes / 4;
  absl::StrAppend(&file, "$Elements\n1 ", kQuads, " 1 ", kQuads, "\n2 1 3 ", kQuads, "\n");
  for (int e = 0; e < kQuads; ++e) {
    absl::StrAppend(&file, e + 1, " ", 4 * e + 1, " ", 4 * e + 2, " ", 4 * e + 3, " ",
                    4 * e + 4, "\n");
  }
  file += "$EndElements\n";
  int64_t peak = 0;
  MshDocument doc;
  ASSERT_TRUE(ReadMeasured(file, &peak, &doc).ok());
  const int64_t model = ModelBytes(doc);
  std::cout << "file " << file.size() << " bytes, document " << model << " bytes, peak heap "
            << peak << " bytes (" << static_cast<double>(peak) / static_cast<double>(model)
            << " x document)\n";
  EXPECT_LE(static_cast<double>(peak), kMshPeakPerModel * static_cast<double>(model));
  // The same in binary (8 bytes a number on both sides).
  std::string binary = BinaryHeader();
  binary += "$Nodes\n";
  for (uint64_t v : {uint64_t{1}, uint64_t{kNodes}, uint64_t{1}, uint64_t{kNodes}}) Put(&binary, v);
  for (int32_t v : {2, 1, 0}) Put(&binary, v);
  Put(&binary, uint64_t{kNodes});
  for (uint64_t i = 1; i <= kNodes; ++i) Put(&binary, i);
  for (int i = 0; i < 3 * kNodes; ++i) Put(&binary, 0.0);
  binary += "\n$EndNodes\n$Elements\n";
  for (uint64_t v : {uint64_t{1}, uint64_t{kQuads}, uint64_t{1}, uint64_t{kQuads}}) Put(&binary, v);
  for (int32_t v : {2, 1, 3}) Put(&binary, v);
  Put(&binary, uint64_t{kQuads});
  for (uint64_t e = 0; e < kQuads; ++e) {
    for (uint64_t v : {e + 1, 4 * e + 1, 4 * e + 2, 4 * e + 3, 4 * e + 4}) Put(&binary, v);
  }
  binary += "\n$EndElements\n";
  MshDocument from_binary;
  ASSERT_TRUE(ReadMeasured(binary, &peak, &from_binary).ok());
  EXPECT_EQ(ModelBytes(from_binary), model);
  EXPECT_LE(static_cast<double>(peak), kMshPeakPerModel * static_cast<double>(model));
}

}  // namespace
}  // namespace shellsmooth::testing
