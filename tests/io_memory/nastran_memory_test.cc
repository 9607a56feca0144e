// Peak heap of the Nastran reader on adversarial decks built here (counting allocator):
// comment, blank and continuation floods cost nothing whatever their size, and a deck of many
// small cards costs a bounded multiple of the mesh it describes (docs/formats.md "Memory").
#include <chrono>
#include <string>

#include "absl/strings/str_cat.h"
#include "core/io/nastran_reader.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/io_memory/counting_allocator.h"
#include "tests/io_memory/model_bytes.h"

namespace shellsmooth::testing {
namespace {

using ::testing::HasSubstr;

// Heap a flood may cost at most, whatever its size: the reader's fixed buffers.
constexpr int64_t kFloodAllowance = int64_t{1} << 20;
// Peak heap of a deck of many cards, at most this many times its decoded model.
constexpr double kNastranPeakPerModel = 4.0;

std::string Repeat(std::string_view line, int64_t times) {
  std::string out;
  out.reserve(line.size() * static_cast<size_t>(times));
  for (int64_t i = 0; i < times; ++i) out.append(line);
  return out;
}

struct Flood {
  const char* name;
  std::string head;  // the deck before the flood
  std::string line;  // repeated
  int64_t times;
  std::string tail;
};

// A valid triangle after the flood: the deck reads, so the peak includes a whole parse.
const char kTriangle[] =
    "GRID,1,,0.,0.,0.\nGRID,2,,1.,0.,0.\nGRID,3,,0.,1.,0.\nCTRIA3,1,1,1,2,3\n";

class NastranFloodTest : public ::testing::TestWithParam<Flood> {};

std::string FloodName(const ::testing::TestParamInfo<Flood>& param) {
  return param.param.name;
}

TEST_P(NastranFloodTest, CostsNothing) {
  const Flood& flood = GetParam();
  const std::string deck =
      absl::StrCat(flood.head, Repeat(flood.line, flood.times), flood.tail, "ENDDATA\n");
  const HeapPeak peak;
  const auto start = std::chrono::steady_clock::now();
  NastranReadStats stats;
  absl::StatusOr<ShellMesh> mesh = ReadNastran(deck, "flood.bdf", &stats);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::cout << flood.name << ": " << deck.size() << " bytes, peak heap " << peak.PeakGrowth()
            << " bytes, " << seconds << " s\n";
  EXPECT_LT(peak.PeakGrowth(), kFloodAllowance) << flood.name;
  EXPECT_LT(seconds, 10.0) << flood.name;  // ~0.3 s per 20 MB on one core
  if (mesh.ok()) {
    EXPECT_EQ(mesh->NumElements(), 1) << flood.name;
  } else {
    EXPECT_EQ(mesh.status().code(), absl::StatusCode::kInvalidArgument);
    EXPECT_THAT(std::string(mesh.status().message()), HasSubstr("flood.bdf:")) << flood.name;
  }
}

INSTANTIATE_TEST_SUITE_P(
    Floods, NastranFloodTest,
    ::testing::Values(
        // The deck of the field report: one GRID, one CQUAD4 and ten million '+' lines
        // (20 MB); the CQUAD4 names GRIDs that do not exist.
        Flood{"plus_continuations", "BEGIN BULK\nGRID,1,,0.,0.,0.\nCQUAD4,1,1,1,2,3,4\n",
              "+\n", 10000000, ""},
        // Small-field continuations of a skipped card, with data in every field.
        Flood{"small_field_continuations", "PSHELL  1       1       1.0\n",
              "+       1.0     2.0     3.0     4.0     5.0     6.0     7.0     8.0\n", 200000,
              kTriangle},
        // Tab-separated continuations (each is tab-expanded before it is split).
        Flood{"tab_continuations", "PCOMP\t1\n", "+\t1.0\t2.0\t3.0\t4.0\t5.0\n", 1000000,
              kTriangle},
        // Free-field continuations (blank field 1) of a GRID.
        Flood{"free_field_continuations", "GRID,7,,0.,0.,0.\n", ",1,2,3,4,5,6,7,8\n", 1000000,
              kTriangle},
        // Large-field continuations.
        Flood{"large_field_continuations", "GRID*   7               0               0.0\n",
              "*       0.0             0\n", 500000, kTriangle},
        Flood{"comments", "BEGIN BULK\n", "$ a comment line\n", 1000000, kTriangle},
        Flood{"blank_lines", "", "\n", 10000000, kTriangle},
        Flood{"blank_lines_crlf", "", "  \r\n", 4000000, kTriangle},
        // Executive and case control before BEGIN BULK.
        Flood{"case_control", "SOL 101\nCEND\n", "SUBCASE 1\n", 1000000,
              absl::StrCat("BEGIN BULK\n", kTriangle)}),
    FloodName);

// The 20 MB deck answers with the error naming the card at fault.
TEST(NastranMemory, ContinuationDeckNamesTheElement) {
  const std::string deck = absl::StrCat("BEGIN BULK\nGRID,1,,0.,0.,0.\nCQUAD4,1,1,1,2,3,4\n",
                                        Repeat("+\n", 10000000), "ENDDATA\n");
  absl::StatusOr<ShellMesh> mesh = ReadNastran(deck, "flood.bdf");
  ASSERT_FALSE(mesh.ok());
  EXPECT_THAT(std::string(mesh.status().message()),
              HasSubstr("flood.bdf:3: CQUAD4 1 references undefined GRID 2"));
}

// Skipped cards are counted by name up to 256 names; a deck of a million distinct names costs
// no more than that.
TEST(NastranMemory, DistinctSkippedCardNamesAreBounded) {
  std::string deck;
  for (int i = 0; i < 1000000; ++i) absl::StrAppend(&deck, "X", i, "\n");
  deck += kTriangle;
  const HeapPeak peak;
  NastranReadStats stats;
  absl::StatusOr<ShellMesh> mesh = ReadNastran(deck, "names.bdf", &stats);
  ASSERT_TRUE(mesh.ok()) << mesh.status();
  EXPECT_LT(peak.PeakGrowth(), kFloodAllowance);
  EXPECT_EQ(stats.skipped_cards.size(), 257u);
  int64_t skipped = 0;
  for (const auto& [name, count] : stats.skipped_cards) skipped += count;
  EXPECT_EQ(skipped, 1000000);
  EXPECT_EQ(stats.skipped_cards.at("(other)"), 1000000 - 256);
}

// A deck of many small cards: the peak is a bounded multiple of the mesh it builds (the card
// records, their id index and the mesh), however short the cards are.
TEST(NastranMemory, ManySmallCardsCostABoundedMultipleOfTheModel) {
  for (const bool quads : {false, true}) {
    constexpr int kGrids = 400000;
    std::string deck;
    for (int i = 1; i <= kGrids; ++i) absl::StrAppend(&deck, "GRID,", i, "\n");
    const int elements = quads ? kGrids / 4 : kGrids / 3;
    for (int e = 0; e < elements; ++e) {
      if (quads) {
        absl::StrAppend(&deck, "CQUAD4,", e + 1, ",1,", 4 * e + 1, ",", 4 * e + 2, ",",
                        4 * e + 3, ",", 4 * e + 4, "\n");
      } else {
        absl::StrAppend(&deck, "CTRIA3,", e + 1, ",1,", 3 * e + 1, ",", 3 * e + 2, ",",
                        3 * e + 3, "\n");
      }
    }
    const HeapPeak peak;
    absl::StatusOr<ShellMesh> mesh = ReadNastran(deck, "grids.bdf");
    ASSERT_TRUE(mesh.ok()) << mesh.status();
    const int64_t model = ModelBytes(*mesh);
    std::cout << (quads ? "quads" : "triangles") << ": deck " << deck.size() << " bytes, model "
              << model << " bytes, peak heap " << peak.PeakGrowth() << " bytes ("
              << static_cast<double>(peak.PeakGrowth()) / static_cast<double>(model)
              << " x model)\n";
    EXPECT_LE(static_cast<double>(peak.PeakGrowth()), kNastranPeakPerModel * model);
  }
}

}  // namespace
}  // namespace shellsmooth::testing
