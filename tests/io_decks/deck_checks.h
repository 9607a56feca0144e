// Checks shared by the deck tests: read a built deck, compare what the reader found with what the
// builder put in, move nodes, diff the written lines.
#pragma once

#include <gtest/gtest.h>

#include <map>
#include <set>
#include <string>
#include <vector>

#include "core/deck/connection_nodes.h"
#include "core/deck/deck.h"
#include "core/deck/deck_mesh.h"
#include "core/deck/deck_reader.h"
#include "core/deck/deck_writer.h"
#include "tests/io_decks/nastran_fixture.h"

namespace shellsmooth::testing {

// Reads the built deck from memory (includes supplied with it).
inline absl::StatusOr<deck::Deck> ReadBuilt(const BuiltDeck& built, deck::DeckFormat format) {
  absl::flat_hash_map<std::string, std::string> files;
  for (const auto& [name, content] : built.files) files[name] = content;
  const deck::FileResolver resolver = deck::MapFileResolver(files);
  return deck::ReadDeck(built.files.at(built.main_name), built.main_name, format, &resolver);
}

// Connection nodes by node label -> reasons.
inline std::map<int64_t, std::set<std::string>> ConnectionMap(const deck::Deck& d) {
  std::map<int64_t, std::set<std::string>> out;
  for (const deck::ConnectionNode& c : deck::ConnectionNodes(d)) {
    out[d.nodes[c.node].id].insert(c.reasons.begin(), c.reasons.end());
  }
  return out;
}

// Every file renders to its bytes as read.
inline void ExpectIdentical(const deck::Deck& d) {
  for (int32_t f = 0; f < static_cast<int32_t>(d.files.size()); ++f) {
    absl::StatusOr<std::string> text = deck::RenderDeckFile(d, f);
    ASSERT_TRUE(text.ok()) << text.status();
    EXPECT_TRUE(*text == d.files[f].content) << d.files[f].name << " changed on a round trip";
  }
}

// Moves every `stride`-th node of the shell mesh that is not a connection node by `delta` (basic
// coordinates); returns the moved deck node indices.
inline std::vector<int32_t> MoveSome(deck::Deck& d, const deck::DeckMesh& mesh, int stride,
                                     const Vec3& delta) {
  std::vector<int32_t> moved;
  for (size_t i = 0; i < mesh.deck_nodes.size(); i += stride) {
    if (mesh.connection[i]) continue;
    const int32_t n = mesh.deck_nodes[i];
    d.SetNodePosition(n, d.nodes[n].xyz + delta);
    moved.push_back(n);
  }
  return moved;
}

// Differences line by line between the files as read and as written: the numbers (1-based) of
// the lines that differ, per file. Written files may have extra lines only where noted.
inline std::map<int32_t, std::vector<int64_t>> ChangedLines(const deck::Deck& d) {
  std::map<int32_t, std::vector<int64_t>> out;
  for (int32_t f = 0; f < static_cast<int32_t>(d.files.size()); ++f) {
    absl::StatusOr<std::string> text = deck::RenderDeckFile(d, f);
    EXPECT_TRUE(text.ok()) << text.status();
    if (!text.ok()) continue;
    const std::vector<std::string> before = Lines(d.files[f].content), after = Lines(*text);
    EXPECT_EQ(before.size(), after.size()) << d.files[f].name;
    for (size_t i = 0; i < std::min(before.size(), after.size()); ++i) {
      if (before[i] != after[i]) out[f].push_back(static_cast<int64_t>(i + 1));
    }
  }
  return out;
}

}  // namespace shellsmooth::testing
