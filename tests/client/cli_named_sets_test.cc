// Named sets on the real CLI (core/selection/named_sets.h): `smooth --fix-set` holds every node of the
// set bit-identical while other nodes move, `--select set=` keeps the unselected elements
// bit-identical, an unknown set is bad input (exit 3) naming it and writing nothing — for decks
// built from a bundled case (Nastran SET1, LS-DYNA *SET_NODE_LIST / *SET_SHELL_LIST, Abaqus *NSET
// / *ELSET) and an MSH file with physical groups; --server (the server resolving
// SmoothOptions.fix_sets / select on the upload) gives the in-process output and the same
// fixed_nodes by reason, and an unknown set is bad input naming it there too.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "core/deck/deck_reader.h"
#include "core/io/mesh_files.h"
#include "core/io/msh_reader.h"
#include "core/io/msh_writer.h"
#include "proto/convert/json.h"
#include "shellsmooth/v1/smoothing.pb.h"
#include "tests/batch/batch_e2e_support.h"
#include "tests/client/cli_runner.h"
#include "tests/io_decks/other_fixtures.h"

namespace shellsmooth::testing {
namespace {
namespace fs = std::filesystem;

constexpr int kExitBadInput = 3;
constexpr char kCase[] = "smoke_bent_strip";

std::string Q(const fs::path& p) { return "'" + p.string() + "'"; }

enum class Format { kNastran, kLsDyna, kAbaqus, kMsh };

const char* FormatName(Format f) {
  switch (f) {
    case Format::kNastran:
      return "nastran";
    case Format::kLsDyna:
      return "lsdyna";
    case Format::kAbaqus:
      return "abaqus";
    case Format::kMsh:
      return "msh";
  }
  return "";
}

// The input of one format with a node set (every third mesh node, named `node_set`) and an
// element set (the first half of the elements, `element_set`; Nastran has none: a node set of
// those elements' nodes stands for it).
struct SetInput {
  fs::path mesh;
  std::string node_set, element_set;
  std::string empty_set;            // a node set of ids no node has (decks)
  std::string empty_select;         // a set that selects no element
  std::set<int64_t> set_nodes;      // ids of the node set
  std::set<int64_t> outside_nodes;  // ids of the nodes of elements outside the element set
  bool deck = true;
};

std::string IdLines(const std::vector<int64_t>& ids, const std::string& sep, size_t per_line,
                    int width = 0) {
  std::string out;
  for (size_t i = 0; i < ids.size(); ++i) {
    std::string id = std::to_string(ids[i]);
    if (width > 0) id = std::string(width - id.size(), ' ') + id;
    out += id;
    out += (i + 1) % per_line == 0 || i + 1 == ids.size() ? "\n" : sep;
  }
  return out;
}

SetInput BuildInput(Format format, const ShellMesh& mesh, const fs::path& dir) {
  SetInput in;
  std::vector<int64_t> nodes, elements, element_nodes;
  for (int32_t v = 1; v < mesh.NumNodes(); v += 3) nodes.push_back(mesh.node_tags[v]);
  in.set_nodes.insert(nodes.begin(), nodes.end());
  const int32_t half = mesh.NumElements() / 2;
  std::set<int64_t> inside;
  for (int32_t e = 0; e < mesh.NumElements(); ++e) {
    for (int k = 0; k < mesh.NumCorners(e); ++k) {
      (e < half ? inside : in.outside_nodes).insert(mesh.node_tags[mesh.element_nodes[e][k]]);
    }
    if (e < half) elements.push_back(mesh.element_tags[e]);
  }
  fs::create_directories(dir);
  auto insert_before = [](std::string& text, const std::string& marker, const std::string& add) {
    const size_t at = text.rfind(marker);
    ASSERT_NE(at, std::string::npos) << marker;
    text.insert(at, add);
  };
  switch (format) {
    case Format::kNastran: {
      // One file in the basic system: the server reads it as a mesh (no includes, no CORD2C).
      NastranDeckOptions options;
      options.include = false;
      options.cylindrical = false;
      BuiltDeck built = BuildNastranDeck(mesh, options);
      // SET1 77: the node set, free field with continuation lines. SET1 78: the nodes of the
      // first half's elements (elements all of whose corners are in it are selected).
      std::vector<int64_t> half_nodes(inside.begin(), inside.end());
      // Continuation lines start with a blank field; 8 data fields per line (SID and 7 ids on
      // the first).
      std::string set1 = "$ named sets\n";
      for (const auto& [sid, ids] : {std::pair{77, nodes}, std::pair{78, half_nodes}}) {
        set1 += "SET1," + std::to_string(sid);
        for (size_t i = 0; i < ids.size(); ++i) {
          if (i >= 7 && (i - 7) % 8 == 0) set1 += "\n";
          set1 += "," + std::to_string(ids[i]);
        }
        set1 += "\n";
      }
      set1 += "SET1,99,99999999\n";
      insert_before(built.files.at(built.main_name), "ENDDATA\n", set1);
      in.empty_set = in.empty_select = "99";
      in.mesh = WriteBuiltDeck(built, dir);
      in.node_set = "77";
      in.element_set = "78";
      // A node set selects the elements whose corners all lie in it: every first-half element
      // and any second-half one made of first-half nodes.
      in.outside_nodes.clear();
      for (int32_t e = 0; e < mesh.NumElements(); ++e) {
        bool all = true;
        for (int k = 0; k < mesh.NumCorners(e); ++k) {
          all = all && inside.count(mesh.node_tags[mesh.element_nodes[e][k]]) != 0;
        }
        if (all) continue;
        for (int k = 0; k < mesh.NumCorners(e); ++k) {
          in.outside_nodes.insert(mesh.node_tags[mesh.element_nodes[e][k]]);
        }
      }
      break;
    }
    case Format::kLsDyna: {
      OtherDeckOptions options;
      options.include = false;
      BuiltDeck built = BuildLsDynaDeck(mesh, options);
      const std::string sets = "*SET_NODE_LIST_TITLE\nanchors\n        77\n" +
                               IdLines(nodes, "", 8, 10) + "*SET_SHELL_LIST\n        78\n" +
                               IdLines(elements, "", 8, 10);
      insert_before(built.files.at(built.main_name), "*FOO_UNKNOWN_KEYWORD",
                    sets + "*SET_NODE_LIST\n        99\n  99999999\n");
      in.empty_set = in.empty_select = "99";
      in.mesh = WriteBuiltDeck(built, dir);
      in.node_set = "77";
      in.element_set = "78";
      break;
    }
    case Format::kAbaqus: {
      OtherDeckOptions options;
      options.include = false;
      BuiltDeck built = BuildAbaqusDeck(mesh, options);
      const std::string sets = "*Nset, nset=Anchors\n" + IdLines(nodes, ", ", 8) +
                               "*ELSET, ELSET=FirstHalf\n" + IdLines(elements, ", ", 8);
      insert_before(built.files.at(built.main_name), "*STEP",
                    sets + "*NSET, NSET=Empty\n99999999\n");
      in.empty_set = in.empty_select = "Empty";
      in.mesh = WriteBuiltDeck(built, dir);
      in.node_set = "anchors";  // Abaqus names are case-insensitive
      in.element_set = "firsthalf";
      break;
    }
    case Format::kMsh: {
      in.deck = false;
      auto doc = ReadMshFile(CaseMesh(CaseDir(kCase)));
      EXPECT_TRUE(doc.ok()) << doc.status();
      // Physical groups: surface 1 "Flange" (its elements; node set: their nodes), curve 1
      // (tag 9, no name).
      const int surface = doc->entities.surfaces.at(0).tag;
      doc->entities.surfaces.at(0).physical_tags = {5};
      doc->entities.curves.at(0).physical_tags = {9};
      doc->physical_names.push_back({2, 5, "Flange"});
      in.set_nodes.clear();
      in.outside_nodes.clear();
      for (const MshElementBlock& b : doc->element_blocks) {
        if (b.entity_dim != 2) continue;
        auto& target = b.entity_tag == surface ? in.set_nodes : in.outside_nodes;
        target.insert(b.node_tags.begin(), b.node_tags.end());
      }
      in.mesh = dir / "grouped.msh";
      EXPECT_TRUE(WriteMshFile(*doc, in.mesh).ok());
      in.node_set = "Flange";
      in.empty_select = "9";  // a curve group: no element has all its corners on one curve
      in.element_set = "5";
      break;
    }
  }
  return in;
}

// Positions by node id of an output (a deck in its format, or a mesh file).
std::map<int64_t, Vec3> Positions(const fs::path& path, bool deck) {
  std::map<int64_t, Vec3> out;
  if (deck) {
    auto d = deck::ReadDeckFile(path);
    EXPECT_TRUE(d.ok()) << d.status();
    if (!d.ok()) return out;
    for (const deck::DeckNode& n : d->nodes) out[n.id] = n.xyz;
  } else {
    auto m = ReadMeshFile(path);
    EXPECT_TRUE(m.ok()) << m.status();
    if (!m.ok()) return out;
    for (int32_t v = 0; v < m->NumNodes(); ++v) out[m->node_tags[v]] = m->xyz[v];
  }
  return out;
}

bool Same(const Vec3& a, const Vec3& b) {
  return a.x() == b.x() && a.y() == b.y() && a.z() == b.z();
}

v1::SmoothingReport ReadReport(const fs::path& path) {
  v1::SmoothingReport report;
  EXPECT_TRUE(FromJson(ReadFileContent(path), &report).ok()) << path;
  return report;
}

class CliNamedSets : public ::testing::TestWithParam<Format> {
 protected:
  void SetUp() override {
    scratch_ =
        fs::temp_directory_path() / ("shellsmooth_cli_sets_" + std::string(FormatName(GetParam())) +
                                     "_" + std::to_string(::getpid()));
    fs::remove_all(scratch_);
    fs::create_directories(scratch_);
    mesh_ = LoadCaseMesh(kCase);
    input_ = BuildInput(GetParam(), mesh_, scratch_ / "in");
  }
  void TearDown() override { fs::remove_all(scratch_); }

  fs::path Output(const std::string& stem) const {
    return scratch_ / (stem + input_.mesh.extension().string());
  }
  CliResult Smooth(const fs::path& out, const std::string& flags) {
    return RunCli("smooth -q --stage both --geometry " + Q(CaseGeometry(CaseDir(kCase))) +
                      " --mesh " + Q(input_.mesh) + " -o " + Q(out) + " " + flags,
                  scratch_);
  }

  fs::path scratch_;
  ShellMesh mesh_;
  SetInput input_;
};

TEST_P(CliNamedSets, FixSetHoldsItsNodesBitIdentical) {
  const fs::path out = Output("fixed");
  // Connection nodes may move (so that only --fix-set holds the deck sets' nodes, which are
  // connection nodes of LS-DYNA and Nastran decks).
  const CliResult r =
      Smooth(out, "--fix-set " + input_.node_set + " --report " + Q(scratch_ / "r.json") +
                      (input_.deck ? " --move-connected-nodes" : ""));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::map<int64_t, Vec3> before = Positions(input_.mesh, input_.deck);
  const std::map<int64_t, Vec3> after = Positions(out, input_.deck);
  int held = 0, moved = 0;
  for (const auto& [id, xyz] : before) {
    ASSERT_EQ(after.count(id), 1u) << id;
    if (input_.set_nodes.count(id) != 0) {
      EXPECT_TRUE(Same(xyz, after.at(id))) << "node " << id << " of the set moved";
      ++held;
    } else {
      moved += !Same(xyz, after.at(id));
    }
  }
  EXPECT_EQ(held, static_cast<int>(input_.set_nodes.size()));
  EXPECT_GT(moved, 0) << "nodes outside the set move";
  const v1::SmoothingReport report = ReadReport(scratch_ / "r.json");
  EXPECT_EQ(report.after().inverted(), 0);
  std::string key = input_.node_set;
  if (GetParam() == Format::kAbaqus) key = "ANCHORS";
  int64_t counted = -1;
  for (const v1::FixedNodeReason& fr : report.fixed_nodes().by_reason()) {
    if (fr.reason() == "fix-set " + key) counted = fr.count();
  }
  EXPECT_EQ(counted, static_cast<int64_t>(input_.set_nodes.size()));
  std::printf("%s: --fix-set %s held %d nodes, %d others moved\n", FormatName(GetParam()),
              input_.node_set.c_str(), held, moved);
}

TEST_P(CliNamedSets, SelectSetKeepsUnselectedElementsBitIdentical) {
  const fs::path out = Output("selected");
  // Connection nodes may move (a Nastran deck's SET1 nodes are connection nodes).
  const CliResult r =
      Smooth(out, "--select set=" + input_.element_set + " --report " + Q(scratch_ / "r.json") +
                      (input_.deck ? " --move-connected-nodes" : ""));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::map<int64_t, Vec3> before = Positions(input_.mesh, input_.deck);
  const std::map<int64_t, Vec3> after = Positions(out, input_.deck);
  int moved = 0;
  for (const auto& [id, xyz] : before) {
    if (input_.outside_nodes.count(id) != 0) {
      EXPECT_TRUE(Same(xyz, after.at(id))) << "node " << id << " of an unselected element moved";
    } else {
      moved += !Same(xyz, after.at(id));
    }
  }
  EXPECT_GT(moved, 0) << "the selected elements' own nodes move";
  EXPECT_EQ(ReadReport(scratch_ / "r.json").after().inverted(), 0);
}

TEST_P(CliNamedSets, UnknownOrEmptySetIsBadInputAndWritesNothing) {
  for (const std::string& flags :
       {std::string("--fix-set NO_SUCH_SET"), "--fix-set " + input_.node_set + ",NO_SUCH_SET",
        std::string("--select set=NO_SUCH_SET")}) {
    SCOPED_TRACE(flags);
    const fs::path out = Output("unknown");
    const CliResult r = Smooth(out, flags);
    EXPECT_EQ(r.exit_code, kExitBadInput) << r.err;
    EXPECT_NE(r.err.find("NO_SUCH_SET"), std::string::npos) << r.err;
    // The message lists sets that exist.
    std::string listed = input_.node_set;
    if (GetParam() == Format::kAbaqus) listed = "ANCHORS";
    EXPECT_NE(r.err.find(listed), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(out));
  }
}

TEST_P(CliNamedSets, EmptySetIsBadInput) {
  std::vector<std::pair<std::string, std::string>> cases = {
      {"--select set=" + input_.empty_select, "selects no element"}};
  if (!input_.empty_set.empty()) {
    cases.push_back({"--fix-set " + input_.empty_set, "holds no node of the smoothed mesh"});
  }
  for (const auto& [flags, message] : cases) {
    SCOPED_TRACE(flags);
    const fs::path out = Output("empty");
    const CliResult r = Smooth(out, flags);
    EXPECT_EQ(r.exit_code, kExitBadInput) << r.err;
    EXPECT_NE(r.err.find(message), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(out));
  }
}

TEST_P(CliNamedSets, ServerGivesTheInProcessOutput) {
  ServerProcess server;
  ASSERT_EQ(server.Start(scratch_), "");
  // The server resolves the sets on the upload: an unknown one is bad input in the in-process
  // words (the flag, the file, the sets that exist), whatever the format.
  for (const std::string& flags :
       {std::string("--fix-set NO_SUCH_SET"), std::string("--select set=NO_SUCH_SET")}) {
    SCOPED_TRACE(flags);
    const CliResult local_bad = Smooth(scratch_ / "bad.msh", flags);
    const CliResult bad = Smooth(scratch_ / "bad.msh", flags + " --server " + server.address());
    EXPECT_EQ(bad.exit_code, kExitBadInput) << bad.err;
    const std::string expected =
        local_bad.err.substr(0, local_bad.err.find_last_not_of('\n') + 1);
    EXPECT_NE(bad.err.find(expected), std::string::npos)
        << "in-process: " << local_bad.err << "--server: " << bad.err;
    EXPECT_FALSE(fs::exists(scratch_ / "bad.msh"));
  }
  // Both write the mesh alone (.msh); the server reads a deck whole as in-process, and both runs
  // let its connection nodes move.
  const std::map<int64_t, Vec3> in = Positions(input_.mesh, input_.deck);
  for (bool fix : {true, false}) {
    const std::string flags =
        fix ? "--fix-set " + input_.node_set : "--select set=" + input_.element_set;
    SCOPED_TRACE(flags);
    const std::set<int64_t>& held = fix ? input_.set_nodes : input_.outside_nodes;
    const fs::path local = scratch_ / "local.msh", remote = scratch_ / "remote.msh";
    const fs::path local_report = scratch_ / "local.json", remote_report = scratch_ / "remote.json";
    const CliResult a = Smooth(local, flags + (input_.deck ? " --move-connected-nodes" : "") +
                                          " --report " + Q(local_report));
    ASSERT_EQ(a.exit_code, 0) << a.err;
    const CliResult b = Smooth(remote, flags + (input_.deck ? " --move-connected-nodes" : "") +
                                           " --report " + Q(remote_report) + " --server " +
                                           server.address());
    ASSERT_EQ(b.exit_code, 0) << b.err << server.stderr_text();
    // The same nodes held for the same reasons ("fix-set NAME" / "not selected").
    const v1::FixedNodes fa = ReadReport(local_report).fixed_nodes();
    const v1::FixedNodes fb = ReadReport(remote_report).fixed_nodes();
    EXPECT_EQ(fa.total(), fb.total());
    ASSERT_EQ(fa.by_reason_size(), fb.by_reason_size()) << fa.DebugString() << fb.DebugString();
    bool named = false;
    for (int i = 0; i < fa.by_reason_size(); ++i) {
      EXPECT_EQ(fa.by_reason(i).reason(), fb.by_reason(i).reason());
      EXPECT_EQ(fa.by_reason(i).count(), fb.by_reason(i).count()) << fa.by_reason(i).reason();
      named = named || fb.by_reason(i).reason().rfind(fix ? "fix-set " : "not selected", 0) == 0;
    }
    EXPECT_TRUE(named) << fb.DebugString();
    const std::map<int64_t, Vec3> pa = Positions(local, false), pb = Positions(remote, false);
    ASSERT_EQ(pa.size(), pb.size());
    int moved = 0;
    for (const auto& [id, xyz] : pa) {
      ASSERT_EQ(pb.count(id), 1u) << id;
      EXPECT_TRUE(Same(xyz, pb.at(id))) << "node " << id;
      if (held.count(id) != 0) {
        EXPECT_TRUE(Same(xyz, in.at(id))) << "held node " << id;
      }
      moved += !Same(xyz, in.at(id));
    }
    EXPECT_GT(moved, 0);
  }
}

// Abaqus: --select pid=NAME selects the element set a *SHELL SECTION assigns (case-insensitive);
// other sections' elements keep every node; a name no section has is bad input listing them;
// the same with --server.
TEST(CliNamedSetsAbaqus, SelectPidNamesAShellSectionElset) {
  const fs::path scratch =
      fs::temp_directory_path() / ("shellsmooth_cli_sets_pid_" + std::to_string(::getpid()));
  fs::remove_all(scratch);
  const ShellMesh mesh = LoadCaseMesh(kCase);
  OtherDeckOptions options;
  options.include = false;
  fs::create_directories(scratch / "in");
  const fs::path input = WriteBuiltDeck(BuildAbaqusDeck(mesh, options), scratch / "in");
  const int face = mesh.element_face.at(0);
  std::set<int64_t> other;
  for (int32_t e = 0; e < mesh.NumElements(); ++e) {
    if (mesh.element_face[e] == face) continue;
    for (int k = 0; k < mesh.NumCorners(e); ++k) {
      other.insert(mesh.node_tags[mesh.element_nodes[e][k]]);
    }
  }
  auto run = [&](const std::string& select, const fs::path& out) {
    return RunCli("smooth -q --stage both --move-connected-nodes --geometry " +
                      Q(CaseGeometry(CaseDir(kCase))) + " --mesh " + Q(input) + " -o " + Q(out) +
                      " --select " + select,
                  scratch);
  };
  const fs::path out = scratch / "out.inp";
  const CliResult r = run("pid=face" + std::to_string(face), out);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::map<int64_t, Vec3> before = Positions(input, true), after = Positions(out, true);
  int moved = 0;
  for (const auto& [id, xyz] : before) {
    if (other.count(id) != 0) {
      EXPECT_TRUE(Same(xyz, after.at(id))) << "node " << id << " of another section moved";
    } else {
      moved += !Same(xyz, after.at(id));
    }
  }
  EXPECT_GT(moved, 0);
  const CliResult bad = run("pid=NOPE", scratch / "bad.inp");
  EXPECT_EQ(bad.exit_code, kExitBadInput) << bad.err;
  EXPECT_NE(bad.err.find("no *SHELL SECTION assigns an element set named 'NOPE'"),
            std::string::npos)
      << bad.err;
  EXPECT_NE(bad.err.find("FACE" + std::to_string(face)), std::string::npos) << bad.err;
  EXPECT_FALSE(fs::exists(scratch / "bad.inp"));
  // With --server the items travel as select.part_names and the server resolves them on the
  // deck: the same deck back, the same message for a name no section has.
  ServerProcess server;
  ASSERT_EQ(server.Start(scratch), "");
  const fs::path remote = scratch / "remote.inp";
  const CliResult rr =
      run("pid=face" + std::to_string(face) + " --server " + server.address(), remote);
  ASSERT_EQ(rr.exit_code, 0) << rr.err << server.stderr_text();
  EXPECT_TRUE(ReadFileContent(remote) == ReadFileContent(out)) << "--server gives another deck";
  const CliResult remote_bad = run("pid=NOPE --server " + server.address(), scratch / "bad.inp");
  EXPECT_EQ(remote_bad.exit_code, kExitBadInput) << remote_bad.err;
  EXPECT_NE(remote_bad.err.find("--select pid=NOPE: no *SHELL SECTION assigns an element set "
                                "named 'NOPE'"),
            std::string::npos)
      << remote_bad.err;
  EXPECT_FALSE(fs::exists(scratch / "bad.inp"));
  fs::remove_all(scratch);
}

INSTANTIATE_TEST_SUITE_P(Formats, CliNamedSets,
                         ::testing::Values(Format::kNastran, Format::kLsDyna, Format::kAbaqus,
                                           Format::kMsh),
                         [](const ::testing::TestParamInfo<Format>& param) {
                           return std::string(FormatName(param.param));
                         });

}  // namespace
}  // namespace shellsmooth::testing
