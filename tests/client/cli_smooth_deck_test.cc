// `shellsmooth smooth` on analysis decks built from a bundled case (tests/io_decks fixtures:
// properties, materials, SPC1 on a free edge, RBE2 spiders, CBUSH, CONM2, loads, comments,
// includes, and their LS-DYNA and Abaqus counterparts): the written deck differs from the input
// only in node lines of moved nodes, every connection node keeps its position bit for bit, the
// report counts the fixed nodes by reason, and the quality improves as the MSH run of the same
// case does.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "core/deck/connection_nodes.h"
#include "core/deck/deck_reader.h"
#include "proto/convert/json.h"
#include "shellsmooth/v1/smoothing.pb.h"
#include "tests/client/cli_runner.h"
#include "tests/client/deck_diff.h"
#include "tests/io_decks/other_fixtures.h"

namespace shellsmooth {
namespace {

using testing::BuiltDeck;
using testing::CliResult;
using testing::RunCli;

constexpr char kCase[] = "plate_hole_annuli";

std::string Q(const std::filesystem::path& p) { return "'" + p.string() + "'"; }

int TaperFailing(const v1::QualityReport& q) {
  auto it = q.metrics().find("taper");
  return it == q.metrics().end() ? -1 : it->second.failing();
}

v1::SmoothingReport ReadReport(const std::filesystem::path& path) {
  v1::SmoothingReport report;
  const std::string json = testing::ReadFileContent(path);
  const absl::Status s = FromJson(json, &report);
  EXPECT_TRUE(s.ok()) << s << "\n" << json.substr(0, 400);
  return report;
}

// The MSH run of the case (stage both): taper failures after.
int MshTaperAfter(const std::filesystem::path& scratch) {
  const std::filesystem::path dir = testing::CaseDir(kCase);
  const CliResult r = RunCli("smooth -q --stage both --geometry " +
                                 Q(testing::CaseGeometry(dir)) + " --mesh " +
                                 Q(testing::CaseMesh(dir)) + " -o " + Q(scratch / "msh.msh") +
                                 " --report " + Q(scratch / "msh.json"),
                             scratch);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return TaperFailing(ReadReport(scratch / "msh.json").after());
}

void CheckDeckRun(const BuiltDeck& built, const std::string& tag) {
  SHELLSMOOTH_REQUIRE_CASE(dir, kCase);
  const std::filesystem::path scratch = testing::TempDir("cli_" + tag);
  const std::filesystem::path in_dir = scratch / "in", out_dir = scratch / "out";
  std::filesystem::create_directories(in_dir);
  std::filesystem::create_directories(out_dir);
  const std::filesystem::path input = testing::WriteBuiltDeck(built, in_dir);
  const std::filesystem::path output = out_dir / built.main_name;
  const auto start = std::chrono::steady_clock::now();
  const CliResult r = RunCli("smooth -q --stage both --geometry " +
                                 Q(testing::CaseGeometry(dir)) + " --mesh " + Q(input) + " -o " +
                                 Q(output) + " --report " + Q(scratch / "deck.json"),
                             scratch);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ASSERT_EQ(r.exit_code, 0) << r.err;

  auto before = deck::ReadDeckFile(input);
  ASSERT_TRUE(before.ok()) << before.status();
  auto after = deck::ReadDeckFile(output);
  ASSERT_TRUE(after.ok()) << after.status();
  ASSERT_EQ(before->files.size(), after->files.size());
  ASSERT_EQ(before->nodes.size(), after->nodes.size());

  const testing::DeckDiff diff = testing::DiffDecks(*before, *after);
  const int moved = diff.moved_nodes, changed_lines = diff.changed_lines;

  // The fixed nodes by reason: the connection reasons of the shell nodes.
  const v1::SmoothingReport report = ReadReport(scratch / "deck.json");
  std::set<int64_t> shell_ids(built.shell_node_ids.begin(), built.shell_node_ids.end());
  std::map<std::string, int64_t> expected;
  int64_t expected_total = 0;
  for (const auto& [id, reasons] : built.connection) {
    if (shell_ids.count(id) == 0) continue;
    ++expected_total;
    for (const std::string& reason : reasons) ++expected[reason];
  }
  std::map<std::string, int64_t> got;
  for (const v1::FixedNodeReason& fr : report.fixed_nodes().by_reason()) {
    got[fr.reason()] = fr.count();
  }
  EXPECT_EQ(report.fixed_nodes().total(), expected_total);
  EXPECT_EQ(got, expected);

  const int msh_after = MshTaperAfter(scratch);
  const int deck_before = TaperFailing(report.before()), deck_after = TaperFailing(report.after());
  std::string reasons;
  for (const auto& [reason, count] : got) reasons += " " + reason + "=" + std::to_string(count);
  std::printf("%s %s: %d nodes moved (%d lines changed); %lld fixed:%s; taper failing %d -> %d "
              "(MSH run: -> %d); inverted after %d; %.2f s\n",
              kCase, tag.c_str(), moved, changed_lines,
              static_cast<long long>(report.fixed_nodes().total()), reasons.c_str(), deck_before,
              deck_after, msh_after, report.after().inverted(), seconds);
  EXPECT_GT(moved, 300);
  EXPECT_EQ(report.after().inverted(), 0);
  EXPECT_GT(deck_before, 0);
  EXPECT_LT(deck_after, deck_before);
  // As good as the MSH run, but for the few elements whose nodes the deck holds fixed.
  EXPECT_LE(deck_after, msh_after + 3);
  std::filesystem::remove_all(scratch);
}

TEST(CliSmoothDeck, NastranDeckComesBackWithOnlyMovedGrids) {
  const ShellMesh mesh = testing::LoadCaseMesh(kCase);
  CheckDeckRun(testing::BuildNastranDeck(mesh), "nastran");
}

TEST(CliSmoothDeck, LsDynaDeckComesBackWithOnlyMovedNodes) {
  const ShellMesh mesh = testing::LoadCaseMesh(kCase);
  CheckDeckRun(testing::BuildLsDynaDeck(mesh), "lsdyna");
}

TEST(CliSmoothDeck, AbaqusDeckComesBackWithOnlyMovedNodes) {
  const ShellMesh mesh = testing::LoadCaseMesh(kCase);
  CheckDeckRun(testing::BuildAbaqusDeck(mesh), "abaqus");
}

// Runs smooth on the Nastran deck of the case with `flags`; returns the exit code and fills
// `before` / `after` (the decks read back) and `report`.
struct FlagRun {
  CliResult cli;
  absl::StatusOr<deck::Deck> before, after;
  v1::SmoothingReport report;
  std::filesystem::path scratch, output;
};

FlagRun RunNastranWith(const std::string& tag, const std::string& flags,
                       const std::string& fix_file_text = "") {
  FlagRun run;
  const std::filesystem::path dir = testing::CaseDir(kCase);
  run.scratch = testing::TempDir("cli_" + tag);
  const BuiltDeck built = testing::BuildNastranDeck(testing::LoadCaseMesh(kCase));
  std::filesystem::create_directories(run.scratch / "in");
  std::filesystem::create_directories(run.scratch / "out");
  const std::filesystem::path input = testing::WriteBuiltDeck(built, run.scratch / "in");
  run.output = run.scratch / "out" / built.main_name;
  std::string extra = flags;
  if (!fix_file_text.empty()) {
    std::ofstream(run.scratch / "fix.txt") << fix_file_text;
    extra += " --fix-nodes " + Q(run.scratch / "fix.txt");
  }
  run.cli = RunCli("smooth -q --stage both --geometry " + Q(testing::CaseGeometry(dir)) +
                       " --mesh " + Q(input) + " -o " + Q(run.output) + " --report " +
                       Q(run.scratch / "r.json") + " " + extra,
                   run.scratch);
  run.before = deck::ReadDeckFile(input);
  if (run.cli.exit_code == 0) {
    run.after = deck::ReadDeckFile(run.output);
    run.report = ReadReport(run.scratch / "r.json");
  } else {
    run.after = absl::NotFoundError("no output");
  }
  return run;
}

bool Same(const Vec3& a, const Vec3& b) { return a.x() == b.x() && a.y() == b.y() && a.z() == b.z(); }

TEST(CliSmoothDeck, FixNodesFileHoldsItsNodes) {
  SHELLSMOOTH_REQUIRE_CASE(dir, kCase);
  const ShellMesh mesh = testing::LoadCaseMesh(kCase);
  // Every 7th shell node, blank- and newline-separated, with a comment.
  std::string text = "# nodes to hold\n";
  std::vector<int64_t> ids;
  for (int32_t v = 3; v < mesh.NumNodes(); v += 7) {
    ids.push_back(mesh.node_tags[v]);
    text += std::to_string(mesh.node_tags[v]) + (ids.size() % 5 == 0 ? "\n" : " ");
  }
  FlagRun run = RunNastranWith("fix_nodes", "", text);
  ASSERT_EQ(run.cli.exit_code, 0) << run.cli.err;
  ASSERT_TRUE(run.before.ok() && run.after.ok());
  for (int64_t id : ids) {
    const int32_t n = run.before->NodeIndex(id);
    ASSERT_GE(n, 0);
    EXPECT_TRUE(Same(run.before->nodes[n].xyz, run.after->nodes[n].xyz)) << "node " << id;
  }
  int64_t listed = -1;
  for (const v1::FixedNodeReason& r : run.report.fixed_nodes().by_reason()) {
    if (r.reason() == "fix-nodes") listed = r.count();
  }
  EXPECT_EQ(listed, static_cast<int64_t>(ids.size()));
  EXPECT_GE(run.report.fixed_nodes().total(), static_cast<int64_t>(ids.size()));
  EXPECT_EQ(run.report.after().inverted(), 0);
  std::filesystem::remove_all(run.scratch);
}

// --select pid=: only the shells of that property are improved; every node of another
// property's shells keeps its coordinates (a deck line diff shows only that property's GRIDs).
TEST(CliSmoothDeck, SelectPidImprovesOnlyThatProperty) {
  SHELLSMOOTH_REQUIRE_CASE(dir, kCase);
  const ShellMesh mesh = testing::LoadCaseMesh(kCase);
  std::map<int, int> per_face;
  for (int face : mesh.element_face) ++per_face[face];
  ASSERT_GT(per_face.size(), 1u);
  const int pid = std::max_element(per_face.begin(), per_face.end(), [](auto& a, auto& b) {
                    return a.second < b.second;
                  })->first;
  FlagRun run = RunNastranWith("select_pid", "--select pid=" + std::to_string(pid));
  ASSERT_EQ(run.cli.exit_code, 0) << run.cli.err;
  ASSERT_TRUE(run.before.ok() && run.after.ok());
  std::set<int32_t> other, selected;
  for (const deck::DeckShell& shell : run.before->shells) {
    for (int k = 0; k < deck::CornerCount(shell.kind); ++k) {
      (shell.part == pid ? selected : other).insert(shell.nodes[k]);
    }
  }
  int moved = 0;
  for (int32_t d : other) {
    EXPECT_TRUE(Same(run.before->nodes[d].xyz, run.after->nodes[d].xyz))
        << "node " << run.before->NodeLabel(d) << " of another property moved";
  }
  for (int32_t d : selected) {
    moved += other.count(d) == 0 && !Same(run.before->nodes[d].xyz, run.after->nodes[d].xyz);
  }
  EXPECT_GT(moved, 0) << "property " << pid << "'s interior nodes move";
  EXPECT_EQ(run.report.after().inverted(), 0);
  std::filesystem::remove_all(run.scratch);
}

TEST(CliSmoothDeck, MoveConnectedNodesLetsThemMove) {
  SHELLSMOOTH_REQUIRE_CASE(dir, kCase);
  FlagRun run = RunNastranWith("move_connected", "--move-connected-nodes");
  ASSERT_EQ(run.cli.exit_code, 0) << run.cli.err;
  ASSERT_TRUE(run.before.ok() && run.after.ok());
  // Only the nodes of the unresolved systems could stay fixed; the fixture has none.
  EXPECT_FALSE(run.report.has_fixed_nodes());
  int moved_connected = 0;
  for (const deck::ConnectionNode& c : deck::ConnectionNodes(*run.before)) {
    moved_connected += !Same(run.before->nodes[c.node].xyz, run.after->nodes[c.node].xyz);
  }
  EXPECT_GT(moved_connected, 5);
  std::filesystem::remove_all(run.scratch);
}

TEST(CliSmoothDeck, BadFixNodesFileIsBadInputAndWritesNothing) {
  SHELLSMOOTH_REQUIRE_CASE(dir, kCase);
  FlagRun unknown = RunNastranWith("fix_unknown", "", "1 2\n999999999\n");
  EXPECT_EQ(unknown.cli.exit_code, 3) << unknown.cli.err;
  EXPECT_NE(unknown.cli.err.find("fix.txt:2"), std::string::npos) << unknown.cli.err;
  EXPECT_NE(unknown.cli.err.find("999999999"), std::string::npos) << unknown.cli.err;
  EXPECT_FALSE(std::filesystem::exists(unknown.output));
  FlagRun word = RunNastranWith("fix_word", "", "12\n\n  abc\n");
  EXPECT_EQ(word.cli.exit_code, 3) << word.cli.err;
  EXPECT_NE(word.cli.err.find("fix.txt:3"), std::string::npos) << word.cli.err;
  EXPECT_FALSE(std::filesystem::exists(word.output));
  std::filesystem::remove_all(unknown.scratch);
  std::filesystem::remove_all(word.scratch);
}

TEST(CliSmoothDeck, MalformedGridNamesFileLineAndCardAndWritesNothing) {
  SHELLSMOOTH_REQUIRE_CASE(dir, kCase);
  const std::filesystem::path scratch = testing::TempDir("cli_bad_grid");
  BuiltDeck built = testing::BuildNastranDeck(testing::LoadCaseMesh(kCase));
  std::string& main = built.files.at(built.main_name);
  const size_t at = main.find("\nGRID    ");
  ASSERT_NE(at, std::string::npos);
  const int64_t line = 2 + std::count(main.begin(), main.begin() + at, '\n');
  main.replace(at + 1 + 24, 8, "1.2.3.4 ");  // X1 of that GRID
  std::filesystem::create_directories(scratch / "in");
  const std::filesystem::path input = testing::WriteBuiltDeck(built, scratch / "in");
  const std::filesystem::path output = scratch / "out.bdf";
  const CliResult r = RunCli("smooth -q --geometry " + Q(testing::CaseGeometry(dir)) + " --mesh " +
                                 Q(input) + " -o " + Q(output),
                             scratch);
  EXPECT_EQ(r.exit_code, 3) << r.err;
  EXPECT_NE(r.err.find("deck.bdf:" + std::to_string(line)), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("GRID"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(output));
  // A deck is written back in its own format only.
  const CliResult other = RunCli("smooth -q --geometry " + Q(testing::CaseGeometry(dir)) +
                                     " --mesh " + Q(input) + " -o " + Q(scratch / "out.k"),
                                 scratch);
  EXPECT_EQ(other.exit_code, 2) << other.err;
  std::filesystem::remove_all(scratch);
}

// A second-order Nastran deck of the case (CQUAD8 / CTRIA6, free field, midside grids at the
// chord middles): midside nodes of moved edges go to the middle of the new edge, projected on the
// face (within a small fraction of the edge length of the chord middle), the others stay.
TEST(CliSmoothDeck, MidsideNodesFollowTheirCorners) {
  SHELLSMOOTH_REQUIRE_CASE(dir, "s_offset_strip");
  const ShellMesh mesh = testing::LoadCaseMesh("s_offset_strip");
  const std::filesystem::path scratch = testing::TempDir("cli_midside");
  std::ostringstream bdf;
  bdf.precision(17);
  bdf << "SOL 101\nCEND\nBEGIN BULK\n";
  for (int32_t v = 0; v < mesh.NumNodes(); ++v) {
    bdf << "GRID," << mesh.node_tags[v] << ",," << mesh.xyz[v].x() << "," << mesh.xyz[v].y()
        << "," << mesh.xyz[v].z() << "\n";
  }
  int64_t next_id = 0;
  for (int64_t t : mesh.node_tags) next_id = std::max(next_id, t);
  std::map<std::pair<int32_t, int32_t>, int64_t> midside;
  std::map<int64_t, std::pair<int64_t, int64_t>> corners_of;  // midside id -> corner ids
  for (int32_t e = 0; e < mesh.NumElements(); ++e) {
    const int nc = mesh.NumCorners(e);
    std::vector<int64_t> mids;
    for (int k = 0; k < nc; ++k) {
      const int32_t a = mesh.element_nodes[e][k], b = mesh.element_nodes[e][(k + 1) % nc];
      auto [it, fresh] = midside.try_emplace({std::min(a, b), std::max(a, b)}, next_id + 1);
      if (fresh) {
        ++next_id;
        const Vec3 m = 0.5 * (mesh.xyz[a] + mesh.xyz[b]);
        bdf << "GRID," << it->second << ",," << m.x() << "," << m.y() << "," << m.z() << "\n";
        corners_of[it->second] = {mesh.node_tags[a], mesh.node_tags[b]};
      }
      mids.push_back(it->second);
    }
    std::vector<int64_t> fields = {mesh.element_tags[e], 1};
    for (int k = 0; k < nc; ++k) fields.push_back(mesh.node_tags[mesh.element_nodes[e][k]]);
    fields.insert(fields.end(), mids.begin(), mids.end());
    bdf << (nc == 4 ? "CQUAD8" : "CTRIA6");
    for (size_t i = 0; i < fields.size(); ++i) {
      if (i == 8) bdf << ",+\n+";  // eight data fields per line, then a continuation
      bdf << "," << fields[i];
    }
    bdf << "\n";
  }
  bdf << "PSHELL,1,1,1.0\nMAT1,1,210000.,,0.3\nENDDATA\n";
  const std::filesystem::path input = scratch / "quad8.bdf", output = scratch / "out.bdf";
  std::ofstream(input) << bdf.str();
  const CliResult r = RunCli("smooth --stage both --geometry " + Q(testing::CaseGeometry(dir)) +
                                 " --mesh " + Q(input) + " -o " + Q(output),
                             scratch);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("midside node(s) placed on the geometry"), std::string::npos) << r.err;
  auto before = deck::ReadDeckFile(input);
  auto after = deck::ReadDeckFile(output);
  ASSERT_TRUE(before.ok() && after.ok());
  int placed = 0, kept = 0;
  double worst = 0.0;
  for (const auto& [id, ends] : corners_of) {
    const int32_t m = after->NodeIndex(id);
    const int32_t a = after->NodeIndex(ends.first), b = after->NodeIndex(ends.second);
    ASSERT_TRUE(m >= 0 && a >= 0 && b >= 0);
    const bool corner_moved = !Same(before->nodes[a].xyz, after->nodes[a].xyz) ||
                              !Same(before->nodes[b].xyz, after->nodes[b].xyz);
    if (!corner_moved) {
      EXPECT_TRUE(Same(before->nodes[m].xyz, after->nodes[m].xyz)) << "midside " << id;
      ++kept;
      continue;
    }
    ++placed;
    const Vec3 middle = 0.5 * (after->nodes[a].xyz + after->nodes[b].xyz);
    const double length = (after->nodes[a].xyz - after->nodes[b].xyz).norm();
    worst = std::max(worst, (after->nodes[m].xyz - middle).norm() / length);
  }
  std::printf("s_offset_strip second order: %d midside nodes placed, %d kept; largest distance "
              "from the chord middle %.3g x edge length\n",
              placed, kept, worst);
  EXPECT_GT(placed, 500);
  EXPECT_LT(worst, 0.05);
  std::filesystem::remove_all(scratch);
}

// A gzip-compressed deck reads as the plain one; smoothed into a .msh it gives the deck's shell
// mesh with one element per shell carrying its PID.
TEST(CliSmoothDeck, GzipDeckIntoMshKeepsThePids) {
  SHELLSMOOTH_REQUIRE_CASE(dir, kCase);
  const std::filesystem::path scratch = testing::TempDir("cli_gz");
  testing::NastranDeckOptions options;
  options.include = false;
  const BuiltDeck built = testing::BuildNastranDeck(testing::LoadCaseMesh(kCase), options);
  const std::filesystem::path plain = testing::WriteBuiltDeck(built, scratch);
  ASSERT_EQ(std::system(("gzip -k " + Q(plain)).c_str()), 0);
  const std::filesystem::path gz = plain.string() + ".gz";
  const CliResult r = RunCli("smooth -q --geometry " + Q(testing::CaseGeometry(dir)) + " --mesh " +
                                 Q(gz) + " -o " + Q(scratch / "out.msh"),
                             scratch);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  absl::StatusOr<ShellMesh> out = ReadMeshFile(scratch / "out.msh");
  ASSERT_TRUE(out.ok()) << out.status();
  auto d = deck::ReadDeckFile(plain);
  ASSERT_TRUE(d.ok()) << d.status();
  ASSERT_EQ(out->NumElements(), static_cast<int32_t>(d->shells.size()));
  for (int32_t e = 0; e < out->NumElements(); ++e) {
    EXPECT_EQ(out->element_face[e], d->shells[e].part) << "element " << out->element_tags[e];
  }
  std::filesystem::remove_all(scratch);
}

}  // namespace
}  // namespace shellsmooth
