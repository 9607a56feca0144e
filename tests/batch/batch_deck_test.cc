// `shellsmooth batch` on analysis decks and with select= (the real binaries; the server on
// 127.0.0.1): one list with an MSH case, an MSH case with select=elements=FILE (relative to the
// list), a Nastran and an LS-DYNA deck built from a bundled case (tests/io_decks fixtures: SPC1 on
// a free edge, RBE2 spiders, CBUSH, CONM2, loads and their keyword counterparts), the Nastran deck
// with select=pid=, and two cases whose selection names nothing (they fail alone). In-process and
// with --server: every deck comes back whole as smoothed.<its extension> with only moved node
// lines changed, connection nodes unmoved, fixed nodes counted by card, unselected elements
// unchanged, and the --server outputs byte-identical to the in-process ones; a rerun is all
// "done". A second list runs --move-connected-nodes with fix-set= on the LS-DYNA deck.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "core/deck/connection_nodes.h"
#include "core/deck/deck_reader.h"
#include "core/io/mesh_files.h"
#include "proto/convert/json.h"
#include "shellsmooth/v1/smoothing.pb.h"
#include "tests/batch/batch_e2e_support.h"
#include "tests/client/deck_diff.h"
#include "tests/io_decks/other_fixtures.h"

namespace shellsmooth::testing {
namespace {
namespace fs = std::filesystem;

constexpr char kCase[] = "plate_hole_annuli";

std::string Q(const fs::path& p) { return "'" + p.string() + "'"; }

v1::SmoothingReport ReadReport(const fs::path& path) {
  v1::SmoothingReport report;
  const std::string json = ReadFileContent(path);
  const absl::Status s = FromJson(json, &report);
  EXPECT_TRUE(s.ok()) << path << ": " << s << "\n" << json.substr(0, 400);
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

// The summary rows by case name.
std::map<std::string, std::vector<std::string>> Rows(const fs::path& out) {
  std::map<std::string, std::vector<std::string>> rows;
  for (const auto& r : ReadSummaryRows(out / "summary.csv")) rows[r.at(0)] = r;
  return rows;
}

// The connection reasons the fixture put on the mesh's nodes (what report.json must count).
std::map<std::string, int64_t> ExpectedReasons(const BuiltDeck& built) {
  const std::set<int64_t> shell_ids(built.shell_node_ids.begin(), built.shell_node_ids.end());
  std::map<std::string, int64_t> expected;
  for (const auto& [id, reasons] : built.connection) {
    if (shell_ids.count(id) == 0) continue;
    for (const std::string& reason : reasons) ++expected[reason];
  }
  return expected;
}

class BatchDeckTest : public ::testing::Test {
 protected:
  void SetUp() override {
    scratch_ = fs::temp_directory_path() / ("shellsmooth_batch_deck_" + std::to_string(::getpid()));
    fs::remove_all(scratch_);
    fs::create_directories(scratch_ / "in");
  }
  void TearDown() override {
    if (!HasFailure()) fs::remove_all(scratch_);
  }

  CommandResult Batch(const fs::path& list, const fs::path& out, const std::string& extra,
                      const std::string& tag) {
    return RunShellsmooth("batch --jobs 2 --list " + Q(list) + " --output-dir " + Q(out) + " " +
                              extra,
                          scratch_, tag);
  }

  fs::path scratch_;
};

TEST_F(BatchDeckTest, DecksAndSelectionsInProcessAndOverTheServer) {
  SHELLSMOOTH_REQUIRE_CASE(dir, kCase);
  const fs::path sample = BundledSampleDir();
  const fs::path geometry = CaseGeometry(dir);
  const ShellMesh mesh = LoadCaseMesh(kCase);
  // Decks in one file each (the server takes no includes).
  NastranDeckOptions nastran_options;
  nastran_options.include = false;
  const BuiltDeck nastran = BuildNastranDeck(mesh, nastran_options);
  OtherDeckOptions other_options;
  other_options.include = false;
  const BuiltDeck lsdyna = BuildLsDynaDeck(mesh, other_options);
  const fs::path nastran_path = WriteBuiltDeck(nastran, scratch_ / "in");
  const fs::path lsdyna_path = WriteBuiltDeck(lsdyna, scratch_ / "in");
  const int pid = *std::min_element(mesh.element_face.begin(), mesh.element_face.end());
  // The sample's first half of elements, by id, in a file named relative to the list.
  auto sample_mesh = ReadMeshFile(CaseMesh(sample));
  ASSERT_TRUE(sample_mesh.ok()) << sample_mesh.status();
  std::set<int64_t> chosen;
  {
    std::ofstream ids(scratch_ / "in" / "chosen.txt");
    for (int32_t e = 0; e < sample_mesh->NumElements() / 2; ++e) {
      ids << sample_mesh->element_tags[e] << "\n";
      chosen.insert(sample_mesh->element_tags[e]);
    }
  }
  const fs::path list = scratch_ / "cases.txt";
  {
    std::ofstream out(list);
    out << "msh " << CaseGeometry(sample).string() << " " << CaseMesh(sample).string() << "\n"
        << "msh_sel " << CaseGeometry(sample).string() << " " << CaseMesh(sample).string()
        << " select=elements=in/chosen.txt\n"
        << "nastran " << geometry.string() << " in/deck.bdf\n"
        << "nastran_sel " << geometry.string() << " in/deck.bdf select=pid=" << pid << "\n"
        << "lsdyna " << geometry.string() << " in/deck.k\n"
        << "bad_set " << geometry.string() << " in/deck.bdf select=set=NO_SUCH_SET\n"
        << "bad_pid " << geometry.string() << " in/deck.k select=pid=987654\n";
  }

  ServerProcess server;
  ASSERT_EQ(server.Start(scratch_), "");
  const fs::path local = scratch_ / "local", remote = scratch_ / "remote";
  const CommandResult a = Batch(list, local, "", "local");
  EXPECT_EQ(a.exit_code, 12) << a.out << a.err;  // 10 + the two bad selections
  const CommandResult b = Batch(list, remote, "--server " + server.address(), "remote");
  EXPECT_EQ(b.exit_code, 12) << b.out << b.err << server.stderr_text();

  for (const fs::path& out : {local, remote}) {
    SCOPED_TRACE(out.string());
    auto rows = Rows(out);
    ASSERT_EQ(rows.size(), 7u);
    for (const char* name : {"msh", "msh_sel", "nastran", "nastran_sel", "lsdyna"}) {
      EXPECT_EQ(rows[name].at(4), "ok") << name << ": " << rows[name].at(5);
    }
    // An unknown set or part fails that case only, naming the case's field.
    EXPECT_EQ(rows["bad_set"].at(4), "failed");
    EXPECT_NE(rows["bad_set"].at(5).find("select=set=NO_SUCH_SET"), std::string::npos)
        << rows["bad_set"].at(5);
    EXPECT_EQ(rows["bad_pid"].at(4), "failed");
    EXPECT_NE(rows["bad_pid"].at(5).find("select=pid=987654"), std::string::npos)
        << rows["bad_pid"].at(5);
    EXPECT_NE(rows["bad_pid"].at(5).find("987654"), std::string::npos) << rows["bad_pid"].at(5);
    EXPECT_FALSE(fs::exists(out / "bad_set" / "report.json"));

    // Deck cases: the deck whole, in its format, named by its extension.
    EXPECT_TRUE(fs::exists(out / "msh" / "smoothed.msh"));
    EXPECT_FALSE(fs::exists(out / "nastran" / "smoothed.msh"));
    for (const auto& [name, built, input] :
         {std::tuple{"nastran", &nastran, nastran_path}, std::tuple{"lsdyna", &lsdyna, lsdyna_path}}) {
      SCOPED_TRACE(name);
      const fs::path output = out / name / ("smoothed" + input.extension().string());
      auto before = deck::ReadDeckFile(input);
      auto after = deck::ReadDeckFile(output);
      ASSERT_TRUE(before.ok()) << before.status();
      ASSERT_TRUE(after.ok()) << after.status();
      const DeckDiff diff = DiffDecks(*before, *after);  // only moved, unconnected node lines
      EXPECT_GT(diff.moved_nodes, 300);
      const v1::SmoothingReport report = ReadReport(out / name / "report.json");
      EXPECT_EQ(Reasons(report), ExpectedReasons(*built));
      EXPECT_GT(report.fixed_nodes().total(), 0);
      EXPECT_EQ(report.after().inverted(), 0);
      EXPECT_TRUE(fs::exists(out / name / "report.html"));
    }
    // select=pid=: the shells of other properties come back unchanged, the selected ones move.
    {
      auto before = deck::ReadDeckFile(nastran_path);
      auto after = deck::ReadDeckFile(out / "nastran_sel" / "smoothed.bdf");
      ASSERT_TRUE(before.ok()) << before.status();
      ASSERT_TRUE(after.ok()) << after.status();
      DiffDecks(*before, *after);
      int unselected_moved = 0, selected_moved = 0;
      for (const deck::DeckShell& shell : before->shells) {
        for (int32_t d : shell.nodes) {
          if (d < 0) continue;
          const bool same = Same(before->nodes[d].xyz, after->nodes[d].xyz);
          (shell.part == pid ? selected_moved : unselected_moved) += !same;
        }
      }
      EXPECT_EQ(unselected_moved, 0);
      EXPECT_GT(selected_moved, 0);
    }
    // select=elements=: the nodes of unlisted elements come back bit for bit.
    {
      auto after = ReadMeshFile(out / "msh_sel" / "smoothed.msh");
      ASSERT_TRUE(after.ok()) << after.status();
      ASSERT_EQ(after->NumNodes(), sample_mesh->NumNodes());
      int unselected_moved = 0, moved = 0;
      for (int32_t e = 0; e < sample_mesh->NumElements(); ++e) {
        const bool listed = chosen.count(sample_mesh->element_tags[e]) != 0;
        for (int k = 0; k < sample_mesh->NumCorners(e); ++k) {
          const int32_t v = sample_mesh->element_nodes[e][k];
          const bool same = Same(sample_mesh->xyz[v], after->xyz[v]);
          (listed ? moved : unselected_moved) += !same;
        }
      }
      EXPECT_EQ(unselected_moved, 0);
      EXPECT_GT(moved, 0);
    }
  }
  // The selection's nodes counted (over the server they travel as fixed_node_tags).
  const v1::SmoothingReport selected_local = ReadReport(local / "nastran_sel" / "report.json");
  EXPECT_GT(Reasons(selected_local)["not selected"], 0);
  EXPECT_EQ(selected_local.fixed_nodes().total(),
            ReadReport(remote / "nastran_sel" / "report.json").fixed_nodes().total());
  // --server gives the in-process bytes.
  for (const char* file : {"msh/smoothed.msh", "msh_sel/smoothed.msh", "nastran/smoothed.bdf",
                           "nastran_sel/smoothed.bdf", "lsdyna/smoothed.k"}) {
    const std::string x = ReadFileContent(local / file), y = ReadFileContent(remote / file);
    EXPECT_FALSE(x.empty()) << file;
    EXPECT_TRUE(x == y) << file << ": --server output differs from the in-process output ("
                        << x.size() << " vs " << y.size() << " bytes)";
  }

  // Rerun: every finished case is found under its output name and skipped.
  const CommandResult again = Batch(list, local, "", "again");
  EXPECT_EQ(again.exit_code, 12) << again.out << again.err;
  EXPECT_NE(again.out.find("7 cases: 0 ok, 5 done before, 2 failed"), std::string::npos)
      << again.out;

  // --move-connected-nodes with fix-set= on the LS-DYNA deck: the set's nodes stay, other
  // connection nodes move; the same bytes over the server; a changed option redoes the case.
  BuiltDeck held = lsdyna;
  std::set<int64_t> set_nodes;
  {
    std::string set = "*SET_NODE_LIST\n        77\n";
    for (size_t i = 0; i < mesh.node_tags.size(); i += 5) {
      set_nodes.insert(mesh.node_tags[i]);
      set += R(std::to_string(mesh.node_tags[i]), 10) + "\n";
    }
    std::string& text = held.files.at(held.main_name);
    text.insert(text.rfind("*FOO_UNKNOWN_KEYWORD"), set);
    held.main_name = "held.k";
    held.files["held.k"] = text;
    held.files.erase("deck.k");
  }
  const fs::path held_path = WriteBuiltDeck(held, scratch_ / "in");
  const fs::path list2 = scratch_ / "moving.txt";
  std::ofstream(list2) << "held " << geometry.string() << " in/held.k fix-set=77\n";
  const CommandResult c = Batch(list2, local, "--move-connected-nodes", "moving_local");
  EXPECT_EQ(c.exit_code, 0) << c.out << c.err;
  const CommandResult d =
      Batch(list2, remote, "--move-connected-nodes --server " + server.address(), "moving_remote");
  EXPECT_EQ(d.exit_code, 0) << d.out << d.err << server.stderr_text();
  const std::string x = ReadFileContent(local / "held" / "smoothed.k");
  EXPECT_TRUE(x == ReadFileContent(remote / "held" / "smoothed.k"))
      << "--server output differs from the in-process output";
  auto before = deck::ReadDeckFile(held_path);
  auto after = deck::ReadDeckFile(local / "held" / "smoothed.k");
  ASSERT_TRUE(before.ok()) << before.status();
  ASSERT_TRUE(after.ok()) << after.status();
  int set_moved = 0, connection_moved = 0;
  for (size_t n = 0; n < before->nodes.size(); ++n) {
    if (set_nodes.count(before->nodes[n].id) != 0) {
      set_moved += !Same(before->nodes[n].xyz, after->nodes[n].xyz);
    }
  }
  for (const deck::ConnectionNode& cn : deck::ConnectionNodes(*before)) {
    if (set_nodes.count(before->nodes[cn.node].id) != 0) continue;
    connection_moved += !Same(before->nodes[cn.node].xyz, after->nodes[cn.node].xyz);
  }
  EXPECT_EQ(set_moved, 0);
  EXPECT_GT(connection_moved, 0) << "--move-connected-nodes lets them move";
  const auto reasons = Reasons(ReadReport(local / "held" / "report.json"));
  EXPECT_EQ(reasons.count("fix-set 77"), 1u);
  std::printf("batch decks: nastran %s, lsdyna %s bytes; held: %d connection nodes moved\n",
              std::to_string(ReadFileContent(local / "nastran" / "smoothed.bdf").size()).c_str(),
              std::to_string(ReadFileContent(local / "lsdyna" / "smoothed.k").size()).c_str(),
              connection_moved);
}

// In-process, a deck with includes comes back whole: the main file as smoothed.bdf, each
// included file next to it at its include name; a changed included file redoes the case.
TEST_F(BatchDeckTest, InProcessDeckWithIncludesComesBackWhole) {
  SHELLSMOOTH_REQUIRE_CASE(dir, kCase);
  const BuiltDeck built = BuildNastranDeck(LoadCaseMesh(kCase));  // includes, CORD2C, tabs
  ASSERT_GT(built.files.size(), 1u);
  const fs::path input = WriteBuiltDeck(built, scratch_ / "in");
  const fs::path list = scratch_ / "cases.txt";
  std::ofstream(list) << "inc " << CaseGeometry(dir).string() << " in/" << built.main_name << "\n";
  const fs::path out = scratch_ / "out";
  const CommandResult a = Batch(list, out, "", "first");
  ASSERT_EQ(a.exit_code, 0) << a.out << a.err;
  auto before = deck::ReadDeckFile(input);
  auto after = deck::ReadDeckFile(out / "inc" / "smoothed.bdf");
  ASSERT_TRUE(before.ok()) << before.status();
  ASSERT_TRUE(after.ok()) << after.status();
  ASSERT_EQ(after->files.size(), built.files.size());
  for (const auto& [name, content] : built.files) {
    if (name != built.main_name) EXPECT_TRUE(fs::exists(out / "inc" / name)) << name;
  }
  const DeckDiff diff = DiffDecks(*before, *after);
  EXPECT_GT(diff.moved_nodes, 300);
  EXPECT_EQ(Reasons(ReadReport(out / "inc" / "report.json")), ExpectedReasons(built));

  const CommandResult again = Batch(list, out, "", "again");
  EXPECT_NE(again.out.find("1 cases: 0 ok, 1 done before"), std::string::npos) << again.out;
  // Change an included file that holds no node: the case runs again.
  std::string included;
  for (const auto& [name, content] : built.files) {
    if (name != built.main_name && content.find("GRID") == std::string::npos) included = name;
  }
  ASSERT_FALSE(included.empty());
  std::ofstream(scratch_ / "in" / included, std::ios::app) << "$ a changed comment\n";
  const CommandResult redo = Batch(list, out, "", "redo");
  EXPECT_EQ(redo.exit_code, 0) << redo.out << redo.err;
  EXPECT_NE(redo.out.find("1 cases: 1 ok, 0 done before"), std::string::npos) << redo.out;
}

}  // namespace
}  // namespace shellsmooth::testing
