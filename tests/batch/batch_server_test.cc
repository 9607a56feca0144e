// End to end: the real `shellsmooth batch --server HOST:PORT` against the real
// `shellsmooth-server` on 127.0.0.1 (free port), over the bundled sample (twice, under two
// names), a malformed mesh and a missing mesh file. Checks the per-case outputs, the summary CSV
// and table, the exit code (10 + failed cases, client/batch_command.h), resume, that the server's
// results equal the in-process batch's, a 2-shard split, and exit 5 once the server is gone.
#include <gtest/gtest.h>

#include <iostream>
#include <map>

#include "core/io/mesh_files.h"
#include "proto/convert/json.h"
#include "shellsmooth/v1/smoothing.pb.h"
#include "tests/batch/batch_e2e_support.h"
#include "tests/common/test_data.h"

namespace shellsmooth::testing {
namespace {
namespace fs = std::filesystem;

// Relative node tolerance between server and in-process results (both run the same SmoothMesh
// with the same options; MSH coordinates are written with round-trip precision).
constexpr double kSameResultTolerance = 1e-9;

fs::path Scratch(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("shellsmooth_batch_server_" + name + "_" +
                                                    std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

std::string Quote(const fs::path& p) { return "'" + p.string() + "'"; }

TEST(BatchServerTest, RealServerMatchesInProcessAndResumes) {
  const fs::path dir = Scratch("fast");
  const fs::path sample = BundledSampleDir();
  fs::create_directories(dir / "broken");
  {
    std::ofstream(dir / "broken" / "mesh.msh")
        << "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$Nodes\ngarbage\n";
    std::ofstream list(dir / "cases.txt");
    list << "# two good cases, a malformed mesh, a missing mesh\n"
         << "sample " << testing::CaseGeometry(sample).string() << " "
         << testing::CaseMesh(sample).string() << "\n"
         << "sample_again " << testing::CaseGeometry(sample).string() << " "
         << testing::CaseMesh(sample).string() << "\n"
         << "broken " << testing::CaseGeometry(sample).string() << " broken/mesh.msh\n"
         << "missing " << testing::CaseGeometry(sample).string() << " no/such/mesh.msh\n";
  }
  const std::vector<std::string> good = {"sample", "sample_again"};
  const fs::path list = dir / "cases.txt";
  const fs::path out = dir / "server_out";

  ServerProcess server;
  const std::string started = server.Start(dir);
  ASSERT_EQ(started, "");
  ASSERT_EQ(server.address().rfind("127.0.0.1:", 0), 0u) << server.address();
  const std::string batch_args = "batch --list " + Quote(list) + " --output-dir " + Quote(out) +
                                 " --server " + server.address() + " --jobs 2";

  // ---- first run ----
  const CommandResult first = RunShellsmooth(batch_args, dir, "first");
  EXPECT_EQ(first.exit_code, 12) << first.out << first.err;  // 10 + 2 failed
  EXPECT_NE(first.out.find("failing before"), std::string::npos) << first.out;
  EXPECT_NE(first.out.find("4 cases: 2 ok, 0 done before, 2 failed"), std::string::npos)
      << first.out;
  EXPECT_NE(first.err.find("[4/4]"), std::string::npos) << first.err;  // batch progress

  const auto rows = ReadSummaryRows(out / "summary.csv");
  ASSERT_EQ(rows.size(), 4u) << testing::ReadFileContent(out / "summary.csv");
  std::map<std::string, std::vector<std::string>> row;
  for (const auto& r : rows) {
    ASSERT_EQ(r.size(), 6u);
    row[r[0]] = r;
  }
  EXPECT_EQ(rows[0][0], "sample");  // list order
  EXPECT_EQ(rows[3][0], "missing");
  // The malformed mesh: the server rejects it; the message names the local file, the line
  // (5: the $Nodes header) and the server.
  const std::string broken_path = (dir / "broken" / "mesh.msh").string();
  EXPECT_EQ(row["broken"][4], "failed");
  EXPECT_NE(row["broken"][5].find(broken_path + ":5: "), std::string::npos) << row["broken"][5];
  EXPECT_NE(row["broken"][5].find("(server " + server.address() + ")"), std::string::npos)
      << row["broken"][5];
  EXPECT_NE(first.out.find(broken_path + ":5: "), std::string::npos) << first.out;  // table
  const std::string broken_error = testing::ReadFileContent(out / "broken" / "error.txt");
  EXPECT_NE(broken_error.find("INVALID_ARGUMENT: " + broken_path + ":5: "), std::string::npos)
      << broken_error;
  EXPECT_FALSE(fs::exists(out / "broken" / "report.json"));
  EXPECT_FALSE(fs::exists(out / "broken" / "smoothed.msh"));
  // The missing mesh: the client cannot read it and names the file.
  EXPECT_EQ(row["missing"][4], "failed");
  EXPECT_NE(row["missing"][5].find("no/such/mesh.msh"), std::string::npos) << row["missing"][5];
  EXPECT_FALSE(fs::exists(out / "missing" / "report.json"));

  auto input = ReadMeshFile(testing::CaseMesh(sample));
  ASSERT_TRUE(input.ok()) << input.status();
  std::map<std::string, fs::file_time_type> report_time;
  for (const std::string& name : good) {
    SCOPED_TRACE(name);
    EXPECT_EQ(row[name][4], "ok") << row[name][5];
    auto smoothed = ReadMeshFile(out / name / "smoothed.msh");
    ASSERT_TRUE(smoothed.ok()) << smoothed.status();
    EXPECT_EQ(smoothed->NumElements(), input->NumElements());
    EXPECT_EQ(smoothed->NumNodes(), input->NumNodes());
    EXPECT_EQ(smoothed->element_nodes, input->element_nodes);
    const auto moved = MaxRelativeNodeDifference(*input, *smoothed);
    ASSERT_TRUE(moved.has_value());
    EXPECT_GT(*moved, 0.0) << "the server returned the input mesh unchanged";
    v1::SmoothingReport report;
    ASSERT_TRUE(FromJson(testing::ReadFileContent(out / name / "report.json"), &report).ok());
    EXPECT_EQ(report.before().elements(), input->NumElements());
    EXPECT_EQ(report.after().elements(), input->NumElements());
    EXPECT_EQ(std::to_string(report.before().metrics().at("taper").failing()), row[name][2]);
    EXPECT_EQ(std::to_string(report.after().metrics().at("taper").failing()), row[name][3]);
    EXPECT_FALSE(fs::exists(out / name / "error.txt"));
    report_time[name] = fs::last_write_time(out / name / "report.json");
  }
  for (const auto& e : fs::recursive_directory_iterator(out)) {
    EXPECT_EQ(e.path().string().find(".tmp."), std::string::npos) << e.path();
  }

  // ---- resume: the finished cases are skipped, the failed ones are retried ----
  const CommandResult second = RunShellsmooth(batch_args, dir, "second");
  EXPECT_EQ(second.exit_code, 12) << second.out << second.err;
  EXPECT_NE(second.out.find("4 cases: 0 ok, 2 done before, 2 failed"), std::string::npos)
      << second.out;
  const auto rows2 = ReadSummaryRows(out / "summary.csv");
  ASSERT_EQ(rows2.size(), 4u);
  for (size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(rows2[i][4], "done") << rows2[i][0];
    EXPECT_EQ(rows2[i][2], rows[i][2]) << "failing before read back from the report";
    EXPECT_EQ(rows2[i][3], rows[i][3]) << "failing after read back from the report";
    EXPECT_EQ(fs::last_write_time(out / rows2[i][0] / "report.json"), report_time[rows2[i][0]]);
  }

  // ---- the same list in-process: the same results ----
  const fs::path local = dir / "local_out";
  const CommandResult in_process = RunShellsmooth(
      "batch --list " + Quote(list) + " --output-dir " + Quote(local) + " --jobs 2", dir, "local");
  EXPECT_EQ(in_process.exit_code, 12) << in_process.out << in_process.err;
  const auto local_rows = ReadSummaryRows(local / "summary.csv");
  ASSERT_EQ(local_rows.size(), 4u);
  EXPECT_NE(local_rows[2][5].find(broken_path + ":5: "), std::string::npos) << local_rows[2][5];
  for (size_t i = 0; i < 4; ++i) {
    EXPECT_EQ(local_rows[i][4], rows[i][4]) << rows[i][0];
    EXPECT_EQ(local_rows[i][2], rows[i][2]) << rows[i][0];
    EXPECT_EQ(local_rows[i][3], rows[i][3]) << rows[i][0];
  }
  for (const std::string& name : good) {
    SCOPED_TRACE(name);
    auto remote_mesh = ReadMeshFile(out / name / "smoothed.msh");
    auto local_mesh = ReadMeshFile(local / name / "smoothed.msh");
    ASSERT_TRUE(remote_mesh.ok() && local_mesh.ok());
    EXPECT_EQ(remote_mesh->element_nodes, local_mesh->element_nodes);
    const auto diff = MaxRelativeNodeDifference(*local_mesh, *remote_mesh);
    ASSERT_TRUE(diff.has_value());
    std::cout << name << ": server vs in-process, max node distance / bbox diagonal = " << *diff
              << "\n";
    EXPECT_LE(*diff, kSameResultTolerance);
  }

  // ---- sharded against the server (as the batch farm's Indexed Job pods run it) ----
  const fs::path sharded = dir / "sharded_out";
  std::map<std::string, int> times_seen;
  for (int shard = 0; shard < 2; ++shard) {
    const CommandResult part = RunShellsmooth(
        "batch --list " + Quote(list) + " --output-dir " + Quote(sharded) + " --server " +
            server.address() + " --shard " + std::to_string(shard) + " --shards 2",
        dir, "shard" + std::to_string(shard));
    EXPECT_EQ(part.exit_code, 11) << part.out << part.err;  // one failed case per shard
    const auto part_rows =
        ReadSummaryRows(sharded / ("summary-shard-" + std::to_string(shard) + "-of-2.csv"));
    EXPECT_EQ(part_rows.size(), 2u);
    for (const auto& r : part_rows) {
      ++times_seen[r[0]];
      EXPECT_NE(r[4], "done") << r[0] << " was already done by the other shard";
      EXPECT_EQ(r[4], row[r[0]][4]) << r[0];
    }
  }
  EXPECT_EQ(times_seen, (std::map<std::string, int>{
                            {"sample", 1}, {"sample_again", 1}, {"broken", 1}, {"missing", 1}}));

  // ---- server gone: exit 5 before any case is touched ----
  EXPECT_EQ(server.Stop(), 0) << server.stderr_text();
  const fs::path dead_out = dir / "dead_out";
  const CommandResult dead = RunShellsmooth("batch --list " + Quote(list) + " --output-dir " +
                                                Quote(dead_out) + " --server " + server.address(),
                                            dir, "dead");
  EXPECT_EQ(dead.exit_code, 5) << dead.out << dead.err;
  EXPECT_NE(dead.err.find(server.address()), std::string::npos) << dead.err;
  EXPECT_FALSE(fs::exists(dead_out / "sample"));
  if (!HasFailure()) fs::remove_all(dir);
}

}  // namespace
}  // namespace shellsmooth::testing
