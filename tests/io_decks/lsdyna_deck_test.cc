// LS-DYNA keyword decks: every field format, includes, connection nodes, byte-identical write
// back, moved nodes only, bad input.
#include "core/deck/lsdyna_deck.h"

#include <gtest/gtest.h>

#include "tests/io_decks/other_checks.h"

namespace shellsmooth::testing {
namespace {

using deck::DeckFormat;

TEST(LsDynaDeck, ReadsTheWholeBuiltDeck) {
  const ShellMesh mesh = LoadCaseMesh("smoke_bent_strip");
  CheckReadsBuiltDeck(mesh, BuildLsDynaDeck(mesh), DeckFormat::kLsDyna, 2);
}

TEST(LsDynaDeck, RoundTripsAndMovesOnlyNodeLines) {
  for (const char* name : {"smoke_bent_strip", "plate_hole_annuli"}) {
    const ShellMesh mesh = LoadCaseMesh(name);
    for (bool include : {false, true}) {
      OtherDeckOptions options;
      options.include = include;
      CheckRoundTrips(BuildLsDynaDeck(mesh, options), DeckFormat::kLsDyna);
    }
  }
}

TEST(LsDynaDeck, IncludeNeedsAResolver) {
  const ShellMesh mesh = LoadCaseMesh("smoke_bent_strip");
  const BuiltDeck built = BuildLsDynaDeck(mesh);
  absl::StatusOr<deck::Deck> d =
      deck::ReadLsDynaDeck(built.files.at("deck.k"), "upload.k", nullptr);
  ASSERT_FALSE(d.ok());
  EXPECT_NE(std::string(d.status().message()).find("*INCLUDE: 'nodes/more_nodes.k'"),
            std::string::npos)
      << d.status();
}

TEST(LsDynaDeck, BadInputIsAnErrorNamingFileLineAndKeyword) {
  const std::string nodes = "*NODE\n1,0.,0.,0.\n2,1.,0.,0.\n3,0.,1.,0.\n";
  const struct {
    std::string text;
    std::string message;
  } cases[] = {
      {"*NODE\n       1     1.0x\n", "bad.k:2: *NODE: node 1: X '1.0x'"},
      {nodes + "*ELEMENT_SHELL\n1,1,1,2,99,99\n",
       "bad.k:6: *ELEMENT_SHELL: element 1 references undefined node 99"},
      {nodes + "*ELEMENT_SHELL\n1,1,1,2,1,3\n",
       "bad.k:6: *ELEMENT_SHELL: element 1 repeats node 1"},
      {nodes + "*ELEMENT_SHELL_COMPOSITE\n", "bad.k:5: *ELEMENT_SHELL_COMPOSITE"},
      {nodes + "*INCLUDE_TRANSFORM\nx.k\n", "bad.k:5: *INCLUDE_TRANSFORM"},
      {nodes + "*NODE\n1,0.,0.,0.\n", "duplicate node id 1"},
      {nodes, "no *ELEMENT_SHELL"},
  };
  for (const auto& c : cases) {
    absl::StatusOr<deck::Deck> d = deck::ReadLsDynaDeck(c.text, "bad.k", nullptr);
    ASSERT_FALSE(d.ok()) << c.text;
    EXPECT_NE(std::string(d.status().message()).find(c.message), std::string::npos) << d.status();
  }
}

TEST(LsDynaDeck, UnknownKeywordsAreKeptAndUncheckedConstraintsNamed) {
  const std::string text =
      "*KEYWORD\n*NODE\n1,0.,0.,0.\n2,1.,0.,0.\n3,0.,1.,0.\n*ELEMENT_SHELL\n1,1,1,2,3,3\n"
      "*CONSTRAINED_SOMETHING_NEW\n1,2,3\n*WHATEVER\n$ comment\nfree text\n*END\n";
  absl::StatusOr<deck::Deck> d = deck::ReadLsDynaDeck(text, "odd.k", nullptr);
  ASSERT_TRUE(d.ok()) << d.status();
  ASSERT_EQ(d->warnings.size(), 1u);
  EXPECT_NE(d->warnings[0].find("*CONSTRAINED_SOMETHING_NEW"), std::string::npos);
  EXPECT_EQ(d->shells[0].kind, deck::ShellKind::kTria3);
  ExpectIdentical(*d);
}

TEST(LsDynaDeck, ManyMadeUpKeywordsShareOneName) {
  std::string text = "*NODE\n1,0.,0.,0.\n2,1.,0.,0.\n3,0.,1.,0.\n*ELEMENT_SHELL\n1,1,1,2,3,3\n";
  // Keywords that reference nothing take no name; past the cap, names are shared.
  for (int k = 0; k < 40000; ++k) text += "*CONSTRAINED_MADE_UP_" + std::to_string(k) + "\n";
  text += "*ELEMENT_MASS\n9,2,1.\n";
  for (int k = 0; k < 40000; ++k) text += "*BOUNDARY_MADE_UP_" + std::to_string(k) + "_NODE\n3\n";
  absl::StatusOr<deck::Deck> d = deck::ReadLsDynaDeck(text, "many.k", nullptr);
  ASSERT_TRUE(d.ok()) << d.status();
  EXPECT_LE(d->names.size(), deck::Deck::kMaxNames + 1);
  EXPECT_EQ(d->card_counts.size(), 80003u);
  const auto connection = deck::ConnectionNodes(*d);
  ASSERT_EQ(connection.size(), 2u);
  EXPECT_EQ(connection[0].reasons, std::vector<std::string>{"*ELEMENT_MASS"});
  EXPECT_EQ(connection[1].reasons.front(), "(other)");
  EXPECT_EQ(d->warnings.size(), deck::Deck::kMaxWarnings);  // one per unchecked keyword, capped
  ExpectIdentical(*d);
}

TEST(LsDynaDeck, GlobalI10AndLongFormats) {
  for (const char* keyword : {"*KEYWORD I10=Y", "*KEYWORD LONG=Y"}) {
    const bool i10 = std::string(keyword).find("I10") != std::string::npos;
    const int id = i10 ? 10 : 20, real = i10 ? 16 : 20;
    std::string text = std::string(keyword) + "\n*NODE\n";
    const double coords[3][3] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
    for (int n = 0; n < 3; ++n) {
      text += Ri(1234567 + n, id);
      for (double c : coords[n]) text += R(FNum(c, real), real);
      text += "\n";
    }
    text += "*ELEMENT_SHELL\n" + Ri(1, id) + Ri(1, id) + Ri(1234567, id) + Ri(1234568, id) +
            Ri(1234569, id) + Ri(1234569, id) + "\n*END\n";
    absl::StatusOr<deck::Deck> d = deck::ReadLsDynaDeck(text, "formats.k", nullptr);
    ASSERT_TRUE(d.ok()) << keyword << ": " << d.status();
    ASSERT_EQ(d->nodes.size(), 3u);
    EXPECT_EQ(d->nodes[1].xyz, Vec3(1, 0, 0));
    EXPECT_EQ(d->nodes[0].fields[0].width, real);
    d->SetNodePosition(2, Vec3(0.5, 1.25, -3.0));
    absl::StatusOr<std::string> out = deck::RenderDeckFile(*d, 0);
    ASSERT_TRUE(out.ok());
    absl::StatusOr<deck::Deck> back = deck::ReadLsDynaDeck(*out, "formats.k", nullptr);
    ASSERT_TRUE(back.ok()) << back.status();
    EXPECT_EQ(back->nodes[2].xyz, Vec3(0.5, 1.25, -3.0)) << *out;
  }
}

}  // namespace
}  // namespace shellsmooth::testing
