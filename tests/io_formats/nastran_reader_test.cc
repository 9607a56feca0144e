#include "core/io/nastran_reader.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include "tests/io_formats/test_meshes.h"

namespace shellsmooth {
namespace {

using ::testing::HasSubstr;

TEST(ParseNastranRealTest, AcceptsNastranForms) {
  EXPECT_EQ(ParseNastranReal("1.5-3"), 1.5e-3);
  EXPECT_EQ(ParseNastranReal("1.5+3"), 1.5e3);
  EXPECT_EQ(ParseNastranReal("1.+2"), 100.0);
  EXPECT_EQ(ParseNastranReal(".5"), 0.5);
  EXPECT_EQ(ParseNastranReal("-1."), -1.0);
  EXPECT_EQ(ParseNastranReal("+2.5"), 2.5);
  EXPECT_EQ(ParseNastranReal("1.5E-3"), 1.5e-3);
  EXPECT_EQ(ParseNastranReal("1.5e+03"), 1.5e3);
  EXPECT_EQ(ParseNastranReal("1.5D-3"), 1.5e-3);
  EXPECT_EQ(ParseNastranReal("-.25d1"), -2.5);
  EXPECT_EQ(ParseNastranReal("7"), 7.0);
  EXPECT_EQ(ParseNastranReal("-7-1"), -0.7);
  EXPECT_EQ(ParseNastranReal("0.1"), 0.1);
  EXPECT_EQ(ParseNastranReal("4.9-324"), 4.9e-324);
  EXPECT_TRUE(std::signbit(*ParseNastranReal("-0.")));
}

TEST(ParseNastranRealTest, RejectsNonNumbersAndNonFinite) {
  for (const char* text : {"", "abc", "NaN", "nan", "Inf", "-inf", "1.5E", "1.5-", "1..5",
                           ".", "-", "+.", "1.5E+-3", "1. 5", "1,5", "0x10", "1.5f",
                           "1.+999", "-1.0E400", "1.0e-400", "E5", "--1."}) {
    EXPECT_FALSE(ParseNastranReal(text).has_value()) << "'" << text << "'";
  }
}

TEST(ParseNastranIntegerTest, Forms) {
  EXPECT_EQ(ParseNastranInteger("12"), 12);
  EXPECT_EQ(ParseNastranInteger("+12"), 12);
  EXPECT_EQ(ParseNastranInteger("-3"), -3);
  EXPECT_EQ(ParseNastranInteger("-9223372036854775808"), std::numeric_limits<int64_t>::min());
  EXPECT_EQ(ParseNastranInteger("9223372036854775807"), std::numeric_limits<int64_t>::max());
  for (const char* text : {"", "+", "1.", "1.0", "1e3", "12a", "9223372036854775808",
                           "-9223372036854775809", " 1"}) {
    EXPECT_FALSE(ParseNastranInteger(text).has_value()) << "'" << text << "'";
  }
}

// The mesh all three same_mesh_*.bdf decks describe.
void ExpectSameMesh(const ShellMesh& mesh) {
  ASSERT_EQ(mesh.NumNodes(), 6);
  EXPECT_EQ(mesh.node_tags, (std::vector<int64_t>{10, 20, 30, 40, 50, 60}));
  const std::vector<Vec3> xyz = {Vec3(0, 0, 0),         Vec3(1.5e-3, 0.5, -1),
                                 Vec3(100, 0.25, 2.5),  Vec3(0, 1, 0),
                                 Vec3(1.5e-3, 1.5, -1), Vec3(100, 1.25, 2.5)};
  for (int i = 0; i < 6; ++i) {
    for (int k = 0; k < 3; ++k) {
      EXPECT_EQ(mesh.xyz[i][k], xyz[i][k]) << "node " << mesh.node_tags[i] << " axis " << k;
    }
    EXPECT_EQ(mesh.classification[i], (EntityRef{EntityDim::kNone, 0}));
    EXPECT_EQ(mesh.NodeIndex(mesh.node_tags[i]), i);
  }
  EXPECT_EQ(mesh.element_tags, (std::vector<int64_t>{100, 101, 200}));
  EXPECT_EQ(mesh.element_face, (std::vector<int>{7, 7, 8}));
  ASSERT_EQ(mesh.NumElements(), 3);
  EXPECT_EQ(mesh.element_nodes[0], (std::array<int32_t, 4>{0, 1, 4, 3}));
  EXPECT_EQ(mesh.element_nodes[1], (std::array<int32_t, 4>{1, 2, 5, 4}));
  EXPECT_EQ(mesh.element_nodes[2], (std::array<int32_t, 4>{0, 4, 3, -1}));
  EXPECT_TRUE(mesh.topology.points.empty());
  EXPECT_TRUE(mesh.lines.empty());
  EXPECT_TRUE(mesh.points.empty());
}

class SameMeshTest : public ::testing::TestWithParam<std::string> {};

TEST_P(SameMeshTest, DeckDescribesTheReferenceMesh) {
  const std::filesystem::path path = testing::IoFormatsDir() / "decks" / GetParam();
  NastranReadStats stats;
  absl::StatusOr<ShellMesh> mesh = ReadNastranFile(path, &stats);
  ASSERT_TRUE(mesh.ok()) << mesh.status();
  ExpectSameMesh(*mesh);
  EXPECT_EQ(stats.grid_cards, 6);
  EXPECT_EQ(stats.cquad4_cards, 2);
  EXPECT_EQ(stats.ctria3_cards, 1);
  EXPECT_TRUE(stats.begin_bulk);
  EXPECT_EQ(stats.skipped_cards.count("PSHELL"), 1u);
  EXPECT_EQ(stats.skipped_cards.at("PSHELL"), 1);
}

INSTANTIATE_TEST_SUITE_P(Formats, SameMeshTest,
                         ::testing::Values("same_mesh_small.bdf", "same_mesh_large.bdf",
                                           "same_mesh_free.bdf"));

TEST(NastranReaderTest, SmallDeckStatsAndEnddata) {
  NastranReadStats stats;
  const std::string content =
      testing::ReadFileContent(testing::IoFormatsDir() / "decks" / "same_mesh_small.bdf");
  absl::StatusOr<ShellMesh> mesh = ReadNastran(content, "small", &stats);
  ASSERT_TRUE(mesh.ok()) << mesh.status();
  EXPECT_TRUE(stats.enddata);  // the garbage GRID after ENDDATA was not read
  EXPECT_EQ(stats.skipped_cards, (std::map<std::string, int64_t>{{"MAT1", 1}, {"PSHELL", 1}}));
  EXPECT_EQ(stats.comment_lines, 1);  // "$ Nastran number forms" (the first is before BEGIN BULK)
}

TEST(NastranReaderTest, WithoutBeginBulkTheWholeFileIsBulk) {
  const std::string deck =
      "GRID,1,,0.,0.,0.\nGRID,2,,1.,0.,0.\nGRID,3,,0.,1.,0.\nCTRIA3,9,,1,2,3\n";
  NastranReadStats stats;
  absl::StatusOr<ShellMesh> mesh = ReadNastran(deck, "t", &stats);
  ASSERT_TRUE(mesh.ok()) << mesh.status();
  EXPECT_FALSE(stats.begin_bulk);
  EXPECT_FALSE(stats.enddata);
  EXPECT_EQ(mesh->element_face, (std::vector<int>{9}));  // blank PID defaults to EID
  EXPECT_EQ(mesh->element_nodes[0], (std::array<int32_t, 4>{0, 1, 2, -1}));
}

TEST(NastranReaderTest, ElementsBeforeGridsAndCrlfAndLowerCase) {
  const std::string deck =
      "begin bulk\r\nctria3,1,4,30,10,20\r\ngrid,30,,0.,1.,0.\r\ngrid,10,,0.,0.,0.\r\n"
      "grid,20,,1.,0.,0.\r\nenddata\r\n";
  absl::StatusOr<ShellMesh> mesh = ReadNastran(deck, "t", nullptr);
  ASSERT_TRUE(mesh.ok()) << mesh.status();
  EXPECT_EQ(mesh->node_tags, (std::vector<int64_t>{30, 10, 20}));  // card order
  EXPECT_EQ(mesh->element_nodes[0], (std::array<int32_t, 4>{0, 1, 2, -1}));
  EXPECT_EQ(mesh->xyz[0], Vec3(0, 1, 0));
}

TEST(NastranReaderTest, SkippedCardsWithContinuationsAreCountedOnce) {
  const std::string deck =
      "BEGIN BULK\n"
      "PCOMP          1                                                        +P1\n"
      "+P1           1      .1      0.     YES\n"
      "+P2           1      .1     90.     YES\n"
      "PCOMP*                 2\n"
      "*\n"
      "GRID,1,,0.,0.,0.\nGRID,2,,1.,0.,0.\nGRID,3,,0.,1.,0.\nCTRIA3,9,1,1,2,3\n";
  NastranReadStats stats;
  absl::StatusOr<ShellMesh> mesh = ReadNastran(deck, "t", &stats);
  ASSERT_TRUE(mesh.ok()) << mesh.status();
  EXPECT_EQ(stats.skipped_cards, (std::map<std::string, int64_t>{{"PCOMP", 2}}));
}

TEST(NastranReaderTest, ErrorsStillFillStatsUpToTheFailure) {
  NastranReadStats stats;
  const std::string deck = "BEGIN BULK\nGRID,1,,0.,0.,0.\nGRID,2,,x,0.,0.\n";
  absl::StatusOr<ShellMesh> mesh = ReadNastran(deck, "deck.bdf", &stats);
  ASSERT_FALSE(mesh.ok());
  EXPECT_EQ(mesh.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(mesh.status().message(), HasSubstr("deck.bdf:3: GRID 2: field X1 'x'"));
  EXPECT_EQ(stats.grid_cards, 2);
  EXPECT_TRUE(stats.begin_bulk);
}

TEST(NastranReaderTest, MissingFileIsNotFound) {
  absl::StatusOr<ShellMesh> mesh =
      ReadNastranFile(testing::IoFormatsDir() / "decks" / "no_such_file.bdf");
  EXPECT_EQ(mesh.status().code(), absl::StatusCode::kNotFound);
  EXPECT_THAT(mesh.status().message(), HasSubstr("no_such_file.bdf"));
}

}  // namespace
}  // namespace shellsmooth
