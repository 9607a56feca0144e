// End to end: the real `shellsmooth batch --server HOST:PORT` against the real
// `shellsmooth-server` on 127.0.0.1 (free port), over the bundled sample (twice, under two
// names), a malformed mesh and a missing mesh file. Checks the per-case outputs, the summary CSV
// and table, the exit code (10 + failed cases, client/batch_command.h), resume, that the server's
// results equal the in-process batch's, a 2-shard split, and exit 5 once the server is gone.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>

#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <set>
#include <thread>

#include "core/io/mesh_files.h"
#include "core/io/msh_reader.h"
#include "core/io/msh_writer.h"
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
    ASSERT_EQ(r.size(), 8u);  // ..., message, tries, input_hash
    EXPECT_EQ(r[6], "1") << r[0];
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
    EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << e.path();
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

  // ---- server gone: exit 5 before any case is touched, after the bounded retries ----
  EXPECT_EQ(server.Stop(), 0) << server.stderr_text();
  const fs::path dead_out = dir / "dead_out";
  const CommandResult dead =
      RunShellsmooth("batch --list " + Quote(list) + " --output-dir " + Quote(dead_out) +
                         " --server " + server.address() + " --max-tries 2",
                     dir, "dead");
  EXPECT_EQ(dead.exit_code, 5) << dead.out << dead.err;
  EXPECT_NE(dead.err.find(server.address()), std::string::npos) << dead.err;
  EXPECT_NE(dead.err.find("retrying in"), std::string::npos) << dead.err;
  EXPECT_NE(dead.err.find("gave up after 2 tries"), std::string::npos) << dead.err;
  EXPECT_FALSE(fs::exists(dead_out / "sample"));
  if (!HasFailure()) fs::remove_all(dir);
}

// A case's fix-nodes file over the server (SmoothOptions.fixed_node_tags): the listed nodes come
// back bit-identical and the result equals the in-process batch's.
TEST(BatchServerTest, FixNodesOverTheServerMatchInProcess) {
  const fs::path dir = Scratch("fix");
  const fs::path sample = BundledSampleDir();
  auto input = ReadMeshFile(testing::CaseMesh(sample));
  ASSERT_TRUE(input.ok()) << input.status();
  std::vector<int32_t> held;
  {
    std::ofstream ids(dir / "ids.txt");
    for (int32_t v = 2; v < input->NumNodes(); v += 3) {
      held.push_back(v);
      ids << input->node_tags[v] << "\n";
    }
    std::ofstream(dir / "cases.txt") << "held " << testing::CaseGeometry(sample).string() << " "
                                     << testing::CaseMesh(sample).string()
                                     << " fix-nodes=ids.txt\n";
  }
  ServerProcess server;
  ASSERT_EQ(server.Start(dir), "");
  const std::string list = " --list " + Quote(dir / "cases.txt") + " --output-dir ";
  const CommandResult remote = RunShellsmooth(
      "batch" + list + Quote(dir / "remote") + " --server " + server.address(), dir, "remote");
  ASSERT_EQ(remote.exit_code, 0) << remote.out << remote.err << server.stderr_text();
  const CommandResult local = RunShellsmooth("batch" + list + Quote(dir / "local"), dir, "local");
  ASSERT_EQ(local.exit_code, 0) << local.out << local.err;
  auto remote_mesh = ReadMeshFile(dir / "remote" / "held" / "smoothed.msh");
  auto local_mesh = ReadMeshFile(dir / "local" / "held" / "smoothed.msh");
  ASSERT_TRUE(remote_mesh.ok() && local_mesh.ok());
  for (int32_t v : held) {
    EXPECT_EQ(remote_mesh->xyz[v], input->xyz[v]) << "node " << input->node_tags[v];
    EXPECT_EQ(local_mesh->xyz[v], input->xyz[v]) << "node " << input->node_tags[v];
  }
  const auto diff = MaxRelativeNodeDifference(*local_mesh, *remote_mesh);
  ASSERT_TRUE(diff.has_value());
  EXPECT_LE(*diff, kSameResultTolerance);
  const auto moved = MaxRelativeNodeDifference(*input, *remote_mesh);
  ASSERT_TRUE(moved.has_value());
  EXPECT_GT(*moved, 0.0) << "the other nodes still move";
  v1::SmoothingReport report;
  ASSERT_TRUE(
      FromJson(testing::ReadFileContent(dir / "remote" / "held" / "report.json"), &report).ok());
  EXPECT_EQ(report.fixed_nodes().total(), static_cast<int64_t>(held.size()));
  if (!HasFailure()) fs::remove_all(dir);
}

// A deck case the server cannot take (an include: the upload is one file) fails alone, naming
// the local deck and line and the server; the other case runs. (Deck cases that it can take:
// batch_deck_test.cc.)
TEST(BatchServerTest, DeckWithAnIncludeFailsAloneNamingTheDeck) {
  const fs::path dir = Scratch("deck");
  const fs::path sample = BundledSampleDir();
  std::ofstream(dir / "model.k") << "*KEYWORD\n*INCLUDE\nmore.k\n*END\n";
  std::ofstream(dir / "more.k") << "*NODE\n1,0.,0.,0.\n";
  std::ofstream(dir / "cases.txt") << "sample " << testing::CaseGeometry(sample).string() << " "
                                   << testing::CaseMesh(sample).string() << "\n"
                                   << "deck " << testing::CaseGeometry(sample).string()
                                   << " model.k\n";
  ServerProcess server;
  ASSERT_EQ(server.Start(dir), "");
  const CommandResult remote =
      RunShellsmooth("batch --list " + Quote(dir / "cases.txt") + " --output-dir " +
                         Quote(dir / "out") + " --server " + server.address(),
                     dir, "remote");
  EXPECT_EQ(remote.exit_code, 11) << remote.out << remote.err;
  const auto rows = ReadSummaryRows(dir / "out" / "summary.csv");
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[1][4], "failed");
  EXPECT_NE(rows[1][5].find((dir / "model.k").string() + ":"), std::string::npos) << rows[1][5];
  EXPECT_NE(rows[1][5].find("more.k"), std::string::npos) << rows[1][5];
  EXPECT_NE(rows[1][5].find("(server " + server.address() + ")"), std::string::npos)
      << rows[1][5];
  EXPECT_FALSE(fs::exists(dir / "out" / "deck" / "smoothed.k"));
  EXPECT_TRUE(fs::exists(dir / "out" / "sample" / "smoothed.msh"));
  if (!HasFailure()) fs::remove_all(dir);
}

// A case's fix-set= over the server: the set (a physical group of the MSH file, resolved on the
// file read by the client) travels as node tags; its nodes come back bit-identical and the result
// equals the in-process batch's.
TEST(BatchServerTest, FixSetOverTheServerMatchesInProcess) {
  const fs::path dir = Scratch("fix_set");
  const fs::path sample = BundledSampleDir();
  auto doc = ReadMshFile(testing::CaseMesh(sample));
  ASSERT_TRUE(doc.ok()) << doc.status();
  const int curve = doc->entities.curves.at(0).tag;
  const int surface = doc->entities.surfaces.at(1).tag;
  doc->entities.curves.at(0).physical_tags = {3};
  doc->entities.surfaces.at(1).physical_tags = {4};
  doc->physical_names.push_back({2, 4, "Web"});
  ASSERT_TRUE(WriteMshFile(*doc, dir / "grouped.msh").ok());
  // Nodes of the Web surface's elements, and of curve 3 with its end points.
  std::set<int64_t> held;
  for (const MshElementBlock& b : doc->element_blocks) {
    if (b.entity_dim == 2 && b.entity_tag == surface) {
      held.insert(b.node_tags.begin(), b.node_tags.end());
    }
  }
  std::set<int> ends;
  for (int p : doc->entities.curves.at(0).bounding_points) ends.insert(p < 0 ? -p : p);
  for (const MshNodeBlock& b : doc->node_blocks) {
    if ((b.entity_dim == 1 && b.entity_tag == curve) ||
        (b.entity_dim == 0 && ends.count(b.entity_tag) != 0)) {
      held.insert(b.tags.begin(), b.tags.end());
    }
  }
  std::ofstream(dir / "cases.txt") << "held " << testing::CaseGeometry(sample).string()
                                   << " grouped.msh fix-set=Web,3\n";
  ServerProcess server;
  ASSERT_EQ(server.Start(dir), "");
  const std::string list = " --list " + Quote(dir / "cases.txt") + " --output-dir ";
  const CommandResult remote = RunShellsmooth(
      "batch" + list + Quote(dir / "remote") + " --server " + server.address(), dir, "remote");
  ASSERT_EQ(remote.exit_code, 0) << remote.out << remote.err << server.stderr_text();
  const CommandResult local = RunShellsmooth("batch" + list + Quote(dir / "local"), dir, "local");
  ASSERT_EQ(local.exit_code, 0) << local.out << local.err;
  auto input = ReadMeshFile(dir / "grouped.msh");
  auto remote_mesh = ReadMeshFile(dir / "remote" / "held" / "smoothed.msh");
  auto local_mesh = ReadMeshFile(dir / "local" / "held" / "smoothed.msh");
  ASSERT_TRUE(input.ok() && remote_mesh.ok() && local_mesh.ok());
  for (int32_t v = 0; v < input->NumNodes(); ++v) {
    if (held.count(input->node_tags[v]) == 0) continue;
    EXPECT_EQ(remote_mesh->xyz[v], input->xyz[v]) << "node " << input->node_tags[v];
    EXPECT_EQ(local_mesh->xyz[v], input->xyz[v]) << "node " << input->node_tags[v];
  }
  const auto diff = MaxRelativeNodeDifference(*local_mesh, *remote_mesh);
  ASSERT_TRUE(diff.has_value());
  EXPECT_LE(*diff, kSameResultTolerance);
  const auto moved = MaxRelativeNodeDifference(*input, *remote_mesh);
  ASSERT_TRUE(moved.has_value());
  EXPECT_GT(*moved, 0.0) << "the other nodes still move";
  v1::SmoothingReport report;
  ASSERT_TRUE(
      FromJson(testing::ReadFileContent(dir / "remote" / "held" / "report.json"), &report).ok());
  EXPECT_EQ(report.fixed_nodes().total(), static_cast<int64_t>(held.size()));
  if (!HasFailure()) fs::remove_all(dir);
}

// A free TCP port on 127.0.0.1 (bound, then released for the server to take).
int FreePort() {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  addr.sin_port = 0;
  socklen_t len = sizeof(addr);
  if (fd < 0 || ::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) != 0 ||
      ::getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len) != 0) {
    if (fd >= 0) ::close(fd);
    return -1;
  }
  ::close(fd);
  return ntohs(addr.sin_port);
}

// The batch farm's situation: the server comes up 5 s after `batch` starts and is restarted
// (SIGTERM drain, down for 2 s, up again) while cases run. The retries carry every case
// through, and the outputs equal the in-process batch's.
TEST(BatchServerTest, RetriesThroughALateStartAndARestart) {
  const fs::path dir = Scratch("restart");
  const fs::path strip = testing::CaseDir("s_offset_strip");
  ASSERT_FALSE(strip.empty());
  constexpr int kCases = 10;
  {
    std::ofstream list(dir / "cases.txt");
    for (int i = 0; i < kCases; ++i) {
      list << "case" << i << " " << testing::CaseGeometry(strip).string() << " "
           << testing::CaseMesh(strip).string() << "\n";
    }
  }
  const fs::path list = dir / "cases.txt", out = dir / "remote_out", local = dir / "local_out";
  const int port = FreePort();
  ASSERT_GT(port, 0);
  const std::string address = "127.0.0.1:" + std::to_string(port);

  CommandResult batch;
  const auto begun = std::chrono::steady_clock::now();
  std::thread runner([&] {
    batch = RunShellsmooth("batch --list " + Quote(list) + " --output-dir " + Quote(out) +
                               " --server " + address +
                               " --jobs 2 --max-tries 40 --retry-time 120 --deadline 120",
                           dir, "remote");
  });
  std::this_thread::sleep_for(std::chrono::seconds(5));
  const fs::path first_dir = dir / "first", second_dir = dir / "second";
  fs::create_directories(first_dir);
  fs::create_directories(second_dir);
  auto server = std::make_unique<ServerProcess>();
  server->set_listen(address);
  std::string started = server->Start(first_dir, {"--threads", "1"});
  EXPECT_EQ(started, "");
  // Restart once the first case is done and before the last.
  auto reports = [&] {
    int n = 0;
    for (int i = 0; i < kCases; ++i)
      n += fs::exists(out / ("case" + std::to_string(i)) / "report.json");
    return n;
  };
  const auto wait_end = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (reports() == 0 && std::chrono::steady_clock::now() < wait_end) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  const int done_at_restart = reports();
  EXPECT_EQ(server->Stop(), 0) << server->stderr_text();
  std::this_thread::sleep_for(std::chrono::seconds(2));
  server = std::make_unique<ServerProcess>();
  server->set_listen(address);
  started = server->Start(second_dir, {"--threads", "1"});
  EXPECT_EQ(started, "");
  runner.join();
  const double took =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - begun).count();
  std::cout << "batch took " << took << " s; " << done_at_restart << " of " << kCases
            << " cases done at the restart\n";
  EXPECT_GE(done_at_restart, 1);
  EXPECT_LT(done_at_restart, kCases) << "the batch ended before the restart";
  EXPECT_EQ(batch.exit_code, 0) << batch.out << batch.err;
  // The late start: the health check before the first case was retried.
  EXPECT_NE(batch.err.find("server " + address + ": UNAVAILABLE"), std::string::npos) << batch.err;
  const auto rows = ReadSummaryRows(out / "summary.csv");
  ASSERT_EQ(rows.size(), static_cast<size_t>(kCases));
  int tries = 0;
  for (const auto& r : rows) {
    ASSERT_EQ(r.size(), 8u);
    EXPECT_EQ(r[4], "ok") << r[0] << ": " << r[5];
    tries += std::stoi(r[6]);
    EXPECT_EQ(r[7].size(), 64u) << r[0];
  }
  // The restart: calls refused while it drained or was down were tried again.
  EXPECT_GT(tries, kCases) << testing::ReadFileContent(out / "summary.csv");
  EXPECT_NE(batch.err.find("retrying in"), std::string::npos) << batch.err;

  const CommandResult in_process = RunShellsmooth(
      "batch --list " + Quote(list) + " --output-dir " + Quote(local) + " --jobs 2", dir, "local");
  EXPECT_EQ(in_process.exit_code, 0) << in_process.out << in_process.err;
  const auto local_rows = ReadSummaryRows(local / "summary.csv");
  ASSERT_EQ(local_rows.size(), rows.size());
  for (size_t i = 0; i < rows.size(); ++i) {
    SCOPED_TRACE(rows[i][0]);
    EXPECT_EQ(local_rows[i][2], rows[i][2]);
    EXPECT_EQ(local_rows[i][3], rows[i][3]);
    EXPECT_EQ(local_rows[i][7], rows[i][7]) << "the same inputs and options";
    auto remote_mesh = ReadMeshFile(out / rows[i][0] / "smoothed.msh");
    auto local_mesh = ReadMeshFile(local / rows[i][0] / "smoothed.msh");
    ASSERT_TRUE(remote_mesh.ok() && local_mesh.ok());
    EXPECT_EQ(remote_mesh->element_nodes, local_mesh->element_nodes);
    const auto diff = MaxRelativeNodeDifference(*local_mesh, *remote_mesh);
    ASSERT_TRUE(diff.has_value());
    EXPECT_LE(*diff, kSameResultTolerance);
    EXPECT_EQ(testing::ReadFileContent(out / rows[i][0] / "smoothed.msh"),
              testing::ReadFileContent(local / rows[i][0] / "smoothed.msh"))
        << "byte-identical mesh files";
  }
  if (!HasFailure()) fs::remove_all(dir);
}

}  // namespace
}  // namespace shellsmooth::testing
