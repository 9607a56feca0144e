// Abaqus input files: nodes, shells, sets (GENERATE, nested, element sets, surfaces), includes,
// parts, connection nodes, byte-identical write back, moved nodes only, bad input, meshio.
#include "core/deck/abaqus_deck.h"

#include <gtest/gtest.h>

#include <cstdio>

#include "tests/io_decks/other_checks.h"

namespace shellsmooth::testing {
namespace {

using deck::DeckFormat;

TEST(AbaqusDeck, ReadsTheWholeBuiltDeck) {
  const ShellMesh mesh = LoadCaseMesh("smoke_bent_strip");
  CheckReadsBuiltDeck(mesh, BuildAbaqusDeck(mesh), DeckFormat::kAbaqus, 2);
}

TEST(AbaqusDeck, RoundTripsAndMovesOnlyNodeLines) {
  for (const char* name : {"smoke_bent_strip", "plate_hole_annuli"}) {
    const ShellMesh mesh = LoadCaseMesh(name);
    for (bool include : {false, true}) {
      OtherDeckOptions options;
      options.include = include;
      CheckRoundTrips(BuildAbaqusDeck(mesh, options), DeckFormat::kAbaqus);
    }
  }
}

TEST(AbaqusDeck, PartsNumberTheirNodesApart) {
  const std::string text =
      "*PART, NAME=A\n*NODE\n1, 0., 0., 0.\n2, 1., 0., 0.\n3, 0., 1., 0.\n"
      "*ELEMENT, TYPE=S3, ELSET=SA\n1, 1, 2, 3\n*NSET, NSET=FIX\n1\n*END PART\n"
      "*PART, NAME=B\n*NODE\n1, 5., 0., 0.\n2, 6., 0., 0.\n3, 5., 1., 0.\n4, 6., 1., 0.\n"
      "*ELEMENT, TYPE=S4R\n1, 1, 2, 4, 3\n*END PART\n"
      "*ASSEMBLY, NAME=ASM\n*INSTANCE, NAME=A-1, PART=A\n*END INSTANCE\n"
      "*INSTANCE, NAME=B-1, PART=B\n*END INSTANCE\n"
      "*ELEMENT, TYPE=CONN3D2, ELSET=WIRE\n9, A-1.3, B-1.1\n*END ASSEMBLY\n"
      "*BOUNDARY\nA-1.FIX, ENCASTRE\nB-1.4, 1, 3\n";
  absl::StatusOr<deck::Deck> d = deck::ReadAbaqusDeck(text, "parts.inp", nullptr);
  ASSERT_TRUE(d.ok()) << d.status();
  EXPECT_EQ(d->nodes.size(), 7u);
  std::map<std::string, std::vector<std::string>> connection;
  for (const deck::ConnectionNode& c : deck::ConnectionNodes(*d)) {
    connection[d->NodeLabel(c.node)] = c.reasons;
  }
  const std::map<std::string, std::vector<std::string>> expected{{"A.1", {"*BOUNDARY"}},
                                                                 {"A.3", {"*ELEMENT TYPE=CONN3D2"}},
                                                                 {"B.1", {"*ELEMENT TYPE=CONN3D2"}},
                                                                 {"B.4", {"*BOUNDARY"}}};
  EXPECT_EQ(connection, expected);
  absl::StatusOr<deck::DeckMesh> dm = deck::BuildDeckMesh(*d);
  ASSERT_FALSE(dm.ok());  // node ids repeat across the parts
  EXPECT_NE(std::string(dm.status().message()).find("node id"), std::string::npos) << dm.status();
}

TEST(AbaqusDeck, CylindricalNodesAndSecondOrderShells) {
  const std::string text =
      "*NODE, SYSTEM=C\n1, 1., 0., 0.\n2, 1., 90., 0.\n3, 1., 90., 1.\n4, 1., 0., 1.\n"
      "*NODE\n5, 0.7, 0.7, 0.\n6, 0., 1., 0.5\n7, 0.7, 0.7, 1.\n8, 1., 0., 0.5\n"
      "*ELEMENT, TYPE=S8R\n1, 1, 2, 3, 4, 5, 6, 7, 8\n";
  absl::StatusOr<deck::Deck> d = deck::ReadAbaqusDeck(text, "cyl.inp", nullptr);
  ASSERT_TRUE(d.ok()) << d.status();
  EXPECT_LT((d->nodes[1].xyz - Vec3(0, 1, 0)).norm(), 1e-12);
  EXPECT_EQ(d->shells[0].kind, deck::ShellKind::kQuad8);
  d->SetNodePosition(1, Vec3(0.0, 2.0, 0.0));
  absl::StatusOr<std::string> out = deck::RenderDeckFile(*d, 0);
  ASSERT_TRUE(out.ok());
  EXPECT_NE(out->find("2, 2., 90., 0.\n"), std::string::npos) << *out;
  EXPECT_EQ(deck::PlaceMidsideNodes(*d, nullptr), 2);  // nodes 5 (1-2) and 6 (2-3)
}

TEST(AbaqusDeck, IncludeNeedsAResolverAndBadInputNamesTheLine) {
  const ShellMesh mesh = LoadCaseMesh("smoke_bent_strip");
  const BuiltDeck built = BuildAbaqusDeck(mesh);
  absl::StatusOr<deck::Deck> d =
      deck::ReadAbaqusDeck(built.files.at("deck.inp"), "upload", nullptr);
  ASSERT_FALSE(d.ok());
  EXPECT_NE(std::string(d.status().message()).find("INPUT='mesh/nodes.inp'"), std::string::npos)
      << d.status();
  const std::string nodes = "*NODE\n1, 0., 0., 0.\n2, 1., 0., 0.\n3, 0., 1., 0.\n";
  const struct {
    std::string text;
    std::string message;
  } cases[] = {
      {"*NODE\n1, 0., zero, 0.\n", "bad.inp:2: *NODE: node 1: coordinate 2 'zero'"},
      {nodes + "*ELEMENT, TYPE=S3\n1, 1, 2\n",
       "bad.inp:6: *ELEMENT: TYPE=S3 element 1 has 2 nodes, 3 expected"},
      {nodes + "*ELEMENT, TYPE=S4R\n1, 1, 2, 3, 9\n", "element 1 references undefined node 9"},
      {nodes + "*ELEMENT, TYPE=S3\n1, 1, x, 3\n", "bad.inp:6: *ELEMENT: TYPE=S3: 'x'"},
      {nodes + "*ELEMENT\n1, 1, 2, 3\n", "bad.inp:5: *ELEMENT: TYPE= is missing"},
      {nodes + "*NSET, NSET=A, GENERATE\n1, 1000000000, 2\n",
       "bad.inp:6: *NSET: GENERATE 1, 1000000000, 2: stepped ranges expand"},
  };
  for (const auto& c : cases) {
    d = deck::ReadAbaqusDeck(c.text, "bad.inp", nullptr);
    ASSERT_FALSE(d.ok()) << c.text;
    EXPECT_NE(std::string(d.status().message()).find(c.message), std::string::npos) << d.status();
  }
}

TEST(AbaqusDeck, MeshioReadsTheWrittenDeck) {
  const ShellMesh mesh = LoadCaseMesh("smoke_bent_strip");
  OtherDeckOptions options;
  options.include = false;
  options.peer_friendly = true;
  const BuiltDeck built = BuildAbaqusDeck(mesh, options);
  absl::StatusOr<deck::Deck> d = ReadBuilt(built, DeckFormat::kAbaqus);
  ASSERT_TRUE(d.ok()) << d.status();
  absl::StatusOr<deck::DeckMesh> dm = deck::BuildDeckMesh(*d);
  ASSERT_TRUE(dm.ok());
  MoveSome(*d, *dm, 2, Vec3(0.011, 0.022, -0.033));
  const std::filesystem::path dir = TempDir("abaqus_peers");
  ASSERT_TRUE(deck::WriteDeck(*d, dir / "moved.inp").ok());
  const std::string command = "/usr/bin/python3 " + std::string(SHELLSMOOTH_SOURCE_DIR) +
                              "/tests/io_decks/read_peer.py meshio " +
                              (dir / "moved.inp").string() + " 2>&1";
  std::string out;
  FILE* pipe = popen(command.c_str(), "r");
  ASSERT_NE(pipe, nullptr);
  char buffer[4096];
  size_t got;
  while ((got = fread(buffer, 1, sizeof(buffer), pipe)) > 0) out.append(buffer, got);
  ASSERT_EQ(pclose(pipe), 0) << out;
  if (out.rfind("SKIP", 0) == 0) GTEST_SKIP() << out;
  // meshio numbers points in file order (one *NODE block): compare by position.
  std::istringstream in(out);
  std::string tag;
  size_t index = 0;
  while (in >> tag) {
    if (tag != "n") continue;
    int64_t id;
    Vec3 p;
    in >> id >> p.x() >> p.y() >> p.z();
    ASSERT_LT(index, d->nodes.size());
    const deck::DeckNode& node = d->nodes[index++];
    const Vec3 expected = node.moved ? node.new_xyz : node.xyz;
    EXPECT_EQ(p, expected) << "node " << node.id;
  }
  EXPECT_EQ(index, d->nodes.size());
  EXPECT_NE(out.find("shells " + std::to_string(d->shells.size())), std::string::npos) << out;
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace shellsmooth::testing

namespace shellsmooth::testing {
namespace {

// Every bundled case in every format: byte-identical round trip, moved nodes change only their
// lines, strict re-read (Nastran with its includes and cylindrical GRIDs).
TEST(AllDecks, EveryBundledCaseRoundTripsInEveryFormat) {
  for (const std::string& name : AllCases()) {
    const ShellMesh mesh = LoadCaseMesh(name);
    ASSERT_GT(mesh.NumNodes(), 0) << name;
    SCOPED_TRACE(name);
    CheckRoundTrips(BuildLsDynaDeck(mesh), deck::DeckFormat::kLsDyna);
    CheckRoundTrips(BuildAbaqusDeck(mesh), deck::DeckFormat::kAbaqus);
    const BuiltDeck nastran = BuildNastranDeck(mesh);
    absl::StatusOr<deck::Deck> d = ReadBuilt(nastran, deck::DeckFormat::kNastran);
    ASSERT_TRUE(d.ok()) << d.status();
    ExpectIdentical(*d);
    EXPECT_EQ(ConnectionMap(*d), nastran.connection);
    EXPECT_EQ(static_cast<int64_t>(d->shells.size()), nastran.shells);
  }
}

}  // namespace
}  // namespace shellsmooth::testing
