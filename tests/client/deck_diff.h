// The line diff of a deck as read and as written back by `shellsmooth smooth` (the deck tests of
// tests/client): only the node lines of moved nodes may differ, and no connection node moves.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "core/deck/connection_nodes.h"
#include "core/deck/deck.h"
#include "tests/io_decks/nastran_fixture.h"

namespace shellsmooth::testing {

struct DeckDiff {
  int moved_nodes = 0;    // nodes whose coordinates read back differently
  int changed_lines = 0;  // lines that differ, all files
};

// 1-based line of byte offset `offset` in `text`.
inline int64_t LineOf(const std::string& text, int64_t offset) {
  return 1 + std::count(text.begin(),
                        text.begin() + std::clamp<int64_t>(offset, 0, text.size()), '\n');
}

// Compares `before` (the input deck) with `after` (the output read back), file by file and line
// by line: a changed line must be a line of a node's card / data line, of a node that is no
// connection node; every other node reads back bit for bit (test failures otherwise).
inline DeckDiff DiffDecks(const deck::Deck& before, const deck::Deck& after) {
  DeckDiff out;
  EXPECT_EQ(before.files.size(), after.files.size());
  EXPECT_EQ(before.nodes.size(), after.nodes.size());
  if (before.files.size() != after.files.size() || before.nodes.size() != after.nodes.size()) {
    return out;
  }
  // Lines of each node's card or data line, per file.
  std::vector<std::map<int64_t, int32_t>> node_lines(before.files.size());
  for (int32_t n = 0; n < static_cast<int32_t>(before.nodes.size()); ++n) {
    const deck::DeckNode& node = before.nodes[n];
    const std::string& text = before.files[node.file].content;
    const int64_t last = std::max(node.line, LineOf(text, node.card_end - 1));
    for (int64_t l = node.line; l <= last; ++l) node_lines[node.file][l] = n;
  }
  std::set<int32_t> connection;
  for (const deck::ConnectionNode& c : deck::ConnectionNodes(before)) connection.insert(c.node);

  // A line diff of every file: only node lines of moved, unconnected nodes differ.
  std::set<int32_t> changed_nodes;
  for (size_t f = 0; f < before.files.size(); ++f) {
    const std::vector<std::string> a = testing::Lines(before.files[f].content);
    const std::vector<std::string> b = testing::Lines(after.files[f].content);
    EXPECT_EQ(a.size(), b.size()) << before.files[f].name;
    for (size_t i = 0; i < std::min(a.size(), b.size()); ++i) {
      if (a[i] == b[i]) continue;
      ++out.changed_lines;
      auto it = node_lines[f].find(static_cast<int64_t>(i + 1));
      if (it == node_lines[f].end()) {
        ADD_FAILURE() << before.files[f].name << ":" << i + 1 << " changed but holds no node:\n"
                      << a[i] << "\n" << b[i];
        continue;
      }
      changed_nodes.insert(it->second);
      EXPECT_EQ(connection.count(it->second), 0u)
          << "connection node " << before.nodes[it->second].id << " rewritten";
    }
  }
  // Every referenced node unmoved (bit for bit as read back), and every node whose lines did not
  // change reads back the same.
  for (int32_t n = 0; n < static_cast<int32_t>(before.nodes.size()); ++n) {
    const bool same = before.nodes[n].xyz.x() == after.nodes[n].xyz.x() &&
                      before.nodes[n].xyz.y() == after.nodes[n].xyz.y() &&
                      before.nodes[n].xyz.z() == after.nodes[n].xyz.z();
    out.moved_nodes += !same;
    if (connection.count(n) != 0 || changed_nodes.count(n) == 0) {
      EXPECT_TRUE(same) << "node " << before.nodes[n].id << " moved";
    }
  }

  return out;
}

}  // namespace shellsmooth::testing
