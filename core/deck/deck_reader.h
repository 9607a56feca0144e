// Reading an analysis deck by format (docs/formats.md "Analysis decks"):
//   .bdf .nas .dat .fem .blk .bulk   Nastran (nastran_deck.h)
//   .k .key .dyn                      LS-DYNA keyword (lsdyna_deck.h)
//   .inp                              Abaqus input (abaqus_deck.h)
// each optionally followed by `.gz` (inflated when the bytes are gzip, whatever the name).
#pragma once

#include <filesystem>
#include <optional>
#include <string>

#include "absl/status/statusor.h"
#include "core/deck/deck.h"
#include "core/deck/deck_source.h"

namespace shellsmooth::deck {

// The deck format named by the extension (case-insensitive, a final `.gz` skipped); nullopt
// for any other extension.
std::optional<DeckFormat> DeckFormatFromPath(const std::filesystem::path& path);

// Parses `content` (the main file, named `name`) in `format`; includes go through `resolver`
// (null: every include is an error naming it).
absl::StatusOr<Deck> ReadDeck(std::string content, std::string name, DeckFormat format,
                              const FileResolver* resolver);

// Reads the deck at `path` (format from the extension), includes relative to the including
// file. NotFoundError when it cannot be read; InvalidArgumentError for an unknown extension.
absl::StatusOr<Deck> ReadDeckFile(const std::filesystem::path& path);

}  // namespace shellsmooth::deck
