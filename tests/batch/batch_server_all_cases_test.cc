// End to end over every bundled case (tests/data) plus a malformed mesh: the real
// `shellsmooth batch --server` against the real `shellsmooth-server` on 127.0.0.1, then the same
// list in-process with the real CLI. Every good case succeeds on both, with the input's elements,
// and the server's smoothed nodes equal the in-process ones (relative 1e-9); the malformed case
// fails on both; exit code 11 (10 + 1 failed).
#include <gtest/gtest.h>

#include <iostream>

#include "core/io/mesh_files.h"
#include "proto/convert/json.h"
#include "shellsmooth/v1/smoothing.pb.h"
#include "tests/batch/batch_e2e_support.h"
#include "tests/common/test_data.h"

namespace shellsmooth::testing {
namespace {
namespace fs = std::filesystem;

constexpr double kSameResultTolerance = 1e-9;

TEST(BatchServerAllCasesTest, EveryCaseOverTheServerEqualsInProcess) {
  const std::vector<std::string> names = AllCases();
  ASSERT_FALSE(names.empty()) << "no cases under " << testing::BundledDataDir();
  const fs::path dir = fs::temp_directory_path() /
                       ("shellsmooth_batch_server_all_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir / "broken");
  const fs::path list = dir / "cases.txt";
  {
    std::ofstream(dir / "broken" / "mesh.msh")
        << "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$Entities\n0 0 0\n$EndEntities\n$Nodes\n1 1\n";
    std::ofstream out(list);
    for (const std::string& n : names) {
      const fs::path d = testing::CaseDir(n);
      out << n << " " << testing::CaseGeometry(d).string() << " " << testing::CaseMesh(d).string() << "\n";
    }
    out << "broken " << testing::CaseGeometry(testing::CaseDir(names[0])).string()
        << " broken/mesh.msh\n";
  }

  ServerProcess server;
  ASSERT_EQ(server.Start(dir), "");
  const auto t0 = std::chrono::steady_clock::now();
  const CommandResult remote = RunShellsmooth("batch --list '" + list.string() +
                                                  "' --output-dir '" + (dir / "server").string() +
                                                  "' --server " + server.address() + " --jobs 2",
                                              dir, "server");
  const double remote_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::cout << remote.out << "server batch: " << remote_s << " s\n";
  EXPECT_EQ(remote.exit_code, 11) << remote.out << remote.err;
  EXPECT_EQ(server.Stop(), 0) << server.stderr_text();

  const auto t1 = std::chrono::steady_clock::now();
  const CommandResult local = RunShellsmooth("batch --list '" + list.string() +
                                                 "' --output-dir '" + (dir / "local").string() +
                                                 "' --jobs 2",
                                             dir, "local");
  const double local_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
  std::cout << "in-process batch: " << local_s << " s\n";
  EXPECT_EQ(local.exit_code, 11) << local.out << local.err;

  const auto remote_rows = ReadSummaryRows(dir / "server" / "summary.csv");
  const auto local_rows = ReadSummaryRows(dir / "local" / "summary.csv");
  ASSERT_EQ(remote_rows.size(), names.size() + 1);
  ASSERT_EQ(local_rows.size(), names.size() + 1);
  EXPECT_EQ(remote_rows.back()[0], "broken");
  EXPECT_EQ(remote_rows.back()[4], "failed");
  EXPECT_FALSE(remote_rows.back()[5].empty());
  EXPECT_EQ(local_rows.back()[4], "failed");
  for (size_t i = 0; i < names.size(); ++i) {
    const std::string& name = names[i];
    SCOPED_TRACE(name);
    ASSERT_EQ(remote_rows[i][0], name);
    EXPECT_EQ(remote_rows[i][4], "ok") << remote_rows[i][5];
    EXPECT_EQ(local_rows[i][4], "ok") << local_rows[i][5];
    EXPECT_EQ(remote_rows[i][2], local_rows[i][2]);  // failing before
    EXPECT_EQ(remote_rows[i][3], local_rows[i][3]);  // failing after
    auto input = ReadMeshFile(testing::CaseMesh(testing::CaseDir(name)));
    auto remote_mesh = ReadMeshFile(dir / "server" / name / "smoothed.msh");
    auto local_mesh = ReadMeshFile(dir / "local" / name / "smoothed.msh");
    ASSERT_TRUE(input.ok() && remote_mesh.ok() && local_mesh.ok());
    EXPECT_EQ(remote_mesh->NumElements(), input->NumElements());
    EXPECT_EQ(remote_mesh->element_nodes, input->element_nodes);
    v1::SmoothingReport report;
    ASSERT_TRUE(FromJson(testing::ReadFileContent(dir / "server" / name / "report.json"), &report).ok());
    EXPECT_EQ(report.after().elements(), input->NumElements());
    const auto diff = MaxRelativeNodeDifference(*local_mesh, *remote_mesh);
    ASSERT_TRUE(diff.has_value());
    std::cout << name << ": server vs in-process, max node distance / bbox diagonal = " << *diff
              << "\n";
    EXPECT_LE(*diff, kSameResultTolerance);
  }
  if (!HasFailure()) fs::remove_all(dir);
}

}  // namespace
}  // namespace shellsmooth::testing
