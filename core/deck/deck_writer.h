// Writing a deck back (docs/formats.md "Analysis decks"): every byte as read, except the
// coordinate fields of the nodes that moved (Deck::SetNodePosition).
//
// A moved node keeps its card / data line, its place in the file and every other field; only
// the coordinate values change, written in the coordinate system they were read in:
// - fixed-format fields (Nastran small / large field, LS-DYNA columns) get the most precise text
//   that fits their width (FormatReal; a small-field value never needs a wider field, so a card
//   never changes between small and large field), right-justified when the value read was,
//   left-justified otherwise. A rewritten line that held tabs is written with them expanded to
//   spaces (the same columns).
// - free-format fields (Nastran free field, LS-DYNA comma form, Abaqus) get the shortest text
//   that reads back exactly; the blanks around the value are kept.
// - a coordinate that stays bitwise equal keeps its text.
// A large-field Nastran GRID written without its continuation line (X3 blank) that needs a
// non-zero X3 gets a continuation line `*` with X3 after the card.
#pragma once

#include <cstdint>
#include <filesystem>
#include <ostream>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "core/deck/deck.h"

namespace shellsmooth::deck {

// File `file` of `deck` as it is to be written. InvalidArgumentError when a moved node's
// coordinate system is unresolved (it cannot be written back) or a value is not finite.
absl::StatusOr<std::string> RenderDeckFile(const Deck& deck, int32_t file);

// Writes file `file` to `out` (RenderDeckFile's errors, before anything is written).
absl::Status WriteDeckFile(const Deck& deck, int32_t file, std::ostream& out);

// Writes the whole deck: the main file to `main_path` (gzip-compressed when it ends in `.gz`),
// each included file at its include name taken relative to the folder its including file is
// written to, so the written deck reads back with the same includes. An included file named by
// an absolute path, or whose output would replace the very file it was read from, is not
// written when nothing in it moved (the reference stays valid) and is an error otherwise.
// Every file is rendered before the first is written, and each is written atomically: on error
// nothing is written.
absl::Status WriteDeck(const Deck& deck, const std::filesystem::path& main_path);

// Where WriteDeck puts each file (index aligned with deck.files; empty: not written). For
// callers that report the files written.
absl::StatusOr<std::vector<std::filesystem::path>> DeckOutputPaths(
    const Deck& deck, const std::filesystem::path& main_path);

}  // namespace shellsmooth::deck
