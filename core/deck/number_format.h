// Numbers in analysis decks (Nastran bulk data, LS-DYNA keyword, Abaqus input): parsing the
// forms the solvers accept, and writing a coordinate back in the most precise text that fits the
// field it came from.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace shellsmooth::deck {

// How a real may be spelled when written.
enum class RealStyle : uint8_t {
  // Nastran: a decimal point is required; the exponent may be written without `E`
  // (`1.2345-3`), which saves a column in small field.
  kNastran,
  // Fortran list / format input (LS-DYNA, Abaqus): a decimal point always, `e` before the
  // exponent.
  kFortran,
};

// Parses a real field (surrounding blanks already removed): integers `12`, `+12`, `-3`, reals
// `1.5`, `-1.`, `.5`, `1.5E-3`, `1.5e-3`, `1.5D-3`, and, when `nastran_exponent`, `1.5-3` and
// `1.+2`. nullopt when not such a number, not finite, or outside the double range.
std::optional<double> ParseReal(std::string_view text, bool nastran_exponent);

// Parses an integer field (optional sign, decimal digits); nullopt when invalid or outside int64.
std::optional<int64_t> ParseInteger(std::string_view text);

// The text of `value` in at most `width` characters (width >= 7; 0 = no limit: the shortest text
// that reads back as exactly `value`), chosen to read back as close to `value` as the width
// allows (ties: the shorter text). Always contains a decimal point. Every finite double fits in
// 7 characters (`-1.+308`, `-1.e+99` style at worst), so a value never needs a wider field.
std::string FormatReal(double value, int width, RealStyle style);

}  // namespace shellsmooth::deck
