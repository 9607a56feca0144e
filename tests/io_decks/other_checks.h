// Round-trip checks shared by the LS-DYNA and Abaqus deck tests.
#pragma once

#include "tests/io_decks/deck_checks.h"
#include "tests/io_decks/other_fixtures.h"

namespace shellsmooth::testing {

inline void CheckReadsBuiltDeck(const ShellMesh& mesh, const BuiltDeck& built,
                                deck::DeckFormat format, size_t expected_files) {
  absl::StatusOr<deck::Deck> d = ReadBuilt(built, format);
  ASSERT_TRUE(d.ok()) << d.status();
  EXPECT_EQ(d->files.size(), expected_files);
  EXPECT_EQ(static_cast<int64_t>(d->shells.size()), built.shells);
  EXPECT_EQ(d->nodes.size(), mesh.node_tags.size() + 3);
  for (const std::string& w : d->warnings) ADD_FAILURE() << "warning: " << w;
  for (int32_t i = 0; i < mesh.NumNodes(); ++i) {
    const int32_t n = d->NodeIndex(mesh.node_tags[i]);
    ASSERT_GE(n, 0) << mesh.node_tags[i];
    EXPECT_LT((d->nodes[n].xyz - mesh.xyz[i]).norm(), 1e-9 * std::max(1.0, mesh.xyz[i].norm()))
        << "node " << mesh.node_tags[i];
  }
  absl::StatusOr<deck::DeckMesh> dm = deck::BuildDeckMesh(*d);
  ASSERT_TRUE(dm.ok()) << dm.status();
  ASSERT_EQ(dm->mesh.NumElements(), mesh.NumElements());
  EXPECT_EQ(dm->mesh.NumNodes(), mesh.NumNodes());
  // Same elements (in the deck's order, which groups them differently): by element id.
  std::map<int64_t, std::vector<int64_t>> expected, got;
  for (int32_t e = 0; e < mesh.NumElements(); ++e) {
    for (int k = 0; k < mesh.NumCorners(e); ++k) {
      expected[mesh.element_tags[e]].push_back(mesh.node_tags[mesh.element_nodes[e][k]]);
    }
    for (int k = 0; k < dm->mesh.NumCorners(e); ++k) {
      got[dm->mesh.element_tags[e]].push_back(dm->mesh.node_tags[dm->mesh.element_nodes[e][k]]);
    }
  }
  EXPECT_EQ(got, expected);
  EXPECT_EQ(ConnectionMap(*d), built.connection);
}

inline void CheckRoundTrips(const BuiltDeck& built, deck::DeckFormat format) {
  absl::StatusOr<deck::Deck> d = ReadBuilt(built, format);
  ASSERT_TRUE(d.ok()) << d.status();
  ExpectIdentical(*d);
  absl::StatusOr<deck::DeckMesh> dm = deck::BuildDeckMesh(*d);
  ASSERT_TRUE(dm.ok());
  const std::vector<int32_t> moved = MoveSome(*d, *dm, 3, Vec3(0.0123, -0.0456, 0.00789));
  ASSERT_GT(moved.size(), 10u);
  // Changed lines: exactly the data lines of the moved nodes.
  std::set<std::pair<int32_t, int64_t>> expected, changed;
  for (int32_t n : moved) expected.insert({d->nodes[n].file, d->nodes[n].line});
  for (const auto& [file, numbers] : ChangedLines(*d)) {
    for (int64_t number : numbers) changed.insert({file, number});
  }
  EXPECT_EQ(changed, expected);
  // Strict re-read: moved nodes where they were put, the others untouched.
  BuiltDeck written = built;
  for (int32_t f = 0; f < static_cast<int32_t>(d->files.size()); ++f) {
    written.files[f == 0 ? built.main_name : d->files[f].name] = *deck::RenderDeckFile(*d, f);
  }
  absl::StatusOr<deck::Deck> back = ReadBuilt(written, format);
  ASSERT_TRUE(back.ok()) << back.status();
  ASSERT_EQ(back->nodes.size(), d->nodes.size());
  for (size_t n = 0; n < d->nodes.size(); ++n) {
    const deck::DeckNode& a = d->nodes[n];
    const deck::DeckNode& b = back->nodes[n];
    ASSERT_EQ(a.id, b.id);
    EXPECT_EQ(a.fields[0].width, b.fields[0].width);
    if (a.moved) {
      const double tol = a.fields[0].free ? 0.0 : 1e-9 * std::max(1.0, a.new_xyz.norm());
      EXPECT_LE((b.xyz - a.new_xyz).norm(), tol) << "node " << a.id;
    } else {
      EXPECT_EQ(b.xyz, a.xyz) << "node " << a.id;
    }
  }
  EXPECT_EQ(ConnectionMap(*back), ConnectionMap(*d));
}

}  // namespace shellsmooth::testing
