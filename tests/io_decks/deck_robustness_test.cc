// Damaged decks: random byte edits of the built decks never crash a reader; a deck that still
// reads renders back to its own bytes, and one that does not gives an error naming the file.
#include <gtest/gtest.h>

#include <random>

#include "tests/io_decks/other_checks.h"

namespace shellsmooth::testing {
namespace {

TEST(DeckRobustness, RandomEditsNeverCrash) {
  const ShellMesh mesh = LoadCaseMesh("smoke_bent_strip");
  NastranDeckOptions nastran;
  nastran.include = false;
  OtherDeckOptions other;
  other.include = false;
  const std::pair<deck::DeckFormat, BuiltDeck> decks[] = {
      {deck::DeckFormat::kNastran, BuildNastranDeck(mesh, nastran)},
      {deck::DeckFormat::kLsDyna, BuildLsDynaDeck(mesh, other)},
      {deck::DeckFormat::kAbaqus, BuildAbaqusDeck(mesh, other)},
  };
  std::mt19937 rng(11);
  const std::string alphabet = " \t\n\r,+*$-.0123456789eEdDTHRUGRID*NODE";
  for (const auto& [format, built] : decks) {
    const std::string original = built.files.at(built.main_name);
    int ok = 0, errors = 0;
    for (int trial = 0; trial < 300; ++trial) {
      std::string text = original;
      const int edits = 1 + static_cast<int>(rng() % 8);
      for (int k = 0; k < edits; ++k) {
        const size_t at = rng() % text.size();
        switch (rng() % 3) {
          case 0:
            text[at] = alphabet[rng() % alphabet.size()];
            break;
          case 1:
            text.erase(at, 1 + rng() % 20);
            break;
          default:
            text.insert(at, 1, alphabet[rng() % alphabet.size()]);
            break;
        }
        if (text.empty()) text.push_back('x');
      }
      absl::StatusOr<deck::Deck> d = deck::ReadDeck(text, "damaged", format, nullptr);
      if (d.ok()) {
        ++ok;
        absl::StatusOr<std::string> back = deck::RenderDeckFile(*d, 0);
        ASSERT_TRUE(back.ok()) << back.status();
        EXPECT_TRUE(*back == text);
        absl::StatusOr<deck::DeckMesh> dm = deck::BuildDeckMesh(*d);
        if (dm.ok()) {
          // Moving every mesh node renders and reads back.
          std::vector<Vec3> moved = dm->mesh.xyz;
          for (Vec3& p : moved) p += Vec3(0.01, 0.0, 0.0);
          if (deck::ApplyMeshPositions(*dm, moved, *d).ok()) {
            absl::StatusOr<std::string> written = deck::RenderDeckFile(*d, 0);
            ASSERT_TRUE(written.ok()) << written.status();
            EXPECT_TRUE(deck::ReadDeck(*written, "damaged", format, nullptr).ok());
          }
        }
      } else {
        ++errors;
        EXPECT_EQ(std::string(d.status().message()).rfind("damaged", 0), 0u) << d.status();
      }
    }
    EXPECT_GT(ok, 0) << deck::DeckFormatName(format);
    EXPECT_GT(errors, 0) << deck::DeckFormatName(format);
  }
}

}  // namespace
}  // namespace shellsmooth::testing
