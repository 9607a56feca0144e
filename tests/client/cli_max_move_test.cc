// `shellsmooth smooth --max-move F` (and `batch`, which shares the flag) on the bundled sample:
// the limit reaches both stages (the output changes, the report's max_move shows every node
// within F × its local size, a tighter F gives a smaller largest move), the report's options
// record it, no limit means no max_move in the report, and a bad value is a usage error (exit 2)
// naming the flag, before any file is written.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "tests/client/cli_runner.h"
#include "tests/common/test_data.h"
#include "tests/common/test_files.h"

namespace shellsmooth::testing {
namespace {

class CliMaxMove : public ::testing::Test {
 protected:
  void SetUp() override {
    scratch_ = std::filesystem::temp_directory_path() /
               ("shellsmooth_cli_max_move_" + std::to_string(::getpid()));
    std::filesystem::create_directories(scratch_);
  }
  void TearDown() override { std::filesystem::remove_all(scratch_); }

  CliResult Smooth(const std::string& name, const std::string& extra) {
    const auto dir = BundledSampleDir();
    return RunCli("smooth -q --stage both --geometry '" + CaseGeometry(dir).string() +
                      "' --mesh '" + CaseMesh(dir).string() + "' -o '" + Path(name + ".msh") +
                      "' --report '" + Path(name + ".json") + "' " + extra,
                  scratch_);
  }
  std::string Path(const std::string& file) const { return (scratch_ / file).string(); }
  // The report without blanks.
  std::string Report(const std::string& name) const {
    std::string r = ReadFileContent(scratch_ / (name + ".json"));
    std::erase_if(r, [](char c) { return c == ' ' || c == '\n'; });
    return r;
  }
  // The number after "key": inside the report's max_move object; NaN when absent.
  double MaxMoveField(const std::string& name, const std::string& key) const {
    const std::string r = Report(name);
    const size_t at = r.find("\"max_move\":{");
    if (at == std::string::npos) return std::nan("");
    const size_t k = r.find("\"" + key + "\":", at);
    if (k == std::string::npos) return std::nan("");
    size_t v = k + key.size() + 3;
    if (r[v] == '"') ++v;  // int64 fields are strings in proto JSON
    return std::strtod(r.c_str() + v, nullptr);
  }

  std::filesystem::path scratch_;
};

TEST_F(CliMaxMove, LimitReachesBothStagesAndTheReport) {
  ASSERT_EQ(Smooth("free", "").exit_code, 0);
  const CliResult a = Smooth("loose", "--max-move 0.5");
  ASSERT_EQ(a.exit_code, 0) << a.err;
  const CliResult b = Smooth("tight", "--max-move 0.1");
  ASSERT_EQ(b.exit_code, 0) << b.err;
  const std::string free_mesh = ReadFileContent(scratch_ / "free.msh");
  ASSERT_FALSE(free_mesh.empty());
  EXPECT_NE(ReadFileContent(scratch_ / "tight.msh"), free_mesh);
  EXPECT_EQ(Report("free").find("\"max_move\""), std::string::npos);
  EXPECT_NE(Report("tight").find("\"max_move\":0.1"), std::string::npos)
      << Report("tight").substr(0, 800);
  EXPECT_EQ(MaxMoveField("tight", "limit"), 0.1);
  EXPECT_EQ(MaxMoveField("loose", "limit"), 0.5);
  for (const char* name : {"tight", "loose"}) {
    const double worst = MaxMoveField(name, "worst_ratio");
    EXPECT_GT(worst, 0.0) << name;
    EXPECT_LE(worst, 1.0 + 1e-9) << name;
  }
  EXPECT_GT(MaxMoveField("tight", "nodes_at_limit"), 0.0);
  EXPECT_LT(MaxMoveField("tight", "max_distance"), MaxMoveField("loose", "max_distance"));
}

TEST_F(CliMaxMove, BadValueIsAUsageErrorNamingTheFlag) {
  for (const char* value : {"-0.2", "nan", "5000", "abc"}) {
    const CliResult r = Smooth("bad", std::string("--max-move ") + value);
    EXPECT_EQ(r.exit_code, 2) << value << ": " << r.err;
    EXPECT_NE(r.err.find("--max-move"), std::string::npos) << value << ": " << r.err;
    EXPECT_FALSE(std::filesystem::exists(scratch_ / "bad.msh")) << value;
  }
}

// batch shares the smoothing flags: the limit reaches each case's report, a bad value exits 2.
TEST_F(CliMaxMove, BatchTakesTheSameFlag) {
  const auto dir = BundledSampleDir();
  const std::string list = Path("cases.txt");
  std::ofstream(list) << "sample " << CaseGeometry(dir).string() << " " << CaseMesh(dir).string()
                      << "\n";
  const CliResult bad = RunCli(
      "batch --list '" + list + "' --output-dir '" + Path("bad") + "' --max-move -1", scratch_);
  EXPECT_EQ(bad.exit_code, 2) << bad.err;
  EXPECT_NE(bad.err.find("--max-move"), std::string::npos) << bad.err;
  const CliResult ok = RunCli(
      "batch --list '" + list + "' --output-dir '" + Path("out") + "' --stage both --max-move 0.2",
      scratch_);
  ASSERT_EQ(ok.exit_code, 0) << ok.err;
  std::string report = ReadFileContent(scratch_ / "out" / "sample" / "report.json");
  std::erase_if(report, [](char c) { return c == ' ' || c == '\n'; });
  EXPECT_NE(report.find("\"max_move\":{\"limit\":0.2,"), std::string::npos)
      << report.substr(0, 800);
}

}  // namespace
}  // namespace shellsmooth::testing
