// Nastran bulk data reader (docs/formats.md): GRID, CTRIA3 and CQUAD4 cards into a ShellMesh.
//
// Accepted syntax (MSC / NX Nastran Quick Reference Guide, "Bulk Data entry formats"):
// - small field: columns 1-8 card name, 8 data fields of 8 columns (9-72), columns 73-80 the
//   continuation marker; tabs expand to the next multiple of 8 columns; columns past 80 ignored.
// - large field: name ending in `*` (`GRID*`), 4 data fields of 16 columns (9-72), columns
//   73-80 the continuation marker.
// - free field: fields separated by commas (name with `*` = large free field, 4 data fields per
//   line), no width limit per field; more than 10 fields on one line is an error.
// - continuation lines: column 1 (field 1) starting with `+` (small field), `*` (large field), or
//   blank (same field size as the card's first line). Continuation markers are not matched
//   against field 10 of the previous line: continuation lines belong to the card above them.
//   A non-blank field 10 promises a continuation; if none follows, that is an error.
// - `$` starts a comment up to the end of the line; blank lines are ignored.
// - `BEGIN BULK`: when present, everything before it (executive and case control) is skipped;
//   `ENDDATA` ends the deck (the rest of the file is ignored). Both are optional.
// - numbers: integers `12`, `+12`, `-3`; reals `1.5`, `-1.`, `.5`, `1.5E-3`, `1.5D-3`,
//   `1.5-3` (= 1.5e-3), `1.+2` (= 100). An integer is accepted where a real is expected.
//   NaN, Inf and values outside the double range are errors.
//
// Card semantics (defaults as in the QRG):
// - GRID ID CP X1 X2 X3 CD PS SEID: blank X = 0.0; CP and CD must be blank or 0 (coordinate
//   systems are not supported); PS and SEID are ignored. A large-field GRID must have its
//   continuation line (X3 and CD live there).
// - CTRIA3 EID PID G1 G2 G3 ... and CQUAD4 EID PID G1 G2 G3 G4 ...: blank PID = EID; THETA,
//   ZOFFS and thicknesses are ignored. IDs are integers >= 1; PID must fit a 32-bit int.
// - every other card (PSHELL, MAT1, ...) is skipped and counted by name in NastranReadStats.
//   `INCLUDE` is an error (included files are not followed).
//
// Output ShellMesh: nodes in GRID card order (node_tags = GRID ids, classification
// {EntityDim::kNone, 0}), elements in card order (element_tags = EIDs, element_face = PID,
// element_nodes[e][3] = -1 for a CTRIA3); node_index built; topology, lines, points and
// curve_chains empty. Coordinates are in model units as written (no unit conversion).
//
// Errors: absl::InvalidArgumentError with "<source>:<line>: <card> <id>: <problem>" for bad
// syntax, non-numeric / non-finite fields, a missing continuation, CP/CD != 0, duplicate GRID or
// element ids, an element referencing an undefined GRID, an element with a repeated GRID, and a
// deck without any CTRIA3/CQUAD4. Never aborts.
//
// Memory: the deck is streamed line by line from `content` (no per-line entry) and a card keeps
// at most its first 24 data fields (further continuation lines are checked for syntax and
// dropped), so comment, blank and continuation lines cost nothing; what grows is one record per
// GRID and element card and the mesh built from them (docs/formats.md "Memory" states the bound).
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <string_view>

#include "absl/status/statusor.h"
#include "core/mesh/shell_mesh.h"

namespace shellsmooth {

// What the reader saw besides the mesh.
struct NastranReadStats {
  int64_t grid_cards = 0;
  int64_t ctria3_cards = 0;
  int64_t cquad4_cards = 0;
  // Cards skipped, by upper-case name without the large-field `*` (e.g. "PSHELL" -> 3); at most
  // 256 distinct names, further ones are counted under "(other)".
  std::map<std::string, int64_t> skipped_cards;
  int64_t comment_lines = 0;  // lines whose first non-blank character is `$` (in the bulk part)
  bool begin_bulk = false;    // a BEGIN BULK line was found
  bool enddata = false;       // an ENDDATA card was found
};

// Parses the bulk data deck `content`. `source_name` (a file name) prefixes error messages.
// `stats` (optional) is filled even when an error is returned (up to the point of failure).
absl::StatusOr<ShellMesh> ReadNastran(std::string_view content, std::string_view source_name,
                                      NastranReadStats* stats = nullptr);

// Reads the file at `path` and parses it with ReadNastran (source name = the path).
// NotFoundError when the file cannot be opened.
absl::StatusOr<ShellMesh> ReadNastranFile(const std::filesystem::path& path,
                                          NastranReadStats* stats = nullptr);

// Parses one Nastran real field (already stripped of surrounding blanks): the forms listed
// above. nullopt when the text is not such a number or is not finite / out of double range.
std::optional<double> ParseNastranReal(std::string_view text);

// Parses one Nastran integer field (optional sign, decimal digits). nullopt when invalid or
// outside int64.
std::optional<int64_t> ParseNastranInteger(std::string_view text);

}  // namespace shellsmooth
