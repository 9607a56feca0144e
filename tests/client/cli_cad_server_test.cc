// `shellsmooth smooth --server --geometry model.step` (core/cad on the server): the linkrods STEP
// model (tests/data/sources) meshed by gmsh into a Nastran deck (tests/cad/mesh_cad.py), smoothed
// with --facet-deflection in-process and through the real server on 127.0.0.1: the outputs are
// byte-identical and the reports' quality the same; a file that is no STEP model is bad input
// (exit 3) naming the local file, and nothing is written.
#include <gtest/gtest.h>
#include <google/protobuf/util/message_differencer.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "absl/strings/str_cat.h"
#include "core/common/input_file.h"
#include "proto/convert/json.h"
#include "shellsmooth/v1/smoothing.pb.h"
#include "tests/batch/batch_e2e_support.h"
#include "tests/client/cli_runner.h"
#include "tests/io_decks/nastran_fixture.h"

namespace shellsmooth {
namespace {

constexpr int kExitBadInput = 3;

std::string Q(const std::filesystem::path& p) { return absl::StrCat("'", p.string(), "'"); }

v1::SmoothingReport ReadReport(const std::filesystem::path& path) {
  v1::SmoothingReport report;
  const std::string json = testing::ReadFileContent(path);
  const absl::Status s = FromJson(json, &report);
  EXPECT_TRUE(s.ok()) << s << "\n" << json.substr(0, 400);
  return report;
}

TEST(CliCadServer, StepGeometryOverTheServerGivesTheInProcessOutput) {
  const std::filesystem::path dir = testing::TempDir("cli_cad_server");
  absl::StatusOr<std::string> step = ReadInputFile(
      std::filesystem::path(SHELLSMOOTH_SOURCE_DIR) / "tests/data/sources/linkrods.step.gz",
      "STEP");
  ASSERT_TRUE(step.ok()) << step.status();
  std::ofstream(dir / "linkrods.step", std::ios::binary) << *step;
  const std::string mesh_command = "/usr/bin/python3 " + std::string(SHELLSMOOTH_SOURCE_DIR) +
                                   "/tests/cad/mesh_cad.py " + Q(dir / "linkrods.step") + " " +
                                   Q(dir / "linkrods.bdf") + " 0.1 2>&1";
  FILE* pipe = popen(mesh_command.c_str(), "r");
  ASSERT_NE(pipe, nullptr);
  std::string meshed;
  char buffer[4096];
  size_t n;
  while ((n = fread(buffer, 1, sizeof(buffer), pipe)) > 0) meshed.append(buffer, n);
  ASSERT_EQ(pclose(pipe), 0) << meshed;
  if (meshed.rfind("SKIP", 0) == 0) GTEST_SKIP() << meshed;

  testing::ServerProcess server;
  ASSERT_EQ(server.Start(dir), "");
  std::filesystem::create_directories(dir / "local");
  std::filesystem::create_directories(dir / "remote");
  // Not the default deflection (2e-4 x the 5.6 diagonal = 0.0011): the server must use this one.
  const std::string common = "smooth -q --stage both --geometry " + Q(dir / "linkrods.step") +
                             " --facet-deflection 0.0015 --mesh " + Q(dir / "linkrods.bdf");
  const testing::CliResult a = testing::RunCli(
      common + " -o " + Q(dir / "local" / "out.bdf") + " --report " + Q(dir / "a.json"), dir);
  ASSERT_EQ(a.exit_code, 0) << a.err;
  const testing::CliResult b = testing::RunCli(
      common + " -o " + Q(dir / "remote" / "out.bdf") + " --report " + Q(dir / "b.json") +
          " --server " + server.address(),
      dir);
  ASSERT_EQ(b.exit_code, 0) << b.err << server.stderr_text();
  const std::string local = testing::ReadFileContent(dir / "local" / "out.bdf");
  const std::string remote = testing::ReadFileContent(dir / "remote" / "out.bdf");
  EXPECT_NE(local, testing::ReadFileContent(dir / "linkrods.bdf")) << "nodes move";
  EXPECT_TRUE(local == remote) << "--server output differs from the in-process output ("
                               << local.size() << " vs " << remote.size() << " bytes)";
  const v1::SmoothingReport ra = ReadReport(dir / "a.json");
  const v1::SmoothingReport rb = ReadReport(dir / "b.json");
  EXPECT_EQ(rb.after().inverted(), 0);
  EXPECT_TRUE(google::protobuf::util::MessageDifferencer::Equals(ra.before(), rb.before()));
  EXPECT_TRUE(google::protobuf::util::MessageDifferencer::Equals(ra.after(), rb.after()));

  // Another deflection is another tessellation: the output differs.
  const testing::CliResult c = testing::RunCli(
      "smooth -q --stage both --geometry " + Q(dir / "linkrods.step") +
          " --facet-deflection 0.004 --mesh " + Q(dir / "linkrods.bdf") + " -o " +
          Q(dir / "remote" / "coarse.bdf") + " --server " + server.address(),
      dir);
  ASSERT_EQ(c.exit_code, 0) << c.err << server.stderr_text();
  EXPECT_NE(testing::ReadFileContent(dir / "remote" / "coarse.bdf"), remote);
  std::printf("linkrods STEP over --server: %zu bytes, identical to in-process: %s; "
              "server t_init %.2f s, t_total %.2f s\n",
              remote.size(), local == remote ? "yes" : "no", rb.timings().t_init(),
              rb.timings().t_total());

  // A file that is no STEP model: bad input naming the local file; nothing is written.
  std::ofstream(dir / "junk.step") << "not a step file\n";
  const testing::CliResult bad = testing::RunCli(
      "smooth -q --geometry " + Q(dir / "junk.step") + " --mesh " + Q(dir / "linkrods.bdf") +
          " -o " + Q(dir / "never.bdf") + " --server " + server.address(),
      dir);
  EXPECT_EQ(bad.exit_code, kExitBadInput) << bad.err;
  EXPECT_NE(bad.err.find("junk.step"), std::string::npos) << bad.err;
  EXPECT_NE(bad.err.find("STEP"), std::string::npos) << bad.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "never.bdf"));
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace shellsmooth
