#include "core/deck/deck_reader.h"

#include <algorithm>
#include <cctype>
#include <utility>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "core/common/input_file.h"
#include "core/common/status_macros.h"
#include "core/deck/abaqus_deck.h"
#include "core/deck/deck_text.h"
#include "core/deck/lsdyna_deck.h"
#include "core/deck/nastran_deck.h"

namespace shellsmooth::deck {

std::optional<DeckFormat> DeckFormatFromPath(const std::filesystem::path& path) {
  std::string ext = WithoutGzipSuffix(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (ext == ".bdf" || ext == ".nas" || ext == ".dat" || ext == ".fem" || ext == ".blk" ||
      ext == ".bulk") {
    return DeckFormat::kNastran;
  }
  if (ext == ".k" || ext == ".key" || ext == ".dyn") return DeckFormat::kLsDyna;
  if (ext == ".inp") return DeckFormat::kAbaqus;
  return std::nullopt;
}

absl::StatusOr<Deck> ReadDeck(std::string content, std::string name, DeckFormat format,
                              const FileResolver* resolver) {
  switch (format) {
    case DeckFormat::kNastran:
      return ReadNastranDeck(std::move(content), std::move(name), resolver);
    case DeckFormat::kLsDyna:
      return ReadLsDynaDeck(std::move(content), std::move(name), resolver);
    case DeckFormat::kAbaqus:
      return ReadAbaqusDeck(std::move(content), std::move(name), resolver);
  }
  return absl::InternalError("unknown deck format");
}

absl::StatusOr<Deck> ReadDeckFile(const std::filesystem::path& path) {
  std::optional<DeckFormat> format = DeckFormatFromPath(path);
  if (!format.has_value()) {
    return absl::InvalidArgumentError(
        Cat(path.string(),
            ": not a deck (expected .bdf, .nas, .dat, .fem, .blk, .bulk, .k, .key, "
            ".dyn or .inp, optionally followed by .gz)"));
  }
  ASSIGN_OR_RETURN(std::string content, ReadInputFile(path, "deck"));
  const FileResolver resolver = LocalFileResolver();
  return ReadDeck(std::move(content), path.string(), *format, &resolver);
}

}  // namespace shellsmooth::deck
