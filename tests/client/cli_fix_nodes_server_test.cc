// `shellsmooth smooth --fix-nodes FILE` on a mesh file, in-process and with --server (the real
// binaries, the server on 127.0.0.1): the listed nodes come back bit-identical, both modes write
// the same mesh, and an id that is not a node of the mesh is bad input (exit 3) in both.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "core/io/msh_reader.h"
#include "core/mesh/mesh_builder.h"
#include "tests/batch/batch_e2e_support.h"
#include "tests/client/cli_runner.h"
#include "tests/common/test_data.h"
#include "tests/common/test_files.h"

namespace shellsmooth::testing {
namespace {
namespace fs = std::filesystem;

constexpr int kExitBadInput = 3;

ShellMesh ReadResult(const fs::path& path) {
  auto doc = ReadMsh(ReadFileContent(path), path.string());
  EXPECT_TRUE(doc.ok()) << doc.status();
  auto mesh = BuildShellMesh(*doc, path.string());
  EXPECT_TRUE(mesh.ok()) << mesh.status();
  return mesh.ok() ? *std::move(mesh) : ShellMesh();
}

class CliFixNodesServer : public ::testing::Test {
 protected:
  void SetUp() override {
    scratch_ = fs::temp_directory_path() / ("shellsmooth_cli_fix_" + std::to_string(::getpid()));
    fs::remove_all(scratch_);
    fs::create_directories(scratch_);
  }
  void TearDown() override { fs::remove_all(scratch_); }

  CliResult Smooth(const fs::path& ids, const fs::path& out, const std::string& extra) {
    const fs::path dir = BundledSampleDir();
    return RunCli("smooth -q --geometry '" + CaseGeometry(dir).string() + "' --mesh '" +
                      CaseMesh(dir).string() + "' -o '" + out.string() + "' --fix-nodes '" +
                      ids.string() + "' " + extra,
                  scratch_);
  }

  fs::path scratch_;
};

TEST_F(CliFixNodesServer, ListedNodesStayInBothModesAndTheOutputsAgree) {
  const ShellMesh input = ReadResult(CaseMesh(BundledSampleDir()));
  ASSERT_GT(input.NumNodes(), 20);
  // The nodes free smoothing moves most are the ones worth holding: take every other node.
  const fs::path free_out = scratch_ / "free.msh";
  const fs::path empty = scratch_ / "none.txt";
  std::ofstream(empty) << "# nothing\n";
  ASSERT_EQ(Smooth(empty, free_out, "").exit_code, 0);
  const ShellMesh free_result = ReadResult(free_out);
  std::vector<int32_t> held;
  std::string text = "# held\n";
  for (int32_t v = 0; v < input.NumNodes(); v += 2) {
    if (free_result.xyz[v] == input.xyz[v]) continue;
    held.push_back(v);
    text += std::to_string(input.node_tags[v]) + "\n";
  }
  ASSERT_GT(held.size(), 5u);
  const fs::path ids = scratch_ / "ids.txt";
  std::ofstream(ids) << text;

  ServerProcess server;
  ASSERT_EQ(server.Start(scratch_), "");
  const fs::path local_out = scratch_ / "local.msh", remote_out = scratch_ / "remote.msh";
  const CliResult local = Smooth(ids, local_out, "");
  ASSERT_EQ(local.exit_code, 0) << local.err;
  const CliResult remote = Smooth(ids, remote_out, "--server " + server.address());
  ASSERT_EQ(remote.exit_code, 0) << remote.err << server.stderr_text();
  const ShellMesh a = ReadResult(local_out), b = ReadResult(remote_out);
  ASSERT_EQ(a.NumNodes(), input.NumNodes());
  ASSERT_EQ(b.NumNodes(), input.NumNodes());
  for (int32_t v : held) {
    EXPECT_EQ(a.xyz[v], input.xyz[v]) << "in-process, node " << input.node_tags[v];
    EXPECT_EQ(b.xyz[v], input.xyz[v]) << "--server, node " << input.node_tags[v];
  }
  int moved = 0;
  for (int32_t v = 0; v < input.NumNodes(); ++v) {
    EXPECT_EQ(a.xyz[v], b.xyz[v]) << "node " << input.node_tags[v];
    moved += a.xyz[v] != input.xyz[v];
  }
  EXPECT_GT(moved, 0) << "the other nodes still move";
}

TEST_F(CliFixNodesServer, AnIdNotInTheMeshIsBadInputInBothModes) {
  const fs::path ids = scratch_ / "ids.txt";
  std::ofstream(ids) << "1\n987654321\n";
  const CliResult local = Smooth(ids, scratch_ / "a.msh", "");
  EXPECT_EQ(local.exit_code, kExitBadInput) << local.err;
  EXPECT_NE(local.err.find("987654321"), std::string::npos) << local.err;
  ServerProcess server;
  ASSERT_EQ(server.Start(scratch_), "");
  const CliResult remote = Smooth(ids, scratch_ / "b.msh", "--server " + server.address());
  EXPECT_EQ(remote.exit_code, kExitBadInput) << remote.err;
  EXPECT_NE(remote.err.find("node tag 987654321"), std::string::npos) << remote.err;
  EXPECT_FALSE(fs::exists(scratch_ / "a.msh"));
  EXPECT_FALSE(fs::exists(scratch_ / "b.msh"));
}

}  // namespace
}  // namespace shellsmooth::testing
