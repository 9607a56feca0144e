// Nastran decks: whole-file reading, byte-identical write-back, moved GRIDs only, connection
// nodes, coordinate systems, includes, bad input; checked against our own strict re-read and
// against gmsh and meshio as independent readers.
#include "core/deck/nastran_deck.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>

#include "core/deck/deck_mesh.h"
#include "core/deck/number_format.h"
#include "tests/io_decks/deck_checks.h"

namespace shellsmooth::testing {
namespace {

using deck::Deck;
using deck::DeckFormat;

TEST(NastranDeck, ReadsTheWholeBuiltDeck) {
  const ShellMesh mesh = LoadCaseMesh("smoke_bent_strip");
  const BuiltDeck built = BuildNastranDeck(mesh);
  absl::StatusOr<Deck> d = ReadBuilt(built, DeckFormat::kNastran);
  ASSERT_TRUE(d.ok()) << d.status();
  EXPECT_EQ(d->files.size(), 4u);  // deck.bdf, case.inc, inc/grids.bdf, inc/elements.bdf
  EXPECT_EQ(static_cast<int64_t>(d->shells.size()), built.shells);
  // Every GRID of the mesh plus the three spider centres.
  EXPECT_EQ(d->nodes.size(), mesh.node_tags.size() + 3);
  EXPECT_TRUE(d->warnings.empty()) << d->warnings.front();
  EXPECT_EQ(d->card_counts.at("FOOBAR"), 1);
  EXPECT_EQ(d->card_counts.at("GRID"), static_cast<int64_t>(mesh.node_tags.size() + 3));
  // Node positions: what the deck says (written at field precision), the cylindrical ones
  // converted back to basic.
  const double scale = 1e-4;
  for (int32_t i = 0; i < mesh.NumNodes(); ++i) {
    const int32_t n = d->NodeIndex(mesh.node_tags[i]);
    ASSERT_GE(n, 0);
    EXPECT_LT((d->nodes[n].xyz - mesh.xyz[i]).norm(), scale * std::max(1.0, mesh.xyz[i].norm()))
        << "GRID " << mesh.node_tags[i];
  }
  // The shell mesh: corners, element ids and PIDs as in the case.
  absl::StatusOr<deck::DeckMesh> dm = deck::BuildDeckMesh(*d);
  ASSERT_TRUE(dm.ok()) << dm.status();
  EXPECT_EQ(dm->mesh.NumNodes(), mesh.NumNodes());
  ASSERT_EQ(dm->mesh.NumElements(), mesh.NumElements());
  for (int32_t e = 0; e < mesh.NumElements(); ++e) {
    EXPECT_EQ(dm->mesh.element_tags[e], mesh.element_tags[e]);
    EXPECT_EQ(dm->mesh.element_face[e], mesh.element_face[e]);
    for (int k = 0; k < 4; ++k) {
      const int32_t a = mesh.element_nodes[e][k], b = dm->mesh.element_nodes[e][k];
      ASSERT_EQ(a < 0, b < 0);
      if (a >= 0) {
        EXPECT_EQ(mesh.node_tags[a], dm->mesh.node_tags[b]);
      }
    }
  }
}

TEST(NastranDeck, ReportsConnectionNodesWithTheirCards) {
  const ShellMesh mesh = LoadCaseMesh("smoke_bent_strip");
  const BuiltDeck built = BuildNastranDeck(mesh);
  absl::StatusOr<Deck> d = ReadBuilt(built, DeckFormat::kNastran);
  ASSERT_TRUE(d.ok()) << d.status();
  EXPECT_EQ(ConnectionMap(*d), built.connection);
  absl::StatusOr<deck::DeckMesh> dm = deck::BuildDeckMesh(*d);
  ASSERT_TRUE(dm.ok()) << dm.status();
  int32_t in_mesh = 0;
  for (const auto& [id, reasons] : built.connection) {
    const int32_t n = d->NodeIndex(id);
    if (dm->mesh_nodes[n] >= 0) {
      ++in_mesh;
      EXPECT_TRUE(dm->connection[dm->mesh_nodes[n]]) << id;
    }
  }
  EXPECT_EQ(dm->connection_count, in_mesh);
}

TEST(NastranDeck, RoundTripWithoutMovesIsByteIdentical) {
  for (const char* name : {"smoke_bent_strip", "plate_hole_annuli"}) {
    const ShellMesh mesh = LoadCaseMesh(name);
    for (bool include : {false, true}) {
      NastranDeckOptions options;
      options.include = include;
      const BuiltDeck built = BuildNastranDeck(mesh, options);
      absl::StatusOr<Deck> d = ReadBuilt(built, DeckFormat::kNastran);
      ASSERT_TRUE(d.ok()) << d.status();
      ExpectIdentical(*d);
      // Setting the positions read changes nothing either.
      for (int32_t n = 0; n < static_cast<int32_t>(d->nodes.size()); ++n) {
        d->SetNodePosition(n, d->nodes[n].xyz);
      }
      ExpectIdentical(*d);
    }
  }
}

// The GRID id a changed line belongs to: field 2 of the line, or of the GRID* line above it.
int64_t GridIdOfLine(const std::vector<std::string>& lines, int64_t number) {
  std::string line = lines[number - 1];
  if (line.rfind("GRID", 0) != 0 && number >= 2 && lines[number - 2].rfind("GRID*", 0) == 0) {
    line = lines[number - 2];
  }
  if (line.rfind("GRID", 0) != 0) return -1;
  if (line.find(',') != std::string::npos) return std::stoll(line.substr(5));
  std::string expanded;
  for (char c : line) {
    if (c == '\t') {
      do expanded.push_back(' ');
      while (expanded.size() % 8 != 0);
    } else {
      expanded.push_back(c);
    }
  }
  const bool large = line.rfind("GRID*", 0) == 0;
  return std::stoll(expanded.substr(8, large ? 16 : 8));
}

TEST(NastranDeck, MovedNodesChangeOnlyTheirGridLines) {
  const ShellMesh mesh = LoadCaseMesh("smoke_bent_strip");
  const BuiltDeck built = BuildNastranDeck(mesh);
  absl::StatusOr<Deck> d = ReadBuilt(built, DeckFormat::kNastran);
  ASSERT_TRUE(d.ok()) << d.status();
  absl::StatusOr<deck::DeckMesh> dm = deck::BuildDeckMesh(*d);
  ASSERT_TRUE(dm.ok()) << dm.status();
  const std::vector<int32_t> moved = MoveSome(*d, *dm, 3, Vec3(0.0123, -0.0456, 0.00789));
  ASSERT_GT(moved.size(), 10u);
  std::set<int64_t> moved_ids;
  for (int32_t n : moved) moved_ids.insert(d->nodes[n].id);
  std::set<int64_t> changed_ids;
  for (const auto& [file, numbers] : ChangedLines(*d)) {
    const std::vector<std::string> lines = Lines(d->files[file].content);
    for (int64_t number : numbers) {
      const int64_t id = GridIdOfLine(lines, number);
      EXPECT_TRUE(moved_ids.count(id))
          << d->files[file].name << ":" << number << " changed: " << lines[number - 1];
      changed_ids.insert(id);
    }
  }
  EXPECT_EQ(changed_ids, moved_ids);

  // Strict re-read of what was written: moved nodes where they were put (to the precision of
  // their field), every other node and every card as before.
  BuiltDeck written = built;
  for (int32_t f = 0; f < static_cast<int32_t>(d->files.size()); ++f) {
    absl::StatusOr<std::string> text = deck::RenderDeckFile(*d, f);
    ASSERT_TRUE(text.ok());
    const std::string name = f == 0 ? built.main_name : d->files[f].name;
    written.files[name] = *text;
  }
  absl::StatusOr<Deck> back = ReadBuilt(written, DeckFormat::kNastran);
  ASSERT_TRUE(back.ok()) << back.status();
  ASSERT_EQ(back->nodes.size(), d->nodes.size());
  for (size_t n = 0; n < d->nodes.size(); ++n) {
    const deck::DeckNode& a = d->nodes[n];
    const deck::DeckNode& b = back->nodes[n];
    ASSERT_EQ(a.id, b.id);
    EXPECT_EQ(a.system_id, b.system_id);
    EXPECT_EQ(a.fields[0].free, b.fields[0].free);
    EXPECT_EQ(a.fields[0].width, b.fields[0].width);  // same field format
    if (a.moved) {
      EXPECT_LT((b.xyz - a.new_xyz).norm(), 1e-4 * std::max(1.0, a.new_xyz.norm()))
          << "GRID " << a.id;
      EXPECT_GT((b.xyz - a.xyz).norm(), 0.01) << "GRID " << a.id << " did not move";
    } else {
      EXPECT_EQ(b.xyz, a.xyz) << "GRID " << a.id;
    }
  }
  EXPECT_EQ(back->shells.size(), d->shells.size());
  EXPECT_EQ(ConnectionMap(*back), ConnectionMap(*d));
}

TEST(NastranDeck, WritesEveryFileOfTheDeck) {
  const ShellMesh mesh = LoadCaseMesh("smoke_bent_strip");
  const BuiltDeck built = BuildNastranDeck(mesh);
  const std::filesystem::path in = TempDir("nastran_in"), out = TempDir("nastran_out");
  const std::filesystem::path main = WriteBuiltDeck(built, in);
  absl::StatusOr<Deck> d = deck::ReadDeckFile(main);
  ASSERT_TRUE(d.ok()) << d.status();
  absl::StatusOr<deck::DeckMesh> dm = deck::BuildDeckMesh(*d);
  ASSERT_TRUE(dm.ok());
  MoveSome(*d, *dm, 2, Vec3(0.01, 0.02, 0.03));
  ASSERT_TRUE(deck::WriteDeck(*d, out / "smoothed.bdf").ok());
  for (const char* name : {"case.inc", "inc/grids.bdf", "inc/elements.bdf"}) {
    EXPECT_TRUE(std::filesystem::exists(out / name)) << name;
  }
  // Writing over the input folder would replace included files that hold moved nodes.
  absl::Status over = deck::WriteDeck(*d, in / "smoothed.bdf");
  EXPECT_FALSE(over.ok());
  EXPECT_NE(std::string(over.message()).find("over itself"), std::string::npos) << over;
  EXPECT_FALSE(std::filesystem::exists(in / "smoothed.bdf"));
  absl::StatusOr<Deck> back = deck::ReadDeckFile(out / "smoothed.bdf");
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_EQ(back->nodes.size(), d->nodes.size());
  std::filesystem::remove_all(in);
  std::filesystem::remove_all(out);
}

TEST(NastranDeck, CylindricalGridsAreWrittenBackInTheirSystem) {
  const ShellMesh mesh = LoadCaseMesh("smoke_bent_strip");
  const BuiltDeck built = BuildNastranDeck(mesh);
  absl::StatusOr<Deck> d = ReadBuilt(built, DeckFormat::kNastran);
  ASSERT_TRUE(d.ok()) << d.status();
  int checked = 0;
  for (int32_t n = 0; n < static_cast<int32_t>(d->nodes.size()); ++n) {
    deck::DeckNode& node = d->nodes[n];
    if (node.system_id != 5) continue;
    const Vec3 target = node.xyz + Vec3(0.05, 0.05, 0.0);
    d->SetNodePosition(n, target);
    ++checked;
  }
  ASSERT_GT(checked, 5);
  absl::StatusOr<std::string> text = deck::RenderDeckFile(*d, 0);
  ASSERT_TRUE(text.ok());
  BuiltDeck written = built;
  for (int32_t f = 0; f < static_cast<int32_t>(d->files.size()); ++f) {
    written.files[f == 0 ? built.main_name : d->files[f].name] = *deck::RenderDeckFile(*d, f);
  }
  absl::StatusOr<Deck> back = ReadBuilt(written, DeckFormat::kNastran);
  ASSERT_TRUE(back.ok()) << back.status();
  for (size_t n = 0; n < d->nodes.size(); ++n) {
    if (d->nodes[n].system_id != 5) continue;
    EXPECT_EQ(back->nodes[n].system_id, 5);
    EXPECT_LT((back->nodes[n].xyz - d->nodes[n].new_xyz).norm(), 1e-3);
    // Written as R, theta, z: R is the distance from the z axis.
    EXPECT_NEAR(back->nodes[n].written.x(),
                std::hypot(back->nodes[n].xyz.x(), back->nodes[n].xyz.y()), 1e-9);
  }
}

TEST(NastranDeck, UnresolvedSystemsKeepTheirNodesFixed) {
  const std::string deck_text =
      "BEGIN BULK\n"
      "GRID    1       9       1.0     0.0     0.0\n"
      "GRID    2               1.0     1.0     0.0\n"
      "GRID    3               0.0     1.0     0.0\n"
      "CTRIA3  1       1       1       2       3\n"
      "ENDDATA\n";
  absl::StatusOr<Deck> d = deck::ReadNastranDeck(deck_text, "cp.bdf", nullptr);
  ASSERT_TRUE(d.ok()) << d.status();
  EXPECT_FALSE(d->nodes[0].resolved);
  ASSERT_FALSE(d->warnings.empty());
  EXPECT_NE(d->warnings[0].find("coordinate system 9"), std::string::npos) << d->warnings[0];
  const auto connection = deck::ConnectionNodes(*d);
  ASSERT_EQ(connection.size(), 1u);
  EXPECT_EQ(connection[0].reasons, std::vector<std::string>{"unresolved coordinate system"});
  absl::StatusOr<deck::DeckMesh> dm = deck::BuildDeckMesh(*d);
  ASSERT_TRUE(dm.ok());
  std::vector<Vec3> positions = dm->mesh.xyz;
  positions[0] += Vec3(0.1, 0, 0);
  EXPECT_FALSE(deck::ApplyMeshPositions(*dm, positions, *d).ok());
}

TEST(NastranDeck, CordChainsAndCord1AreResolved) {
  // CORD2R 2: origin (10, 0, 0), rotated 90 degrees about z; CORD2R 3 defined in system 2;
  // CORD1R 4 defined by grids 1, 2, 3 (in basic).
  const std::string deck_text =
      "BEGIN BULK\n"
      "CORD2R  2       0       10.     0.      0.      10.     0.      1.      +\n"
      "+       10.     1.      0.\n"
      "CORD2R,3,2,1.,0.,0.,1.,0.,1.,+\n"
      "+,2.,0.,0.\n"
      "CORD1R  4       1       3       2\n"
      "GRID    1               0.0     0.0     0.0\n"
      "GRID    2               1.0     0.0     0.0\n"
      "GRID    3               0.0     0.0     1.0\n"
      "GRID    4       2       1.0     0.0     0.0\n"
      "GRID    5       3       1.0     0.0     0.0\n"
      "GRID    6       4       0.0     0.0     1.0\n"
      "CQUAD4  1       1       4       5       6       2\n"
      "CTRIA3  2       1       1       2       3\n";
  absl::StatusOr<Deck> d = deck::ReadNastranDeck(deck_text, "cord.bdf", nullptr);
  ASSERT_TRUE(d.ok()) << d.status();
  EXPECT_TRUE(d->warnings.empty()) << d->warnings.front();
  // System 2: x axis along basic y. GRID 4 at local (1, 0, 0) -> basic (10, 1, 0).
  EXPECT_LT((d->nodes[3].xyz - Vec3(10, 1, 0)).norm(), 1e-12);
  // System 3: origin at system-2 point (1,0,0) = basic (10,1,0), x axis along system-2 x
  // (basic y). GRID 5 local (1,0,0) -> basic (10, 2, 0).
  EXPECT_LT((d->nodes[4].xyz - Vec3(10, 2, 0)).norm(), 1e-12);
  // CORD1R 4: origin grid 1, z towards grid 3, x-z plane through grid 2: basic axes.
  EXPECT_LT((d->nodes[5].xyz - Vec3(0, 0, 1)).norm(), 1e-12);
  // The grids that define CORD1R 4 are connection nodes.
  const auto connection = ConnectionMap(*d);
  EXPECT_TRUE(connection.at(1).count("CORD1R"));
  EXPECT_TRUE(connection.at(3).count("CORD1R"));
}

TEST(NastranDeck, GrdsetGivesBlankCpItsDefault) {
  // GRDSET after the GRIDs still applies; an explicit CP 0 stays basic.
  const std::string text =
      "BEGIN BULK\n"
      "GRID    1               2.0     90.0    0.0\n"
      "GRID    2       0       2.0     90.0    0.0\n"
      "GRID    3               2.0     0.0     1.0\n"
      "CTRIA3  1       1       1       2       3\n"
      "CORD2C  7       0       0.      0.      0.      0.      0.      1.      +\n"
      "+       1.      0.      0.\n"
      "GRDSET          7\n";
  absl::StatusOr<Deck> d = deck::ReadNastranDeck(text, "grdset.bdf", nullptr);
  ASSERT_TRUE(d.ok()) << d.status();
  EXPECT_EQ(d->nodes[0].system_id, 7);
  EXPECT_LT((d->nodes[0].xyz - Vec3(0, 2, 0)).norm(), 1e-12);
  EXPECT_EQ(d->nodes[1].system_id, 0);
  EXPECT_EQ(d->nodes[1].xyz, Vec3(2, 90, 0));
  EXPECT_LT((d->nodes[2].xyz - Vec3(2, 0, 1)).norm(), 1e-12);
  // Moved, GRID 1 is written back in system 7 (R, theta, z) with its CP field still blank; theta
  // is unchanged and keeps its text.
  d->SetNodePosition(0, Vec3(0, 3, 0));
  absl::StatusOr<std::string> out = deck::RenderDeckFile(*d, 0);
  ASSERT_TRUE(out.ok());
  EXPECT_NE(out->find("GRID    1               3.      90.0    0.0\n"), std::string::npos) << *out;
}

TEST(NastranDeck, SecondOrderShellsAndMidsideNodes) {
  const std::string deck_text =
      "GRID,1,,0.,0.,0.\nGRID,2,,2.,0.,0.\nGRID,3,,2.,2.,0.\nGRID,4,,0.,2.,0.\n"
      "GRID,5,,1.,0.,0.\nGRID,6,,2.,1.,0.\nGRID,7,,1.,2.,0.\nGRID,8,,0.,1.,0.\n"
      "GRID,9,,3.,1.,0.\nGRID,10,,2.5,0.5,0.\nGRID,11,,2.5,1.5,0.\n"
      "CQUAD8,1,1,1,2,3,4,5,6,+\n+,7,8\n"
      "CTRIA6,2,1,2,9,3,10,11,6\n";
  absl::StatusOr<Deck> d = deck::ReadNastranDeck(deck_text, "quad8.bdf", nullptr);
  ASSERT_TRUE(d.ok()) << d.status();
  absl::StatusOr<deck::DeckMesh> dm = deck::BuildDeckMesh(*d);
  ASSERT_TRUE(dm.ok()) << dm.status();
  EXPECT_EQ(dm->mesh.NumNodes(), 5);  // corners only
  EXPECT_EQ(dm->mesh.NumElements(), 2);
  EXPECT_TRUE(dm->mesh.IsQuad(0));
  EXPECT_FALSE(dm->mesh.IsQuad(1));
  // Move corner 3 (shared); midside nodes 6 (edge 2-3, in both elements), 7 (3-4) and 11 (3-9)
  // follow, projected onto z = 0.5 by the callback; 5, 8 and 10 stay.
  const int32_t n3 = d->NodeIndex(3);
  d->SetNodePosition(n3, Vec3(2.2, 2.4, 0.0));
  int calls = 0;
  const int64_t moved = deck::PlaceMidsideNodes(*d, [&](const Vec3& p, int32_t) {
    ++calls;
    return Vec3(p.x(), p.y(), 0.5);
  });
  EXPECT_EQ(moved, 3);
  EXPECT_EQ(calls, 3);
  EXPECT_LT((d->nodes[d->NodeIndex(6)].new_xyz - Vec3(2.1, 1.2, 0.5)).norm(), 1e-12);
  EXPECT_LT((d->nodes[d->NodeIndex(7)].new_xyz - Vec3(1.1, 2.2, 0.5)).norm(), 1e-12);
  EXPECT_LT((d->nodes[d->NodeIndex(11)].new_xyz - Vec3(2.6, 1.7, 0.5)).norm(), 1e-12);
  for (int64_t id : {5, 8, 10}) EXPECT_FALSE(d->nodes[d->NodeIndex(id)].moved) << id;
}

TEST(NastranDeck, TabbedCardsOverSeveralLines) {
  // A two-line card, then a three-line tabbed CQUAD8: every line keeps its own expansion.
  const std::string text =
      "GRID,1,,0.,0.,0.\nGRID,2,,2.,0.,0.\nGRID,3,,2.,2.,0.\nGRID,4,,0.,2.,0.\n"
      "GRID,5,,1.,0.,0.\nGRID,6,,2.,1.,0.\nGRID,7,,1.,2.,0.\nGRID,8,,0.,1.,0.\n"
      "PSHELL\t1\t1\t1.0\n+\t2\n"
      "CQUAD8\t10\t1\t1\t2\t3\t4\t5\t6\n\t7\t8\t1.0\t1.0\n\t\t\t\n"
      "GRID\t9\t\t1.5\t1.5\t0.\nCTRIA3\t11\t1\t3\t9\t7\n";
  absl::StatusOr<Deck> d = deck::ReadNastranDeck(text, "tabs.bdf", nullptr);
  ASSERT_TRUE(d.ok()) << d.status();
  ASSERT_EQ(d->shells.size(), 2u);
  std::vector<int64_t> ids;
  for (int32_t n : d->shells[0].nodes) ids.push_back(n < 0 ? 0 : d->nodes[n].id);
  EXPECT_EQ(ids, (std::vector<int64_t>{1, 2, 3, 4, 5, 6, 7, 8}));
  // The tabbed GRID is rewritten with its tabs expanded, in the same columns.
  d->SetNodePosition(d->NodeIndex(9), Vec3(1.25, 1.5, 0.0));
  absl::StatusOr<std::string> out = deck::RenderDeckFile(*d, 0);
  ASSERT_TRUE(out.ok());
  EXPECT_NE(out->find("GRID    9               1.25    1.5     0.\n"), std::string::npos) << *out;
}

TEST(NastranDeck, LargeGridWithoutContinuationGetsOne) {
  const std::string deck_text =
      "GRID*                  1                             1.0             2.0\n"
      "GRID,2,,3.,0.,0.\nGRID,3,,0.,3.,0.\nCTRIA3,1,1,1,2,3\n";
  absl::StatusOr<Deck> d = deck::ReadNastranDeck(deck_text, "large.bdf", nullptr);
  ASSERT_TRUE(d.ok()) << d.status();
  d->SetNodePosition(0, Vec3(1.0, 2.0, 0.25));
  absl::StatusOr<std::string> text = deck::RenderDeckFile(*d, 0);
  ASSERT_TRUE(text.ok());
  const std::vector<std::string> lines = Lines(*text);
  ASSERT_EQ(lines.size(), 5u);
  EXPECT_EQ(lines[0], Lines(deck_text)[0]);
  EXPECT_EQ(lines[1], "*       " + std::string(13, ' ') + ".25");
  absl::StatusOr<Deck> back = deck::ReadNastranDeck(*text, "large.bdf", nullptr);
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_EQ(back->nodes[0].xyz, Vec3(1.0, 2.0, 0.25));
}

TEST(NastranDeck, IncludeNeedsAResolver) {
  const ShellMesh mesh = LoadCaseMesh("smoke_bent_strip");
  const BuiltDeck built = BuildNastranDeck(mesh);
  absl::StatusOr<Deck> d =
      deck::ReadNastranDeck(built.files.at(built.main_name), "upload", nullptr);
  ASSERT_FALSE(d.ok());
  EXPECT_NE(std::string(d.status().message()).find("upload:"), std::string::npos);
  EXPECT_NE(std::string(d.status().message()).find("INCLUDE 'case.inc'"), std::string::npos)
      << d.status();
  // A resolver that lacks one of the files names it.
  absl::flat_hash_map<std::string, std::string> partial{{"case.inc", built.files.at("case.inc")}};
  const deck::FileResolver resolver = deck::MapFileResolver(partial);
  d = deck::ReadNastranDeck(built.files.at(built.main_name), "upload", &resolver);
  ASSERT_FALSE(d.ok());
  EXPECT_NE(std::string(d.status().message()).find("inc/grids.bdf"), std::string::npos)
      << d.status();
}

struct BadDeck {
  const char* what;
  const char* text;
  const char* message;  // expected in the error
};

TEST(NastranDeck, BadInputIsAnErrorNamingFileLineAndCard) {
  const std::string ok_tail = "GRID,2,,1.,0.,0.\nGRID,3,,0.,1.,0.\n";
  const BadDeck cases[] = {
      {"bad coordinate", "GRID    1               1.0x    0.0     0.0\n",
       "bad.bdf:1: GRID 1: field X1 '1.0x'"},
      {"real id", "GRID    1.5             1.0     0.0     0.0\n", "bad.bdf:1: GRID 1.5: field ID"},
      {"missing grid", "GRID,1,,0.,0.,0.\nCTRIA3,7,1,1,2,99\n",
       "CTRIA3 7 references undefined GRID 99"},
      {"repeated grid", "GRID,1,,0.,0.,0.\nCQUAD4,7,1,1,2,3,1\n",
       "bad.bdf:2: CQUAD4 7 has a repeated node"},
      {"duplicate grid", "GRID,1,,0.,0.,0.\nGRID,1,,1.,0.,0.\n",
       "bad.bdf:2: GRID 1: duplicate GRID id 1"},
      {"orphan continuation", "+       1       2\n", "bad.bdf:1: continuation line '+'"},
      {"blank corner", "GRID,1,,0.,0.,0.\nCTRIA3,7,1,1,,3\n",
       "bad.bdf:2: CTRIA3 7: field G2 '' is blank"},
      {"no shells", "GRID,1,,0.,0.,0.\nPSHELL,1,1,1.\n", "no shell element"},
      {"long grid", "GRID,1,,0.,0.,0.\n+\n+\n+\n+\n+\n+\n+\n+\n",
       "bad.bdf:9: GRID 1: more than 8 lines"},
  };
  for (const BadDeck& c : cases) {
    absl::StatusOr<Deck> d =
        deck::ReadNastranDeck(std::string(c.text) + ok_tail, "bad.bdf", nullptr);
    ASSERT_FALSE(d.ok()) << c.what;
    EXPECT_EQ(d.status().code(), absl::StatusCode::kInvalidArgument) << c.what;
    EXPECT_NE(std::string(d.status().message()).find(c.message), std::string::npos)
        << c.what << ": " << d.status();
  }
}

TEST(NastranDeck, UnknownCardsAndOddLinesAreKept) {
  const std::string text =
      "$ comment\nFOO     1       2\n+       3\nGRID,1,,0.,0.,0.\nGRID,2,,1.,0.,0.\n"
      "GRID,3,,0.,1.,0.\n12345 not a card\nCTRIA3,1,1,1,2,3\nZAP*    1\n*       2\n";
  absl::StatusOr<Deck> d = deck::ReadNastranDeck(text, "odd.bdf", nullptr);
  ASSERT_TRUE(d.ok()) << d.status();
  EXPECT_EQ(d->card_counts.at("FOO"), 1);
  EXPECT_EQ(d->card_counts.at("ZAP"), 1);
  ASSERT_EQ(d->warnings.size(), 1u);
  EXPECT_NE(d->warnings[0].find("odd.bdf:7"), std::string::npos) << d->warnings[0];
  ExpectIdentical(*d);
}

TEST(NastranDeck, ConnectionCardsNameTheirGrids) {
  std::string text = "BEGIN BULK\n";
  for (int id = 1; id <= 40; ++id) text += "GRID," + std::to_string(id) + ",,0.,0.,0.\n";
  text += "CQUAD4,1,1,1,2,3,4\n";
  text +=
      "MPC,1,5,1,1.,6,2,-1.,+\n+,,7,3,1.\n"  // G1 G2, then G3 on the continuation
      "SPC,1,8,123,0.\n"
      "SPCD,1,9,1,.5\n"
      "SUPORT,10,123\n"
      "RBAR,2,11,12,123456\n"
      "RBE1,3,13,123,,,,,+\n+,UM,14,456\n"
      "RBE3,4,,15,123,1.,123,16,17,+\n+,.5,123,18,UM,19,123\n"
      "CWELD,5,1,20,GRIDID,,,,,+\n+,21,22,23\n"  // GS, then GA1-GA3
      "CWELD,6,1,24,ELEMID,,,,,+\n+,25,26\n"     // GS only: 25, 26 are elements
      "CFAST,7,1,PROP,1,2,27,28,29\n"
      "SET3,1,GRID,30,THRU,31\n"
      "SET3,2,ELEM,32\n"
      "RSPLINE,8,.1,33,34,123,35\n"
      "CBAR,9,1,36,37,38\n"         // G0 = 38 (orientation node)
      "CBAR,10,1,36,37,1.,0.,0.\n"  // orientation vector: no G0
      "CELAS1,11,1,39,1,40,1\n"
      "CHEXA,12,1,1,2,3,4,5,6,+\n+,7,8\n"
      "PLOAD,2,1.,1,2,3\n";
  absl::StatusOr<Deck> d = deck::ReadNastranDeck(text, "cards.bdf", nullptr);
  ASSERT_TRUE(d.ok()) << d.status();
  std::map<int64_t, std::set<std::string>> expected{
      {5, {"MPC", "CHEXA"}},   {6, {"MPC", "CHEXA"}},   {7, {"MPC", "CHEXA"}},
      {8, {"SPC", "CHEXA"}},   {9, {"SPCD"}},           {10, {"SUPORT"}},
      {11, {"RBAR"}},          {12, {"RBAR"}},          {13, {"RBE1"}},
      {14, {"RBE1"}},          {15, {"RBE3"}},          {16, {"RBE3"}},
      {17, {"RBE3"}},          {18, {"RBE3"}},          {19, {"RBE3"}},
      {20, {"CWELD"}},         {21, {"CWELD"}},         {22, {"CWELD"}},
      {23, {"CWELD"}},         {24, {"CWELD"}},         {27, {"CFAST"}},
      {28, {"CFAST"}},         {29, {"CFAST"}},         {30, {"SET3"}},
      {31, {"SET3"}},          {33, {"RSPLINE"}},       {34, {"RSPLINE"}},
      {35, {"RSPLINE"}},       {36, {"CBAR"}},          {37, {"CBAR"}},
      {38, {"CBAR"}},          {39, {"CELAS1"}},        {40, {"CELAS1"}},
      {1, {"CHEXA", "PLOAD"}}, {2, {"CHEXA", "PLOAD"}}, {3, {"CHEXA", "PLOAD"}},
      {4, {"CHEXA"}}};
  EXPECT_EQ(ConnectionMap(*d), expected);
}

// Independent readers: gmsh and meshio read the deck we wrote after moving nodes.
std::string RunPython(const std::string& script, const std::filesystem::path& file) {
  const std::string command = "/usr/bin/python3 " + std::string(SHELLSMOOTH_SOURCE_DIR) +
                              "/tests/io_decks/" + script + " " + file.string() + " 2>&1";
  std::string out;
  FILE* pipe = popen(command.c_str(), "r");
  if (pipe == nullptr) return out;
  char buffer[4096];
  size_t n;
  while ((n = fread(buffer, 1, sizeof(buffer), pipe)) > 0) out.append(buffer, n);
  const int status = pclose(pipe);
  if (status != 0) out = "FAILED(" + std::to_string(status) + "): " + out;
  return out;
}

// "nodes N" then "n id x y z" lines, as printed by read_peer.py.
std::map<int64_t, Vec3> ParsePeerNodes(const std::string& out) {
  std::map<int64_t, Vec3> nodes;
  std::istringstream in(out);
  std::string tag;
  while (in >> tag) {
    if (tag == "n") {
      int64_t id;
      Vec3 p;
      in >> id >> p.x() >> p.y() >> p.z();
      nodes[id] = p;
    }
  }
  return nodes;
}

TEST(NastranDeck, GmshAndMeshioReadTheWrittenDeck) {
  const ShellMesh mesh = LoadCaseMesh("smoke_bent_strip");
  NastranDeckOptions options;
  options.include = false;
  options.cylindrical = false;  // neither peer reads coordinate systems
  options.tabs = false;
  options.large_elements = false;
  const BuiltDeck built = BuildNastranDeck(mesh, options);
  absl::StatusOr<Deck> d = ReadBuilt(built, DeckFormat::kNastran);
  ASSERT_TRUE(d.ok()) << d.status();
  absl::StatusOr<deck::DeckMesh> dm = deck::BuildDeckMesh(*d);
  ASSERT_TRUE(dm.ok());
  MoveSome(*d, *dm, 2, Vec3(0.011, 0.022, -0.033));
  const std::filesystem::path dir = TempDir("nastran_peers");
  ASSERT_TRUE(deck::WriteDeck(*d, dir / "moved.bdf").ok());
  for (const char* peer : {"gmsh", "meshio"}) {
    const std::string out = RunPython(std::string("read_peer.py ") + peer, dir / "moved.bdf");
    if (out.rfind("SKIP", 0) == 0) {
      GTEST_SKIP() << out;
    }
    ASSERT_EQ(out.rfind("FAILED", 0), std::string::npos) << peer << ": " << out;
    const std::map<int64_t, Vec3> nodes = ParsePeerNodes(out);
    // gmsh keeps only the nodes of the elements it reads (the shells); meshio every GRID.
    EXPECT_EQ(nodes.size(), std::string(peer) == "gmsh" ? dm->deck_nodes.size() : d->nodes.size())
        << peer;
    for (const deck::DeckNode& node : d->nodes) {
      if (std::string(peer) == "gmsh" && dm->mesh_nodes[&node - d->nodes.data()] < 0) continue;
      auto it = nodes.find(node.id);
      ASSERT_NE(it, nodes.end()) << peer << " lacks GRID " << node.id;
      const Vec3 expected = node.moved ? node.new_xyz : node.xyz;
      EXPECT_LT((it->second - expected).norm(), 1e-4 * std::max(1.0, expected.norm()))
          << peer << " GRID " << node.id;
    }
    EXPECT_NE(out.find("shells " + std::to_string(d->shells.size())), std::string::npos)
        << peer << ": " << out.substr(0, 200);
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace shellsmooth::testing
