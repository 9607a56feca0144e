// `shellsmooth smooth --server` on analysis decks (the real binaries, the server on 127.0.0.1):
// a Nastran, an LS-DYNA and an Abaqus deck built from a bundled case (tests/io_decks fixtures:
// SPC1, RBE2, CBUSH, CONM2, loads and their keyword counterparts) come back byte-identical to
// the in-process run's output, connection nodes unmoved and the report's fixed_nodes the same;
// --move-connected-nodes gives the same output in both modes; an upload with an include is bad
// input (exit 3) naming the include.
#include <gtest/gtest.h>
#include <google/protobuf/util/message_differencer.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>

#include "absl/strings/str_cat.h"
#include "core/deck/connection_nodes.h"
#include "core/deck/deck_reader.h"
#include "proto/convert/json.h"
#include "shellsmooth/v1/smoothing.pb.h"
#include "tests/batch/batch_e2e_support.h"
#include "tests/client/cli_runner.h"
#include "tests/io_decks/other_fixtures.h"

namespace shellsmooth {
namespace {

using testing::BuiltDeck;
using testing::CliResult;
using testing::RunCli;

constexpr char kCase[] = "plate_hole_annuli";
constexpr int kExitBadInput = 3;

std::string Q(const std::filesystem::path& p) { return absl::StrCat("'", p.string(), "'"); }

v1::SmoothingReport ReadReport(const std::filesystem::path& path) {
  v1::SmoothingReport report;
  const std::string json = testing::ReadFileContent(path);
  const absl::Status s = FromJson(json, &report);
  EXPECT_TRUE(s.ok()) << s << "\n" << json.substr(0, 400);
  return report;
}

std::map<std::string, int64_t> Reasons(const v1::SmoothingReport& report) {
  std::map<std::string, int64_t> out;
  for (const v1::FixedNodeReason& r : report.fixed_nodes().by_reason()) out[r.reason()] = r.count();
  return out;
}

bool Same(const Vec3& a, const Vec3& b) {
  return a.x() == b.x() && a.y() == b.y() && a.z() == b.z();
}

class CliDeckServer : public ::testing::Test {
 protected:
  void SetUp() override {
    scratch_ = testing::TempDir("cli_deck_server");
    std::filesystem::create_directories(scratch_ / "in");
    std::filesystem::create_directories(scratch_ / "local");
    std::filesystem::create_directories(scratch_ / "remote");
  }
  void TearDown() override { std::filesystem::remove_all(scratch_); }

  CliResult Smooth(const std::filesystem::path& input, const std::filesystem::path& output,
                   const std::filesystem::path& report, const std::string& extra) {
    return RunCli("smooth -q --stage both --geometry " +
                      Q(testing::CaseGeometry(testing::CaseDir(kCase))) + " --mesh " + Q(input) +
                      " -o " + Q(output) + " --report " + Q(report) + " " + extra,
                  scratch_);
  }

  // In-process and --server runs of `built` with `flags`: the outputs byte for byte, the
  // connection nodes (unless `moves`), the reports' fixed nodes and quality.
  void CheckBothModes(const BuiltDeck& built, const std::string& flags, bool moves) {
    const std::filesystem::path input = testing::WriteBuiltDeck(built, scratch_ / "in");
    const std::filesystem::path local = scratch_ / "local" / built.main_name;
    const std::filesystem::path remote = scratch_ / "remote" / built.main_name;
    const CliResult a = Smooth(input, local, scratch_ / "local.json", flags);
    ASSERT_EQ(a.exit_code, 0) << a.err;
    const CliResult b =
        Smooth(input, remote, scratch_ / "remote.json", flags + " --server " + server_.address());
    ASSERT_EQ(b.exit_code, 0) << b.err << server_.stderr_text();
    const std::string local_bytes = testing::ReadFileContent(local);
    const std::string remote_bytes = testing::ReadFileContent(remote);
    const std::string input_bytes = testing::ReadFileContent(input);
    EXPECT_NE(local_bytes, input_bytes) << "nodes move";
    EXPECT_TRUE(local_bytes == remote_bytes)
        << built.main_name << ": --server output differs from the in-process output ("
        << local_bytes.size() << " vs " << remote_bytes.size() << " bytes)";

    auto before = deck::ReadDeckFile(input);
    auto after = deck::ReadDeckFile(remote);
    ASSERT_TRUE(before.ok()) << before.status();
    ASSERT_TRUE(after.ok()) << after.status();
    ASSERT_EQ(before->nodes.size(), after->nodes.size());
    int moved_connected = 0, moved = 0;
    for (const deck::ConnectionNode& c : deck::ConnectionNodes(*before)) {
      moved_connected += !Same(before->nodes[c.node].xyz, after->nodes[c.node].xyz);
    }
    for (size_t n = 0; n < before->nodes.size(); ++n) {
      moved += !Same(before->nodes[n].xyz, after->nodes[n].xyz);
    }
    EXPECT_GT(moved, 100);
    if (moves) {
      EXPECT_GT(moved_connected, 0) << "--move-connected-nodes lets them move";
    } else {
      EXPECT_EQ(moved_connected, 0) << "connection nodes stay";
    }

    const v1::SmoothingReport ra = ReadReport(scratch_ / "local.json");
    const v1::SmoothingReport rb = ReadReport(scratch_ / "remote.json");
    EXPECT_EQ(ra.fixed_nodes().total(), rb.fixed_nodes().total());
    EXPECT_EQ(Reasons(ra), Reasons(rb));
    if (!moves) {
      EXPECT_GT(rb.fixed_nodes().total(), 0);
    }
    EXPECT_TRUE(google::protobuf::util::MessageDifferencer::Equals(ra.before(), rb.before()));
    EXPECT_TRUE(google::protobuf::util::MessageDifferencer::Equals(ra.after(), rb.after()));
    std::printf("%s %s%s: %d nodes moved, %lld fixed (%zu reasons), %zu bytes, identical: %s\n",
                kCase, built.main_name.c_str(), flags.c_str(), moved,
                static_cast<long long>(rb.fixed_nodes().total()), Reasons(rb).size(),
                remote_bytes.size(), local_bytes == remote_bytes ? "yes" : "no");
  }

  std::filesystem::path scratch_;
  testing::ServerProcess server_;
};

TEST_F(CliDeckServer, DecksComeBackAsInProcess) {
  SHELLSMOOTH_REQUIRE_CASE(dir, kCase);
  ASSERT_EQ(server_.Start(scratch_), "");
  const ShellMesh mesh = testing::LoadCaseMesh(kCase);
  testing::NastranDeckOptions nastran;
  nastran.include = false;
  testing::OtherDeckOptions other;
  other.include = false;
  CheckBothModes(testing::BuildNastranDeck(mesh, nastran), "", false);
  CheckBothModes(testing::BuildLsDynaDeck(mesh, other), "", false);
  CheckBothModes(testing::BuildAbaqusDeck(mesh, other), "", false);
}

TEST_F(CliDeckServer, MoveConnectedNodesAsInProcess) {
  SHELLSMOOTH_REQUIRE_CASE(dir, kCase);
  ASSERT_EQ(server_.Start(scratch_), "");
  testing::NastranDeckOptions nastran;
  nastran.include = false;
  CheckBothModes(testing::BuildNastranDeck(testing::LoadCaseMesh(kCase), nastran),
                 "--move-connected-nodes", true);
}

// A gzip deck, --fix-nodes and --select pid= with --server: the same deck as in-process.
TEST_F(CliDeckServer, GzipFixNodesAndSelectAsInProcess) {
  SHELLSMOOTH_REQUIRE_CASE(dir, kCase);
  ASSERT_EQ(server_.Start(scratch_), "");
  const ShellMesh mesh = testing::LoadCaseMesh(kCase);
  testing::NastranDeckOptions nastran;
  nastran.include = false;
  const BuiltDeck built = testing::BuildNastranDeck(mesh, nastran);
  const std::filesystem::path plain = testing::WriteBuiltDeck(built, scratch_ / "in");
  ASSERT_EQ(std::system(("gzip -k " + Q(plain)).c_str()), 0);
  std::string ids;
  for (int32_t v = 3; v < mesh.NumNodes(); v += 11) ids += std::to_string(mesh.node_tags[v]) + "\n";
  std::ofstream(scratch_ / "ids.txt") << ids;
  std::map<int, int> per_pid;
  for (int face : mesh.element_face) ++per_pid[face];
  const std::string pid = std::to_string(per_pid.begin()->first);
  const std::string flag_sets[] = {"", "--fix-nodes " + Q(scratch_ / "ids.txt"),
                                   "--select pid=" + pid};
  for (const std::string& flags : flag_sets) {
    const std::filesystem::path gz = plain.string() + ".gz";
    const CliResult a = Smooth(gz, scratch_ / "local" / "out.bdf", scratch_ / "a.json", flags);
    ASSERT_EQ(a.exit_code, 0) << flags << ": " << a.err;
    const CliResult b = Smooth(gz, scratch_ / "remote" / "out.bdf", scratch_ / "b.json",
                               flags + " --server " + server_.address());
    ASSERT_EQ(b.exit_code, 0) << flags << ": " << b.err << server_.stderr_text();
    const std::string local = testing::ReadFileContent(scratch_ / "local" / "out.bdf");
    EXPECT_NE(local, testing::ReadFileContent(plain)) << flags;
    EXPECT_TRUE(local == testing::ReadFileContent(scratch_ / "remote" / "out.bdf"))
        << "'" << flags << "': --server output differs from the in-process output";
    const v1::SmoothingReport ra = ReadReport(scratch_ / "a.json");
    const v1::SmoothingReport rb = ReadReport(scratch_ / "b.json");
    EXPECT_EQ(ra.fixed_nodes().total(), rb.fixed_nodes().total()) << flags;
  }
}

TEST_F(CliDeckServer, AnIncludeIsBadInputNamingIt) {
  SHELLSMOOTH_REQUIRE_CASE(dir, kCase);
  ASSERT_EQ(server_.Start(scratch_), "");
  const BuiltDeck built = testing::BuildNastranDeck(testing::LoadCaseMesh(kCase));
  const std::filesystem::path input = testing::WriteBuiltDeck(built, scratch_ / "in");
  const std::filesystem::path out = scratch_ / "remote" / built.main_name;
  const CliResult r =
      Smooth(input, out, scratch_ / "r.json", "--server " + server_.address());
  EXPECT_EQ(r.exit_code, kExitBadInput) << r.err;
  EXPECT_NE(r.err.find("INCLUDE 'case.inc'"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(input.string() + ":"), std::string::npos)
      << "names the local file and line: " << r.err;
  EXPECT_NE(r.err.find("inline"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(out));
}

}  // namespace
}  // namespace shellsmooth
