// The bad-input corpus through the real CLI: every malformed file gives exit code 3
// and ONE line on stderr naming the file and the line / entity / node / element at fault; never
// a crash, never a partial output file.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "absl/strings/str_replace.h"
#include "tests/client/cli_runner.h"

namespace shellsmooth::testing {
namespace {

// A valid 2-quad mesh on surface 1 (the unit strip [0,2]x[0,1]) bounded by curves 1..4; curves
// 1 and 3 carry one interior node each. Built from parts so variants stay consistent.
constexpr const char* kHeader = R"($MeshFormat
4.1 0 8
$EndMeshFormat
$Entities
4 4 1 0
1 0 0 0 0
2 2 0 0 0
3 2 1 0 0
4 0 1 0 0
1 0 0 0 2 0 0 0 2 1 -2
2 2 0 0 2 1 0 0 2 2 -3
3 0 1 0 2 1 0 0 2 3 -4
4 0 0 0 0 1 0 0 2 4 -1
1 0 0 0 2 1 0 0 4 1 2 3 4
$EndEntities
)";
constexpr const char* kNodes = R"($Nodes
6 6 1 6
0 1 0 1
1
0 0 0
0 2 0 1
2
2 0 0
0 3 0 1
3
2 1 0
0 4 0 1
4
0 1 0
1 1 0 1
5
1 0 0
1 3 0 1
6
1 1 0
$EndNodes
)";
constexpr const char* kPointAndLineBlocks = R"(0 1 15 1
10 1
0 2 15 1
11 2
0 3 15 1
12 3
0 4 15 1
13 4
1 1 1 2
20 1 5
21 5 2
1 2 1 1
22 2 3
1 3 1 2
23 3 6
24 6 4
1 4 1 1
25 4 1
)";
constexpr const char* kQuadBlock = "2 1 3 2\n1 1 5 6 4\n2 5 2 3 6\n";

// `$Elements` with the 8 point/line blocks plus `shell_blocks` (holding `shells` elements in
// `shell_block_count` blocks).
std::string Elements(const std::string& shell_blocks, int shell_block_count, int shells) {
  return "$Elements\n" + std::to_string(8 + shell_block_count) + " " +
         std::to_string(10 + shells) + " 1 25\n" + kPointAndLineBlocks + shell_blocks +
         "$EndElements\n";
}

std::string ValidMsh() { return std::string(kHeader) + kNodes + Elements(kQuadBlock, 1, 2); }

class CliBadInput : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("shellsmooth_cli_bad_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  std::filesystem::path Write(const std::string& name, const std::string& content) {
    const auto p = dir_ / name;
    std::ofstream(p, std::ios::binary) << content;
    return p;
  }

  // Runs `quality` and `convert` on the file; both must fail with exit 3 and a one-line message
  // containing every `expected` substring, and convert must leave no output behind.
  void ExpectBadInput(const std::string& name, const std::string& content,
                      std::initializer_list<std::string> expected) {
    const auto input = Write(name, content);
    const CliResult q = RunCli("quality '" + input.string() + "'", dir_);
    EXPECT_EQ(q.exit_code, 3) << name << ": " << q.err;
    EXPECT_EQ(std::count(q.err.begin(), q.err.end(), '\n'), 1) << "not one line: " << q.err;
    EXPECT_NE(q.err.find(input.filename().string()), std::string::npos)
        << "message does not name the file: " << q.err;
    for (const std::string& s : expected) {
      EXPECT_NE(q.err.find(s), std::string::npos) << "'" << s << "' missing in: " << q.err;
    }
    const auto output = dir_ / "out.vtu";
    const CliResult c =
        RunCli("convert '" + input.string() + "' '" + output.string() + "'", dir_);
    EXPECT_EQ(c.exit_code, 3) << c.err;
    EXPECT_FALSE(std::filesystem::exists(output)) << "partial output left behind";
    for (const auto& entry : std::filesystem::directory_iterator(dir_)) {
      EXPECT_EQ(entry.path().filename().string().find("out."), std::string::npos)
          << "temporary output left behind: " << entry.path();
    }
  }

  std::filesystem::path dir_;
};

TEST_F(CliBadInput, ValidFileIsAccepted) {
  const auto input = Write("valid.msh", ValidMsh());
  const CliResult q = RunCli("quality '" + input.string() + "' --json", dir_);
  ASSERT_EQ(q.exit_code, 0) << q.err;
  EXPECT_NE(q.out.find("\"elements\":2"), std::string::npos) << q.out;
}

TEST_F(CliBadInput, TruncatedFile) {
  const std::string full = ValidMsh();
  ExpectBadInput("truncated.msh", full.substr(0, full.find("$EndNodes") - 10), {});
}

TEST_F(CliBadInput, WrongVersion) {
  ExpectBadInput("v2.msh", absl::StrReplaceAll(ValidMsh(), {{"4.1 0 8", "2.2 0 8"}}),
                 {":2", "2.2"});
}

TEST_F(CliBadInput, NonNumericField) {
  ExpectBadInput("nonnumeric.msh", absl::StrReplaceAll(ValidMsh(), {{"2 1 0\n", "2 x 0\n"}}),
                 {":"});
}

TEST_F(CliBadInput, NanCoordinate) {
  ExpectBadInput("nan.msh", absl::StrReplaceAll(ValidMsh(), {{"1 1 0\n$EndNodes", "1 nan 0\n$EndNodes"}}),
                 {":"});
}

TEST_F(CliBadInput, InfCoordinate) {
  ExpectBadInput("inf.msh", absl::StrReplaceAll(ValidMsh(), {{"1 1 0\n$EndNodes", "1 inf 0\n$EndNodes"}}),
                 {":"});
}

TEST_F(CliBadInput, UndefinedNodeTag) {
  ExpectBadInput("undefined_node.msh",
                 absl::StrReplaceAll(ValidMsh(), {{"2 5 2 3 6", "2 5 2 3 66"}}), {"66"});
}

TEST_F(CliBadInput, UnsupportedElementType) {
  const std::string tri6 = "2 1 9 2\n1 1 5 6 4 2 3\n2 5 2 3 6 1 4\n";
  ExpectBadInput("tri6.msh", std::string(kHeader) + kNodes + Elements(tri6, 1, 2),
                 {"type 9"});
}

TEST_F(CliBadInput, EntityTagThatDoesNotExist) {
  ExpectBadInput("no_entity.msh", absl::StrReplaceAll(ValidMsh(), {{"2 1 3 2", "2 7 3 2"}}),
                 {"7"});
}

TEST_F(CliBadInput, AbsurdDeclaredCount) {
  ExpectBadInput("absurd.msh",
                 absl::StrReplaceAll(ValidMsh(), {{"6 6 1 6\n", "6 900000000000 1 900000000000\n"}}),
                 {":"});
}

TEST_F(CliBadInput, EmptyMesh) {
  ExpectBadInput("empty.msh", std::string(kHeader) + kNodes + Elements("", 0, 0), {"no"});
}

TEST_F(CliBadInput, DuplicateNodeTag) {
  ExpectBadInput("duplicate.msh",
                 absl::StrReplaceAll(ValidMsh(), {{"1 3 0 1\n6\n", "1 3 0 1\n5\n"}}), {"5"});
}

TEST_F(CliBadInput, NastranMissingContinuation) {
  const std::string deck =
      "BEGIN BULK\n"
      "GRID*                  1               0             0.0             0.0*\n"
      "CQUAD4         1       1       1       2       3       4\n"
      "ENDDATA\n";
  ExpectBadInput("missing_continuation.bdf", deck, {":2", "continuation"});
}

TEST_F(CliBadInput, NastranUndefinedGrid) {
  const std::string deck =
      "BEGIN BULK\n"
      "GRID,1,,0.,0.,0.\nGRID,2,,1.,0.,0.\nGRID,3,,1.,1.,0.\n"
      "CTRIA3,10,1,1,2,99\n"
      "ENDDATA\n";
  ExpectBadInput("undefined_grid.bdf", deck, {"10", "99"});
}

TEST_F(CliBadInput, UnknownExtension) {
  const auto input = Write("mesh.xyz", "nothing");
  const CliResult q = RunCli("quality '" + input.string() + "'", dir_);
  EXPECT_EQ(q.exit_code, 3);
  EXPECT_NE(q.err.find(".xyz"), std::string::npos) << q.err;
}

TEST_F(CliBadInput, MissingFile) {
  const CliResult q = RunCli("quality '" + (dir_ / "absent.msh").string() + "'", dir_);
  EXPECT_EQ(q.exit_code, 3) << q.err;
  EXPECT_NE(q.err.find("absent.msh"), std::string::npos) << q.err;
}

TEST_F(CliBadInput, BadUsageIsExitTwo) {
  EXPECT_EQ(RunCli("quality", dir_).exit_code, 2);
  EXPECT_EQ(RunCli("no-such-command", dir_).exit_code, 2);
  const auto input = Write("valid.msh", ValidMsh());
  EXPECT_EQ(RunCli("quality '" + input.string() + "' --threshold nonsense=1", dir_).exit_code,
            2);
}

}  // namespace
}  // namespace shellsmooth::testing
