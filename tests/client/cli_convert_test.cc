// `shellsmooth convert` between every mesh format: analysis decks built from a bundled case
// (Nastran with coordinate systems, includes and connection cards; LS-DYNA; Abaqus) converted
// through LS-DYNA, Abaqus, Nastran and MSH keep every shell node's coordinates and every shell;
// what a mesh format cannot carry is named on stderr; bad output names write nothing.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <map>
#include <string>

#include "core/deck/deck_mesh.h"
#include "core/deck/deck_reader.h"
#include "core/io/mesh_files.h"
#include "tests/client/cli_runner.h"
#include "tests/io_decks/other_fixtures.h"

namespace shellsmooth {
namespace {

using testing::CliResult;
using testing::RunCli;

constexpr char kCase[] = "plate_hole_annuli";

std::string Q(const std::filesystem::path& p) { return "'" + p.string() + "'"; }

// The shells of the deck at `path` as a mesh (corners, basic coordinates).
ShellMesh DeckShells(const std::filesystem::path& path) {
  absl::StatusOr<deck::Deck> deck = deck::ReadDeckFile(path);
  EXPECT_TRUE(deck.ok()) << deck.status();
  if (!deck.ok()) return {};
  absl::StatusOr<deck::DeckMesh> mesh = deck::BuildDeckMesh(*deck);
  EXPECT_TRUE(mesh.ok()) << mesh.status();
  return mesh.ok() ? std::move(mesh->mesh) : ShellMesh{};
}

// The same nodes by tag (MSH groups nodes by entity, so the order may differ) with coordinates
// within `tolerance` (model units), the same elements by tag with the same corner tags.
void ExpectSameShells(const ShellMesh& a, const ShellMesh& b, double tolerance,
                      const std::string& what) {
  SCOPED_TRACE(what);
  ASSERT_EQ(a.NumNodes(), b.NumNodes());
  ASSERT_EQ(a.NumElements(), b.NumElements());
  std::map<int64_t, int32_t> b_index;
  for (int32_t v = 0; v < b.NumNodes(); ++v) b_index[b.node_tags[v]] = v;
  double worst = 0.0;
  for (int32_t v = 0; v < a.NumNodes(); ++v) {
    auto it = b_index.find(a.node_tags[v]);
    ASSERT_NE(it, b_index.end()) << "node " << a.node_tags[v];
    worst = std::max(worst, (a.xyz[v] - b.xyz[it->second]).cwiseAbs().maxCoeff());
  }
  EXPECT_LE(worst, tolerance);
  std::map<int64_t, int32_t> b_element;
  for (int32_t e = 0; e < b.NumElements(); ++e) b_element[b.element_tags[e]] = e;
  for (int32_t e = 0; e < a.NumElements(); ++e) {
    auto it = b_element.find(a.element_tags[e]);
    ASSERT_NE(it, b_element.end()) << "element " << a.element_tags[e];
    const int32_t f = it->second;
    ASSERT_EQ(a.NumCorners(e), b.NumCorners(f));
    for (int k = 0; k < a.NumCorners(e); ++k) {
      EXPECT_EQ(a.node_tags[a.element_nodes[e][k]], b.node_tags[b.element_nodes[f][k]]);
    }
  }
}

class CliConvert : public ::testing::Test {
 protected:
  void SetUp() override {
    scratch_ = testing::TempDir("cli_convert");
    mesh_ = testing::LoadCaseMesh(kCase);
  }
  void TearDown() override { std::filesystem::remove_all(scratch_); }
  CliResult Convert(const std::filesystem::path& in, const std::filesystem::path& out) {
    return RunCli("convert " + Q(in) + " " + Q(out), scratch_);
  }
  std::filesystem::path scratch_;
  ShellMesh mesh_;
};

TEST_F(CliConvert, EveryDeckFormatThroughEveryOther) {
  const std::filesystem::path bdf =
      testing::WriteBuiltDeck(testing::BuildNastranDeck(mesh_), scratch_ / "nastran");
  const ShellMesh reference = DeckShells(bdf);
  ASSERT_GT(reference.NumElements(), 0);
  // Nastran deck (includes, coordinate systems, SPC1, RBE2, ...) -> LS-DYNA: the shells only,
  // and stderr names what stays behind.
  const CliResult to_k = Convert(bdf, scratch_ / "a.k");
  ASSERT_EQ(to_k.exit_code, 0) << to_k.err;
  EXPECT_NE(to_k.err.find("only the mesh part is converted"), std::string::npos) << to_k.err;
  EXPECT_NE(to_k.err.find("SPC1"), std::string::npos) << to_k.err;
  EXPECT_NE(to_k.err.find("RBE2"), std::string::npos) << to_k.err;
  ExpectSameShells(reference, DeckShells(scratch_ / "a.k"), 1e-12, "LS-DYNA");
  // LS-DYNA -> Abaqus -> Nastran -> MSH: pure meshes, nothing is left behind.
  const CliResult to_inp = Convert(scratch_ / "a.k", scratch_ / "b.inp");
  ASSERT_EQ(to_inp.exit_code, 0) << to_inp.err;
  EXPECT_EQ(to_inp.err.find("not carried over"), std::string::npos) << to_inp.err;
  ExpectSameShells(reference, DeckShells(scratch_ / "b.inp"), 1e-12, "Abaqus");
  const CliResult to_bdf = Convert(scratch_ / "b.inp", scratch_ / "c.bdf.gz");
  ASSERT_EQ(to_bdf.exit_code, 0) << to_bdf.err;
  ExpectSameShells(reference, DeckShells(scratch_ / "c.bdf.gz"), 1e-12, "Nastran");
  const CliResult to_msh = Convert(scratch_ / "c.bdf.gz", scratch_ / "d.msh");
  ASSERT_EQ(to_msh.exit_code, 0) << to_msh.err;
  absl::StatusOr<ShellMesh> msh = ReadMeshFile(scratch_ / "d.msh");
  ASSERT_TRUE(msh.ok()) << msh.status();
  ExpectSameShells(reference, *msh, 1e-12, "MSH");
  // The quality command reads the LS-DYNA and Abaqus meshes too.
  for (const char* name : {"a.k", "b.inp"}) {
    const CliResult q = RunCli("quality " + Q(scratch_ / name) + " --json", scratch_);
    EXPECT_EQ(q.exit_code, 0) << name << ": " << q.err;
  }
}

TEST_F(CliConvert, LsDynaAndAbaqusDecksConvertTheirShells) {
  for (const testing::BuiltDeck& built :
       {testing::BuildLsDynaDeck(mesh_), testing::BuildAbaqusDeck(mesh_)}) {
    SCOPED_TRACE(built.main_name);
    const std::filesystem::path in = testing::WriteBuiltDeck(built, scratch_ / built.main_name);
    const ShellMesh reference = DeckShells(in);
    for (const char* out : {"x.bdf", "x.k", "x.inp", "x.msh"}) {
      const std::filesystem::path path = scratch_ / (built.main_name + "." + out);
      const CliResult r = Convert(in, path);
      ASSERT_EQ(r.exit_code, 0) << r.err;
      EXPECT_NE(r.err.find("not carried over"), std::string::npos) << r.err;
      if (std::string(out) == "x.msh") {
        absl::StatusOr<ShellMesh> back = ReadMeshFile(path);
        ASSERT_TRUE(back.ok()) << back.status();
        ExpectSameShells(reference, *back, 1e-12, out);
      } else {
        ExpectSameShells(reference, DeckShells(path), 1e-12, out);
      }
    }
  }
}

TEST_F(CliConvert, UnknownOutputFormatIsBadInputAndWritesNothing) {
  const std::filesystem::path in = testing::CaseMesh(testing::CaseDir(kCase));
  const CliResult r = Convert(in, scratch_ / "out.stl");
  EXPECT_EQ(r.exit_code, 3) << r.err;
  EXPECT_NE(r.err.find("unknown mesh format '.stl'"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(scratch_ / "out.stl"));
}

}  // namespace
}  // namespace shellsmooth
