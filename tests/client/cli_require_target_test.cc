// `shellsmooth smooth --require-target`: exit 4 when elements still fail the local target after
// smoothing, 0 when none does — the same in-process and with --server (the real binaries, the
// server on 127.0.0.1).
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <string>

#include "tests/batch/batch_e2e_support.h"
#include "tests/client/cli_runner.h"
#include "tests/common/test_data.h"

namespace shellsmooth::testing {
namespace {
namespace fs = std::filesystem;

constexpr int kExitGuarantee = 4;

class CliRequireTarget : public ::testing::Test {
 protected:
  void SetUp() override {
    scratch_ =
        fs::temp_directory_path() / ("shellsmooth_cli_require_" + std::to_string(::getpid()));
    fs::remove_all(scratch_);
    fs::create_directories(scratch_);
  }
  void TearDown() override { fs::remove_all(scratch_); }

  // `smooth --stage local --require-target --target TARGET` on the bundled sample, plus `extra`.
  CliResult Smooth(const std::string& target, const std::string& extra) {
    const fs::path dir = BundledSampleDir();
    return RunCli("smooth -q --stage local --local-iterations 1 --require-target --geometry '" +
                      CaseGeometry(dir).string() + "' --mesh '" + CaseMesh(dir).string() +
                      "' -o '" + (scratch_ / "out.msh").string() + "' --target '" + target + "' " +
                      extra,
                  scratch_);
  }

  fs::path scratch_;
};

// No element can have an edge longer than 1e9: every element still fails.
constexpr char kUnreachable[] = "min_edge_length>1e9";
// Every element of the sample meets it before smoothing already.
constexpr char kMet[] = "min_edge_length>0";

TEST_F(CliRequireTarget, InProcessExitCodeSaysWhetherTheTargetWasMet) {
  const CliResult failed = Smooth(kUnreachable, "");
  EXPECT_EQ(failed.exit_code, kExitGuarantee) << failed.err;
  EXPECT_NE(failed.err.find("elements still fail the target"), std::string::npos) << failed.err;
  EXPECT_TRUE(fs::exists(scratch_ / "out.msh"));  // the mesh is written all the same
  const CliResult met = Smooth(kMet, "");
  EXPECT_EQ(met.exit_code, 0) << met.err;
}

TEST_F(CliRequireTarget, ServerModeExitCodeSaysWhetherTheTargetWasMet) {
  ServerProcess server;
  ASSERT_EQ(server.Start(scratch_), "");
  const CliResult failed = Smooth(kUnreachable, "--server " + server.address());
  EXPECT_EQ(failed.exit_code, kExitGuarantee) << failed.err << server.stderr_text();
  EXPECT_NE(failed.err.find("elements still fail the target"), std::string::npos) << failed.err;
  const CliResult met = Smooth(kMet, "--server " + server.address());
  EXPECT_EQ(met.exit_code, 0) << met.err << server.stderr_text();
}

}  // namespace
}  // namespace shellsmooth::testing
