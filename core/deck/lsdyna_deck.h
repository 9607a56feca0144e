// LS-DYNA keyword decks (LS-DYNA Keyword User's Manual; docs/formats.md "LS-DYNA keyword decks")
// read into a Deck that keeps their text.
//
// Syntax: `*KEYWORD` lines (case-insensitive), data lines below them, `$` comment lines. Fields
// are fixed columns — standard format, I10 format (keyword suffix `%` or `*KEYWORD I10=Y`: node
// and element ids in 10 columns) or long format (suffix `+` or `*KEYWORD LONG=Y`: every field 20
// columns; suffix `-` forces standard) — or comma separated (a data line with a comma). `*END`
// ends the deck (the rest is kept as text). `*INCLUDE` reads the file named on the next line
// (a name ending in ` +` continues on the following line) through the resolver;
// `*INCLUDE_PATH(_RELATIVE)` is kept but not followed; the other `*INCLUDE_...` variants, which
// renumber or transform what they include, are errors.
//
// Read strictly (errors name file, line and keyword):
// - `*NODE`: NID X Y Z TC RC (standard widths 8 16 16 16 8 8; I10: 10 16 16 16 10 10; long: 20).
// - `*ELEMENT_SHELL` (+ options THICKNESS / BETA / MCID / OFFSET / DOF, which add lines per
//   element): EID PID N1 ... N8 (8 columns, 10 in I10, 20 long). N3 = N4 is a triangle; non-zero
//   N5-N8 are midside nodes (N5-N8 of a quad, N5-N7 of a triangle). COMPOSITE variants (a
//   variable number of lines) are errors.
// Connection nodes: `*SET_NODE(_LIST)(_TITLE)` ids and `*SET_NODE_LIST_GENERATE` ranges (every node
// in a node set); `*BOUNDARY_..._NODE` and `*LOAD_NODE(_POINT)` (NID, field 1);
// `*CONSTRAINED_EXTRA_NODES_NODE` (NID), `*CONSTRAINED_SPOTWELD`, `*CONSTRAINED_RIVET` (N1 N2),
// `*CONSTRAINED_JOINT_...` (N1-N6), `*CONSTRAINED_LINEAR_GLOBAL/LOCAL` (NID of each term),
// `*CONSTRAINED_INTERPOLATION` (DNID, and INDSID when ITYP = 1); `*ELEMENT_BEAM` (N1-N3),
// `*ELEMENT_DISCRETE` (N1 N2), `*ELEMENT_MASS` (NID), `*ELEMENT_INERTIA` (NID),
// `*ELEMENT_PLOTEL`, `*ELEMENT_SOLID` and `*ELEMENT_TSHELL` (all nodes). Constraints on node sets
// reach their nodes through the set. Other `*CONSTRAINED_...` keywords are named in a warning.
// Every other keyword is kept as written.
#pragma once

#include <string>

#include "absl/status/statusor.h"
#include "core/deck/deck.h"
#include "core/deck/deck_source.h"

namespace shellsmooth::deck {

absl::StatusOr<Deck> ReadLsDynaDeck(std::string content, std::string name,
                                    const FileResolver* resolver);

}  // namespace shellsmooth::deck
