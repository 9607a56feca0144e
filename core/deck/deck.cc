#include "core/deck/deck.h"

#include <algorithm>
#include <utility>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "core/deck/deck_text.h"

namespace shellsmooth::deck {

std::string_view DeckFormatName(DeckFormat format) {
  switch (format) {
    case DeckFormat::kNastran:
      return "Nastran bulk data";
    case DeckFormat::kLsDyna:
      return "LS-DYNA keyword";
    case DeckFormat::kAbaqus:
      return "Abaqus input";
  }
  return "deck";
}

std::string Quote(std::string_view text) {
  std::string out = "'";
  for (char c : text.substr(0, 32)) {
    const unsigned char u = static_cast<unsigned char>(c);
    if (u >= 0x20 && u < 0x7f) {
      out.push_back(c);
    } else {
      absl::StrAppendFormat(&out, "\\x%02x", u);
    }
  }
  if (text.size() > 32) out += "...";
  out += "'";
  return out;
}

std::string Deck::NodeLabel(int32_t node) const {
  const DeckNode& n = nodes[node];
  if (n.scope == 0) return Cat(n.id);
  return Cat(scopes[n.scope], ".", n.id);
}

int16_t Deck::NameIndex(std::string_view name) {
  auto it = name_lookup.find(std::string(name));
  if (it != name_lookup.end()) return it->second;
  if (names.size() >= kMaxNames && name != "(other)") return NameIndex("(other)");
  names.emplace_back(name);
  const int16_t index = static_cast<int16_t>(names.size() - 1);
  name_lookup.emplace(names.back(), index);
  return index;
}

void Deck::Warn(std::string message) {
  if (warnings.size() < kMaxWarnings) {
    warnings.push_back(std::move(message));
  } else {
    ++warnings_dropped;
  }
}

std::string Deck::Where(int32_t file, int64_t line) const {
  return Cat(files[file].name, ":", line);
}

void Deck::SetNodePosition(int32_t node, const Vec3& xyz) {
  DeckNode& n = nodes[node];
  n.moved = xyz != n.xyz;
  n.new_xyz = xyz;
}

}  // namespace shellsmooth::deck
