// `shellsmooth smooth --edge-weights` on the bundled sample: the choice reaches the core (the
// nodes differ between weightings, the default equals `capped`), is recorded in the report's
// options, and a bad value is a usage error naming the flag.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <string>

#include "tests/client/cli_runner.h"
#include "tests/common/test_data.h"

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
    return RunCli("smooth -q --geometry '" + (dir / "geometry.msh").string() + "' --mesh '" +
                      (dir / "mesh.msh").string() + "' -o '" + Path(name + ".msh") +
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
  const std::string capped = ReadAll(scratch_ / "capped.msh");
  ASSERT_FALSE(capped.empty());
  EXPECT_EQ(ReadAll(scratch_ / "default.msh"), capped);
  EXPECT_NE(ReadAll(scratch_ / "uniform.msh"), capped);
  EXPECT_NE(ReadAll(scratch_ / "paper.msh"), capped);
  EXPECT_NE(ReadAll(scratch_ / "paper.msh"), ReadAll(scratch_ / "uniform.msh"));
  for (const auto& [name, value] :
       {std::pair{"default", "EDGE_WEIGHTS_CAPPED"}, std::pair{"capped", "EDGE_WEIGHTS_CAPPED"},
        std::pair{"uniform", "EDGE_WEIGHTS_UNIFORM"},
        std::pair{"paper", "EDGE_WEIGHTS_INVERSE_SQUARE"}}) {
    std::string report = ReadAll(scratch_ / (std::string(name) + ".json"));
    std::erase_if(report, [](char c) { return c == ' ' || c == '\n'; });
    EXPECT_NE(report.find(std::string("\"edge_weights\":\"") + value + "\""), std::string::npos)
        << name << ": " << report.substr(0, 400);
  }
}

TEST_F(CliSmooth, UnknownEdgeWeightsIsAUsageError) {
  const CliResult r = Smooth("bad", "--edge-weights cubic");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--edge-weights must be capped, uniform or paper"), std::string::npos)
      << r.err;
  EXPECT_FALSE(std::filesystem::exists(scratch_ / "bad.msh"));
}

}  // namespace
}  // namespace shellsmooth::testing
