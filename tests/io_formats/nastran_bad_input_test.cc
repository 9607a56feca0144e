// Bad-input corpus (tests/io_formats/bad_input/*.bdf): every file must give an
// InvalidArgumentError whose message names the file, the line and the problem. Plus truncated
// decks that must never crash.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <set>
#include <string>
#include <vector>

#include "core/io/nastran_reader.h"
#include "tests/io_formats/test_meshes.h"

namespace shellsmooth {
namespace {

using ::testing::HasSubstr;

struct BadCase {
  std::string file;                 // in bad_input/, without ".bdf"
  int line;                         // expected line in "<file>.bdf:<line>:" (0: no line)
  std::vector<std::string> needles;  // expected substrings of the message
};

std::vector<BadCase> BadCases() {
  return {
      {"missing_continuation_marker", 3, {"GRID* 1", "missing continuation", "'+G1'", "line 4"}},
      {"missing_continuation_large", 5, {"GRID* 3", "field X3 is missing", "missing continuation"}},
      {"missing_continuation_at_end", 7, {"CQUAD4 1", "missing continuation", "deck ends"}},
      {"quad_missing_continuation", 7, {"CQUAD4* 1", "field G3 is missing", "continuation"}},
      {"non_numeric", 4, {"GRID 2", "field X2 'abc'", "not a finite real number"}},
      {"nan", 5, {"GRID 3", "field X1 'NaN'", "not a finite real number"}},
      {"inf", 6, {"GRID 4", "field X2 'inf'", "not a finite real number"}},
      {"overflow", 4, {"GRID 2", "field X1 '1.+999'", "outside the double range"}},
      {"bad_exponent", 4, {"GRID 2", "field X1 '1.5E'"}},
      {"embedded_blank", 4, {"GRID 2", "field X1 '1. 5'"}},
      {"duplicate_grid", 6, {"duplicate GRID id 2", "first defined at duplicate_grid.bdf:4"}},
      {"undefined_grid", 7, {"CQUAD4 7 references undefined GRID 99", "field G3"}},
      {"repeated_node", 7, {"CTRIA3 5 has a repeated node", "GRID 2 is both G1 and G3"}},
      {"empty_deck", 0, {"empty_deck.bdf: empty deck", "no CTRIA3 or CQUAD4", "4 GRID cards",
                         "1 other cards"}},
      {"empty_file", 0, {"empty_file.bdf: empty deck", "0 GRID cards", "no BEGIN BULK"}},
      {"coordinate_system_cp", 4, {"GRID 2", "field CP '5'", "coordinate systems are not supported"}},
      {"coordinate_system_cd", 5, {"GRID 3", "field CD '12'", "coordinate systems are not supported"}},
      {"real_for_integer", 7, {"CQUAD4 1.5", "field EID '1.5'", "real number where an integer"}},
      {"bad_card_name", 7, {"field 1 '12345'", "not a bulk data card name"}},
      {"orphan_continuation", 3, {"continuation line '+C1' without a card"}},
      {"too_many_free_fields", 7, {"more than 10 fields"}},
      {"duplicate_element", 8, {"CTRIA3 1: duplicate element id", "first used by CQUAD4 at"}},
      {"negative_grid_id", 5, {"GRID -3", "field ID '-3'", "must be an integer >= 1"}},
      {"include", 3, {"INCLUDE is not supported"}},
      {"blank_grid_field", 7, {"CQUAD4 1", "field G4", "blank but required"}},
      {"pid_too_large", 7, {"CQUAD4 1", "field PID '99999999999'", "32-bit"}},
      {"executive_without_begin_bulk", 2, {"field 1 'SOL 101'", "not a bulk data card name"}},
  };
}

class BadInputTest : public ::testing::TestWithParam<BadCase> {};

TEST_P(BadInputTest, IsInvalidArgumentNamingLineAndProblem) {
  const BadCase& c = GetParam();
  const std::filesystem::path path = testing::IoFormatsDir() / "bad_input" / (c.file + ".bdf");
  ASSERT_TRUE(std::filesystem::exists(path)) << path;
  const std::string content = testing::ReadFileContent(path);
  absl::StatusOr<ShellMesh> mesh = ReadNastran(content, c.file + ".bdf");
  ASSERT_FALSE(mesh.ok()) << c.file << " was accepted";
  EXPECT_EQ(mesh.status().code(), absl::StatusCode::kInvalidArgument) << mesh.status();
  const std::string message(mesh.status().message());
  if (c.line > 0) {
    EXPECT_THAT(message, HasSubstr(c.file + ".bdf:" + std::to_string(c.line) + ": "));
  }
  for (const std::string& needle : c.needles) EXPECT_THAT(message, HasSubstr(needle));
}

INSTANTIATE_TEST_SUITE_P(Corpus, BadInputTest, ::testing::ValuesIn(BadCases()),
                         [](const ::testing::TestParamInfo<BadCase>& param_info) {
                           return param_info.param.file;
                         });

TEST(BadInputCorpusTest, EveryCorpusFileHasAnExpectation) {
  std::set<std::string> expected;
  for (const BadCase& c : BadCases()) expected.insert(c.file + ".bdf");
  std::set<std::string> present;
  for (const auto& entry :
       std::filesystem::directory_iterator(testing::IoFormatsDir() / "bad_input")) {
    present.insert(entry.path().filename().string());
  }
  EXPECT_EQ(present, expected);
}

// A deck cut at 100 evenly spaced byte positions: every prefix is read without crashing; each
// gives a mesh no larger than the full one or an InvalidArgumentError naming the source.
class TruncationTest : public ::testing::TestWithParam<std::string> {};

TEST_P(TruncationTest, EveryPrefixIsAStatusNeverACrash) {
  const std::string content =
      testing::ReadFileContent(testing::IoFormatsDir() / "decks" / GetParam());
  absl::StatusOr<ShellMesh> full = ReadNastran(content, "full");
  ASSERT_TRUE(full.ok()) << full.status();
  int errors = 0;
  int accepted = 0;
  for (int k = 0; k < 100; ++k) {
    const size_t cut = content.size() * static_cast<size_t>(k) / 100;
    absl::StatusOr<ShellMesh> mesh = ReadNastran(content.substr(0, cut), "cut");
    if (mesh.ok()) {
      ++accepted;
      EXPECT_LE(mesh->NumElements(), full->NumElements()) << "cut at " << cut;
      EXPECT_LE(mesh->NumNodes(), full->NumNodes()) << "cut at " << cut;
    } else {
      ++errors;
      EXPECT_EQ(mesh.status().code(), absl::StatusCode::kInvalidArgument) << mesh.status();
      EXPECT_THAT(mesh.status().message(), HasSubstr("cut")) << "cut at " << cut;
    }
  }
  // Elements come after their GRIDs in these decks: the prefixes before the first element
  // are "empty deck" errors; cutting within the last card leaves a shorter valid deck.
  EXPECT_GT(errors, 50);
  EXPECT_GT(accepted, 0);
}

INSTANTIATE_TEST_SUITE_P(Decks, TruncationTest,
                         ::testing::Values("same_mesh_small.bdf", "same_mesh_large.bdf",
                                           "same_mesh_free.bdf"));

}  // namespace
}  // namespace shellsmooth
