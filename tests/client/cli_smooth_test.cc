// `shellsmooth smooth --edge-weights` and the global tuning flags (--convergence, --theta-max,
// --min-edge-ratio, --max-face-valence) on the bundled sample: the choice reaches the core (the
// nodes differ; the default equals `capped`), is recorded in the report's options, and a bad
// value is a usage error naming the flag. After a local stage, the elements still failing the
// target are counted on stderr and listed in the report.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "tests/client/cli_runner.h"
#include "tests/common/test_data.h"
#include "tests/common/test_files.h"

namespace shellsmooth::testing {
namespace {

class CliSmooth : public ::testing::Test {
 protected:
  void SetUp() override {
    scratch_ = std::filesystem::temp_directory_path() /
               ("shellsmooth_cli_smooth_" + std::to_string(::getpid()));
    std::filesystem::create_directories(scratch_);
  }
  void TearDown() override { std::filesystem::remove_all(scratch_); }

  // Smooths the bundled sample with `extra` flags into NAME.msh / NAME.json.
  CliResult Smooth(const std::string& name, const std::string& extra) {
    const auto dir = BundledSampleDir();
    return RunCli("smooth -q --geometry '" + testing::CaseGeometry(dir).string() + "' --mesh '" +
                      testing::CaseMesh(dir).string() + "' -o '" + Path(name + ".msh") +
                      "' --report '" + Path(name + ".json") + "' " + extra,
                  scratch_);
  }
  std::string Path(const std::string& file) const { return (scratch_ / file).string(); }

  std::filesystem::path scratch_;
};

TEST_F(CliSmooth, EdgeWeightsReachTheCoreAndTheReport) {
  for (const char* name : {"default", "capped", "uniform", "paper"}) {
    const std::string flag =
        std::string(name) == "default" ? "" : "--edge-weights " + std::string(name);
    const CliResult r = Smooth(name, flag);
    ASSERT_EQ(r.exit_code, 0) << name << ": " << r.err;
  }
  const std::string capped = testing::ReadFileContent(scratch_ / "capped.msh");
  ASSERT_FALSE(capped.empty());
  EXPECT_EQ(testing::ReadFileContent(scratch_ / "default.msh"), capped);
  EXPECT_NE(testing::ReadFileContent(scratch_ / "uniform.msh"), capped);
  EXPECT_NE(testing::ReadFileContent(scratch_ / "paper.msh"), capped);
  EXPECT_NE(testing::ReadFileContent(scratch_ / "paper.msh"),
            testing::ReadFileContent(scratch_ / "uniform.msh"));
  for (const auto& [name, value] :
       {std::pair{"default", "EDGE_WEIGHTS_CAPPED"}, std::pair{"capped", "EDGE_WEIGHTS_CAPPED"},
        std::pair{"uniform", "EDGE_WEIGHTS_UNIFORM"},
        std::pair{"paper", "EDGE_WEIGHTS_INVERSE_SQUARE"}}) {
    std::string report = testing::ReadFileContent(scratch_ / (std::string(name) + ".json"));
    std::erase_if(report, [](char c) { return c == ' ' || c == '\n'; });
    EXPECT_NE(report.find(std::string("\"edge_weights\":\"") + value + "\""), std::string::npos)
        << name << ": " << report.substr(0, 400);
  }
}

TEST_F(CliSmooth, SizeFieldReachesTheCoreAndTheReport) {
  for (const char* name : {"default", "uniform", "input"}) {
    const std::string flag =
        std::string(name) == "default" ? "" : "--size-field " + std::string(name);
    const CliResult r = Smooth(name, flag);
    ASSERT_EQ(r.exit_code, 0) << name << ": " << r.err;
  }
  const std::string uniform = testing::ReadFileContent(scratch_ / "uniform.msh");
  ASSERT_FALSE(uniform.empty());
  EXPECT_EQ(testing::ReadFileContent(scratch_ / "default.msh"), uniform);
  EXPECT_NE(testing::ReadFileContent(scratch_ / "input.msh"), uniform);
  for (const auto& [name, value] :
       {std::pair{"default", "SIZE_FIELD_UNIFORM"}, std::pair{"uniform", "SIZE_FIELD_UNIFORM"},
        std::pair{"input", "SIZE_FIELD_INPUT"}}) {
    std::string report = testing::ReadFileContent(scratch_ / (std::string(name) + ".json"));
    std::erase_if(report, [](char c) { return c == ' ' || c == '\n'; });
    EXPECT_NE(report.find(std::string("\"size_field\":\"") + value + "\""), std::string::npos)
        << name << ": " << report.substr(0, 400);
  }
  const CliResult bad = Smooth("bad", "--size-field metric");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("--size-field must be input or uniform"), std::string::npos) << bad.err;
}

TEST_F(CliSmooth, UnknownEdgeWeightsIsAUsageError) {
  const CliResult r = Smooth("bad", "--edge-weights cubic");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--edge-weights must be capped, uniform or paper"), std::string::npos)
      << r.err;
  EXPECT_FALSE(std::filesystem::exists(scratch_ / "bad.msh"));
}

// The global-stage tuning flags reach the core (the output changes) and the report's options;
// out-of-range values are usage errors naming the flag.
TEST_F(CliSmooth, GlobalTuningFlagsReachTheCoreAndTheReport) {
  ASSERT_EQ(Smooth("default", "").exit_code, 0);
  const CliResult r = Smooth("tuned",
                             "--convergence 0.01 --theta-max 60 --min-edge-ratio 0.9 "
                             "--max-face-valence 0");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(testing::ReadFileContent(scratch_ / "tuned.msh"),
            testing::ReadFileContent(scratch_ / "default.msh"));
  std::string report = testing::ReadFileContent(scratch_ / "tuned.json");
  std::erase_if(report, [](char c) { return c == ' ' || c == '\n'; });
  for (const char* field : {"\"convergence\":0.01", "\"theta_max_deg\":60",
                            "\"min_edge_ratio\":0.9", "\"max_face_node_valence\":0"}) {
    EXPECT_NE(report.find(field), std::string::npos) << field << ": " << report.substr(0, 600);
  }
  std::string defaults = testing::ReadFileContent(scratch_ / "default.json");
  std::erase_if(defaults, [](char c) { return c == ' ' || c == '\n'; });
  for (const char* field : {"\"min_edge_ratio\":0.1", "\"max_face_node_valence\":12"}) {
    EXPECT_NE(defaults.find(field), std::string::npos) << field << ": " << defaults.substr(0, 600);
  }
}

// --constraints-never-worse reaches the local stage (the output changes where elements fail an
// angle constraint from the start) and the report's options.
TEST_F(CliSmooth, ConstraintsNeverWorseReachesTheCoreAndTheReport) {
  const std::string local =
      "--stage local --target 'taper<0.01' --local-iterations 3 --constraint 'min_angle>85' "
      "--constraint 'max_angle<95'";
  ASSERT_EQ(Smooth("protect_held", local).exit_code, 0);
  const CliResult r = Smooth("never_worse", local + " --constraints-never-worse");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(testing::ReadFileContent(scratch_ / "never_worse.msh"),
            testing::ReadFileContent(scratch_ / "protect_held.msh"));
  std::string report = testing::ReadFileContent(scratch_ / "never_worse.json");
  std::erase_if(report, [](char c) { return c == ' ' || c == '\n'; });
  EXPECT_NE(report.find("\"constraints_never_worse\":true"), std::string::npos)
      << report.substr(0, 600);
}

// After a local stage, the CLI says how many elements still fail the target and the report
// lists them (local_diagnostics); -q silences the line. A target no element can meet leaves
// every element of the sample failing; each of them has a face node, so none is locked.
TEST_F(CliSmooth, ElementsStillFailingAreCountedAndListed) {
  const auto dir = BundledSampleDir();
  const std::string flags = "--geometry '" + testing::CaseGeometry(dir).string() + "' --mesh '" +
                            testing::CaseMesh(dir).string() + "' -o '" + Path("left.msh") +
                            "' --report '" + Path("left.json") +
                            "' --stage local --target 'min_edge_length>1e9' --local-iterations 1";
  const CliResult r = RunCli("smooth " + flags, scratch_);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("121 element(s) still fail the local target (all listed"), std::string::npos)
      << r.err;
  EXPECT_EQ(r.err.find("remesh there"), std::string::npos) << r.err;
  std::string report = testing::ReadFileContent(scratch_ / "left.json");
  std::erase_if(report, [](char c) { return c == ' ' || c == '\n'; });
  const size_t at = report.find("\"local_diagnostics\":{\"failing_elements\":[");
  ASSERT_NE(at, std::string::npos) << report.substr(0, 400);
  const size_t end = report.find(']', at);
  const std::string list = report.substr(at, end - at);
  EXPECT_EQ(std::count(list.begin(), list.end(), ','), 120) << list;
  const CliResult quiet = RunCli("smooth -q " + flags, scratch_);
  ASSERT_EQ(quiet.exit_code, 0) << quiet.err;
  EXPECT_EQ(quiet.err.find("still fail"), std::string::npos) << quiet.err;
}

TEST_F(CliSmooth, GlobalStageThatLeavesMoreTargetFailuresWarnsAndNamesTheRemedy) {
  // sweep_channel with every 7th node (tags 1, 8, …, 1072 of its 1072) held: the global stage's
  // face principle pulls the free nodes away from the pinned ones and more elements fail taper
  // than in the input; stage both repairs them and does not warn, nor does an unheld run.
  const auto dir = CaseDir("sweep_channel");
  {
    std::ofstream fix(scratch_ / "every7.txt");
    for (int tag = 1; tag <= 1072; tag += 7) fix << tag << "\n";
  }
  const std::string inputs = "smooth -q --geometry '" + CaseGeometry(dir).string() +
                             "' --mesh '" + CaseMesh(dir).string() + "' -o '" + Path("w.msh") +
                             "' ";
  const std::string fix = " --fix-nodes '" + Path("every7.txt") + "'";
  const CliResult global = RunCli(inputs + "--stage global" + fix, scratch_);
  ASSERT_EQ(global.exit_code, 0) << global.err;
  EXPECT_NE(global.err.find("warning: the global stage left more elements failing taper than the "
                            "input had (26 -> "),
            std::string::npos)
      << global.err;
  EXPECT_NE(global.err.find("154 node(s) were held fixed; run with --stage both"),
            std::string::npos)
      << global.err;
  for (const std::string& extra : {std::string("--stage both") + fix, std::string("--stage global")}) {
    const CliResult r = RunCli(inputs + extra, scratch_);
    ASSERT_EQ(r.exit_code, 0) << extra << ": " << r.err;
    EXPECT_EQ(r.err.find("warning"), std::string::npos) << extra << ": " << r.err;
  }
}

TEST_F(CliSmooth, OutOfRangeGlobalTuningIsAUsageError) {
  for (const auto& [flags, message] :
       {std::pair{"--convergence 0", "--convergence: convergence must be in (0, 1)"},
        std::pair{"--theta-max 200", "--theta-max: theta_max_deg must be in (0, 180] degrees"},
        std::pair{"--min-edge-ratio 1", "--min-edge-ratio: min_edge_ratio must be in [0, 1)"},
        std::pair{"--min-edge-ratio -0.1", "--min-edge-ratio: min_edge_ratio must be in [0, 1)"},
        std::pair{"--max-face-valence -1",
                  "--max-face-valence: max_face_node_valence must be >= 0"},
        std::pair{"--iterations 1001", "--iterations: iterations must be in [1, 1000]"},
        std::pair{"--local-iterations -2",
                  "--local-iterations: local_iterations must be in [1, 1000]"}}) {
    const CliResult r = Smooth("bad", flags);
    EXPECT_EQ(r.exit_code, 2) << flags;
    EXPECT_NE(r.err.find(message), std::string::npos) << flags << ": " << r.err;
    EXPECT_FALSE(std::filesystem::exists(scratch_ / "bad.msh")) << flags;
  }
}

// `batch` takes the smoothing flags of `smooth` (client/smooth_flags.h): they reach every case's
// report, and a bad value is the same usage error naming the flag, before any case runs.
TEST_F(CliSmooth, BatchTakesTheSmoothingFlags) {
  const auto dir = BundledSampleDir();
  {
    std::ofstream list(scratch_ / "cases.txt");
    list << "sample " << testing::CaseGeometry(dir).string() << " "
         << testing::CaseMesh(dir).string() << "\n";
  }
  const std::string batch =
      "batch --list '" + Path("cases.txt") + "' --output-dir '" + Path("out") + "' ";
  const CliResult r = RunCli(batch + "--iterations 2 --min-edge-ratio 0.3", scratch_);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::string report = testing::ReadFileContent(scratch_ / "out" / "sample" / "report.json");
  std::erase_if(report, [](char c) { return c == ' ' || c == '\n'; });
  for (const char* field : {"\"iterations\":2", "\"min_edge_ratio\":0.3"}) {
    EXPECT_NE(report.find(field), std::string::npos) << field << ": " << report.substr(0, 600);
  }
  const CliResult bad = RunCli(batch + "--theta-max 200", scratch_);
  EXPECT_EQ(bad.exit_code, 2) << bad.err;
  EXPECT_NE(bad.err.find("--theta-max: theta_max_deg must be in (0, 180]"), std::string::npos)
      << bad.err;
}

}  // namespace
}  // namespace shellsmooth::testing

namespace shellsmooth::testing {
namespace {

// `-o NAME.gz` writes the output gzip-compressed (MSH, Nastran, VTU alike), and each inflates
// to exactly what the uncompressed output holds.
TEST_F(CliSmooth, GzOutputsAreCompressedAndEqualThePlainOnes) {
  ASSERT_EQ(Smooth("plain", "").exit_code, 0);
  const auto dir = BundledSampleDir();
  const CliResult packed =
      RunCli("smooth -q --geometry '" + CaseGeometry(dir).string() + "' --mesh '" +
                 CaseMesh(dir).string() + "' -o '" + Path("packed.msh.gz") + "'",
             scratch_);
  ASSERT_EQ(packed.exit_code, 0) << packed.err;
  const std::string raw = ReadFileBytes(scratch_ / "packed.msh.gz");
  ASSERT_GE(raw.size(), 2u);
  EXPECT_EQ(static_cast<unsigned char>(raw[0]), 0x1f);
  EXPECT_EQ(static_cast<unsigned char>(raw[1]), 0x8b);
  const std::string plain = ReadFileContent(scratch_ / "plain.msh");
  EXPECT_EQ(ReadFileContent(scratch_ / "packed.msh.gz"), plain);
  EXPECT_LT(raw.size(), plain.size() / 2);
  // The compressed output reads back as input (quality of the smoothed mesh).
  const CliResult q = RunCli("quality '" + Path("packed.msh.gz") + "' --json", scratch_);
  EXPECT_EQ(q.exit_code, 0) << q.err;
  for (const char* ext : {".bdf", ".vtu"}) {
    const CliResult a = RunCli(
        "convert '" + Path("plain.msh") + "' '" + Path(std::string("c") + ext) + "'", scratch_);
    const CliResult b = RunCli(
        "convert '" + Path("packed.msh.gz") + "' '" + Path(std::string("c") + ext + ".gz") + "'",
        scratch_);
    ASSERT_EQ(a.exit_code, 0) << a.err;
    ASSERT_EQ(b.exit_code, 0) << b.err;
    EXPECT_EQ(ReadFileContent(scratch_ / (std::string("c") + ext + ".gz")),
              ReadFileContent(scratch_ / (std::string("c") + ext)))
        << ext;
  }
  // A Nastran deck read back compressed.
  const CliResult n = RunCli("quality '" + Path("c.bdf.gz") + "' --json", scratch_);
  EXPECT_EQ(n.exit_code, 0) << n.err;
}

}  // namespace
}  // namespace shellsmooth::testing
