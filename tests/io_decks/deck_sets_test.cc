// Named sets of decks (Deck::node_sets / element_sets): Nastran SET1 (THRU, continuation lines,
// free and fixed field), LS-DYNA *SET_NODE_LIST(_TITLE) / _GENERATE and *SET_SHELL_LIST, Abaqus
// *NSET / *ELSET (GENERATE, nested sets, ELSET=, parts, case-insensitive names, *SHELL SECTION).
#include "core/deck/deck_sets.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "core/deck/deck_reader.h"

namespace shellsmooth::testing {
namespace {

using deck::Deck;
using deck::DeckFormat;

Deck Read(const std::string& text, DeckFormat format) {
  absl::StatusOr<Deck> deck = deck::ReadDeck(text, "sets", format, nullptr);
  EXPECT_TRUE(deck.ok()) << deck.status();
  return deck.ok() ? *std::move(deck) : Deck();
}

// The file ids of a node set (or, with `element`, of an element set); {-1} when absent.
std::vector<int64_t> Ids(const Deck& deck, const std::string& name, bool element = false) {
  const auto& sets = element ? deck.element_sets : deck.node_sets;
  auto it = sets.find(name);
  if (it == sets.end()) return {-1};
  std::vector<int64_t> ids;
  for (int32_t i : it->second) ids.push_back(element ? deck.shells[i].id : deck.nodes[i].id);
  return ids;
}

// A 4 x 2 strip of quads: GRIDs 1..15 (5 per row), CQUAD4 101..108.
std::string NastranStrip() {
  std::string out = "BEGIN BULK\n";
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 5; ++c) {
      out += "GRID," + std::to_string(1 + 5 * r + c) + ",," + std::to_string(c) + ".," +
             std::to_string(r) + ".,0.\n";
    }
  }
  int eid = 101;
  for (int r = 0; r < 2; ++r) {
    for (int c = 0; c < 4; ++c) {
      const int a = 1 + 5 * r + c;
      out += "CQUAD4," + std::to_string(eid++) + ",1," + std::to_string(a) + "," +
             std::to_string(a + 1) + "," + std::to_string(a + 6) + "," + std::to_string(a + 5) +
             "\n";
    }
  }
  return out + "PSHELL,1,1,1.\nMAT1,1,2.1e5,,.3\n";
}

TEST(DeckSets, NastranSet1WithThruAndContinuations) {
  const std::string text = NastranStrip() +
                           // free field, THRU, a continuation line, an id no GRID has (999)
                           "SET1,12,1,THRU,3,7,+\n+,9,999\n"
                           // fixed field, blanks, second SET1 of the same SID merges
                           "SET1          12      15\n"
                           // a range wider than the model and reversed bounds' neighbour
                           "SET1,5,11,thru,1000\n"
                           // only ids no GRID has: an empty set
                           "SET1,6,500,501\n"
                           "ENDDATA\n";
  const Deck deck = Read(text, DeckFormat::kNastran);
  EXPECT_EQ(Ids(deck, "12"), (std::vector<int64_t>{1, 2, 3, 7, 9, 15}));
  EXPECT_EQ(Ids(deck, "5"), (std::vector<int64_t>{11, 12, 13, 14, 15}));
  EXPECT_EQ(Ids(deck, "6"), std::vector<int64_t>{});
  EXPECT_EQ(Ids(deck, "7"), std::vector<int64_t>{-1});
  EXPECT_TRUE(deck.element_sets.empty());
  // SET1 grids stay connection nodes as before.
  bool referenced = false;
  for (const deck::NodeReference& r : deck.references) {
    referenced |= deck.nodes[r.node].id == 9 && deck.names[r.name] == "SET1";
  }
  EXPECT_TRUE(referenced);
}

TEST(DeckSets, NastranLargeFieldSet1) {
  const std::string text = NastranStrip() +
                           "SET1*                 44               4            THRU\n"
                           "*                      6\n"
                           "ENDDATA\n";
  const Deck deck = Read(text, DeckFormat::kNastran);
  EXPECT_EQ(Ids(deck, "44"), (std::vector<int64_t>{4, 5, 6}));
}

// Shells 101..104 (the bottom row) in part 1, 105..108 in part `top_part`.
std::string LsDynaStrip(int top_part = 1) {
  std::string out = "*KEYWORD\n*NODE\n";
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 5; ++c) {
      char line[128];
      std::snprintf(line, sizeof(line), "%8d%16.4f%16.4f%16.4f\n", 1 + 5 * r + c,
                    static_cast<double>(c), static_cast<double>(r), 0.0);
      out += line;
    }
  }
  out += "*ELEMENT_SHELL\n";
  int eid = 101;
  for (int r = 0; r < 2; ++r) {
    for (int c = 0; c < 4; ++c) {
      const int a = 1 + 5 * r + c;
      char line[128];
      std::snprintf(line, sizeof(line), "%8d%8d%8d%8d%8d%8d\n", eid++, r == 0 ? 1 : top_part, a,
                    a + 1, a + 6, a + 5);
      out += line;
    }
  }
  return out;
}

TEST(DeckSets, LsDynaNodeAndShellSets) {
  const std::string text = LsDynaStrip() +
                           "*SET_NODE_LIST\n$#     sid       da1\n        21       0.0\n"
                           "         1         2         3\n         4\n"
                           "*SET_NODE_LIST_TITLE\nholes and edges\n        22\n"
                           "         6         7\n"
                           "*SET_NODE_LIST_GENERATE\n        23\n"
                           "        11        13        15        15\n"
                           "*SET_NODE\n24\n5, 10, 15\n"
                           "*SET_SHELL_LIST\n        21\n       101       105       999\n"
                           "*SET_SHELL_LIST_GENERATE_TITLE\nleft\n        30\n"
                           "       102       104\n"
                           "*END\n";
  const Deck deck = Read(text, DeckFormat::kLsDyna);
  EXPECT_EQ(Ids(deck, "21"), (std::vector<int64_t>{1, 2, 3, 4}));
  EXPECT_EQ(Ids(deck, "22"), (std::vector<int64_t>{6, 7}));
  EXPECT_EQ(Ids(deck, "23"), (std::vector<int64_t>{11, 12, 13, 15}));
  EXPECT_EQ(Ids(deck, "24"), (std::vector<int64_t>{5, 10, 15}));
  EXPECT_EQ(Ids(deck, "21", true), (std::vector<int64_t>{101, 105}));
  EXPECT_EQ(Ids(deck, "30", true), (std::vector<int64_t>{102, 103, 104}));
  // Shell set ids are not node references: node 105 does not exist, and shell 101's nodes are
  // not connection nodes because of the shell set.
  for (const deck::NodeReference& r : deck.references) {
    EXPECT_NE(deck.names[r.name], "*SET_SHELL_LIST") << deck.nodes[r.node].id;
  }
}

// *SET_PART (list, generate) holds the shells of its parts; the _ADD forms the union of the sets
// they list, nested, with cycles and unknown SIDs adding nothing.
TEST(DeckSets, LsDynaPartSetsAndAddSets) {
  const std::string text = LsDynaStrip(/*top_part=*/7) +
                           "*SET_PART_LIST\n        40\n         7\n"
                           "*SET_PART_LIST_GENERATE_TITLE\nall parts\n        41\n"
                           "         1         9\n"
                           "*SET_PART\n42\n1\n"
                           "*SET_NODE_LIST\n        21\n         1         2\n"
                           "*SET_NODE_LIST\n        22\n        15\n"
                           "*SET_NODE_ADD\n        50\n        21        22       999\n"
                           "*SET_NODE_ADD_TITLE\nnested\n        51\n        50        52\n"
                           "*SET_NODE_ADD\n        52\n        51         3\n"
                           "*SET_SHELL_LIST\n        40\n       108\n"
                           "*SET_SHELL_ADD\n        60\n        40\n"
                           "*SET_PART_ADD\n        61\n        42        40\n"
                           "*END\n";
  const Deck deck = Read(text, DeckFormat::kLsDyna);
  EXPECT_EQ(Ids(deck, "41", true), (std::vector<int64_t>{101, 102, 103, 104, 105, 106, 107, 108}));
  EXPECT_EQ(Ids(deck, "42", true), (std::vector<int64_t>{101, 102, 103, 104}));
  EXPECT_EQ(Ids(deck, "50"), (std::vector<int64_t>{1, 2, 15}));
  EXPECT_EQ(Ids(deck, "51"), (std::vector<int64_t>{1, 2, 15}));  // 52 adds 51 back: a cycle
  EXPECT_EQ(Ids(deck, "52"), (std::vector<int64_t>{1, 2, 15}));  // 3 is no node set
  EXPECT_EQ(Ids(deck, "60", true), (std::vector<int64_t>{108}));
  // Part set 40 shares its SID with shell set 40: the shell set is kept, with a warning, and
  // part ADD set 61 adds part set 40's shells.
  EXPECT_EQ(Ids(deck, "40", true), (std::vector<int64_t>{108}));
  EXPECT_EQ(Ids(deck, "61", true), (std::vector<int64_t>{101, 102, 103, 104, 105, 106, 107, 108}));
  bool warned = false;
  for (const std::string& w : deck.warnings) warned |= w.find("*SET_PART 40") != std::string::npos;
  EXPECT_TRUE(warned);
  // Part and _ADD sets add no connection nodes.
  for (const deck::NodeReference& r : deck.references) {
    EXPECT_EQ(deck.names[r.name], "*SET_NODE_LIST") << deck.nodes[r.node].id;
  }
}

std::string AbaqusStrip(const std::string& part) {
  std::string out = part.empty() ? "" : "*Part, name=" + part + "\n";
  out += "*Node\n";
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 5; ++c) {
      out += std::to_string(1 + 5 * r + c) + ", " + std::to_string(c) + ".," + std::to_string(r) +
             ".,0.\n";
    }
  }
  out += "*Element, type=S4R, elset=Strip\n";
  int eid = 101;
  for (int r = 0; r < 2; ++r) {
    for (int c = 0; c < 4; ++c) {
      const int a = 1 + 5 * r + c;
      out += std::to_string(eid++) + ", " + std::to_string(a) + ", " + std::to_string(a + 1) +
             ", " + std::to_string(a + 6) + ", " + std::to_string(a + 5) + "\n";
    }
  }
  return out;
}

TEST(DeckSets, AbaqusNsetElsetGenerateNestedAndCase) {
  const std::string text = AbaqusStrip("") +
                           "*Nset, nset=Edge\n1, 2,\n 3\n"
                           "*NSET, NSET=gen, GENERATE\n11, 15, 2\n"
                           "*Nset, nset=Range, generate\n6, 8\n"
                           "*Nset, nset=Both\nedge, GEN, 9\n"
                           "*Elset, elset=Left, generate\n101, 105, 4\n"
                           "*Nset, nset=LeftNodes, elset=left\n"
                           "*Elset, elset=Mixed\nLeft, 107\n"
                           "*Shell Section, elset=strip, material=Steel\n1.0, 5\n"
                           "*Material, name=Steel\n";
  const Deck deck = Read(text, DeckFormat::kAbaqus);
  EXPECT_EQ(Ids(deck, "EDGE"), (std::vector<int64_t>{1, 2, 3}));
  EXPECT_EQ(Ids(deck, "GEN"), (std::vector<int64_t>{11, 13, 15}));
  EXPECT_EQ(Ids(deck, "RANGE"), (std::vector<int64_t>{6, 7, 8}));
  EXPECT_EQ(Ids(deck, "BOTH"), (std::vector<int64_t>{1, 2, 3, 9, 11, 13, 15}));
  EXPECT_EQ(Ids(deck, "LEFTNODES"), (std::vector<int64_t>{1, 2, 6, 7, 11, 12}));
  EXPECT_EQ(Ids(deck, "LEFT", true), (std::vector<int64_t>{101, 105}));
  EXPECT_EQ(Ids(deck, "MIXED", true), (std::vector<int64_t>{101, 105, 107}));
  EXPECT_EQ(Ids(deck, "STRIP", true).size(), 8u);
  EXPECT_EQ(deck.section_sets, std::vector<std::string>{"STRIP"});
  // Unreferenced sets add no connection nodes.
  EXPECT_TRUE(deck.references.empty());
}

// A part's sets are PART.NAME and INSTANCE.NAME (as Abaqus/CAE names them in the assembly); an
// assembly set of an instance's nodes is its own NAME.
TEST(DeckSets, AbaqusSetsInsidePartsAreKeyedByPartAndInstance) {
  const std::string text = AbaqusStrip("Plate") +
                           "*Nset, nset=Fix\n4, 5\n"
                           "*Shell Section, elset=Strip, material=Steel\n1.0, 5\n*End Part\n"
                           "*Assembly, name=A\n*Instance, name=Plate-1, part=Plate\n*End Instance\n"
                           "*Nset, nset=Top, instance=Plate-1, generate\n11, 15, 1\n"
                           "*End Assembly\n";
  const Deck deck = Read(text, DeckFormat::kAbaqus);
  EXPECT_EQ(Ids(deck, "PLATE.FIX"), (std::vector<int64_t>{4, 5}));
  EXPECT_EQ(Ids(deck, "PLATE-1.FIX"), (std::vector<int64_t>{4, 5}));
  EXPECT_EQ(Ids(deck, "TOP"), (std::vector<int64_t>{11, 12, 13, 14, 15}));
  EXPECT_EQ(Ids(deck, "PLATE-1.STRIP", true).size(), 8u);
  EXPECT_EQ(Ids(deck, "PLATE.STRIP", true).size(), 8u);
  // Not a part's set, not the assembly's.
  EXPECT_EQ(Ids(deck, "PLATE.TOP"), std::vector<int64_t>{-1});
  EXPECT_EQ(Ids(deck, "PLATE-1.TOP"), std::vector<int64_t>{-1});
  EXPECT_EQ(Ids(deck, "FIX"), std::vector<int64_t>{-1});
  EXPECT_EQ(deck.section_sets, std::vector<std::string>{"PLATE.STRIP"});
}

// Ranges make many sets of the same nodes out of few bytes: what all sets hold together is
// capped (deck_sets.h), the rest dropped with a warning, in both the Nastran and the Abaqus
// reader.
TEST(DeckSets, RangesOverEveryNodeAreCapped) {
  constexpr int kNodes = 20000, kSets = 1000;
  for (DeckFormat format : {DeckFormat::kNastran, DeckFormat::kAbaqus}) {
    const bool nastran = format == DeckFormat::kNastran;
    std::string text = nastran ? "BEGIN BULK\n" : "*NODE\n";
    for (int i = 1; i <= kNodes; ++i) {
      text += (nastran ? "GRID," : "") + std::to_string(i) + (nastran ? ",," : ", ") +
              std::to_string(i) + ".,0.,0.\n";
    }
    text += nastran ? "CTRIA3,1,1,1,2,3\n" : "*ELEMENT, TYPE=S3\n1, 1, 2, 3\n";
    for (int k = 1; k <= kSets; ++k) {
      text += nastran ? "SET1," + std::to_string(k) + ",1,THRU,99999999\n"
                      : "*NSET, NSET=S" + std::to_string(k) + ", GENERATE\n1, 99999999\n";
    }
    const Deck deck = Read(text, format);
    size_t members = 0;
    for (const auto& [name, nodes] : deck.node_sets) members += nodes.size();
    EXPECT_LT(deck.node_sets.size(), static_cast<size_t>(kSets));
    EXPECT_GT(deck.node_sets.size(), 100u);
    EXPECT_LE(static_cast<int64_t>(members),
              deck::SetStore::kMinMembers + deck::SetStore::kMembersPerItem * (kNodes + 1));
    bool warned = false;
    for (const std::string& w : deck.warnings)
      warned |= w.find("are not kept") != std::string::npos;
    EXPECT_TRUE(warned) << (nastran ? "Nastran" : "Abaqus");
  }
}

}  // namespace
}  // namespace shellsmooth::testing
