// Nastran decks (MSC / NX Nastran Quick Reference Guide, "Bulk Data entry formats"; docs/formats.md
// "Nastran decks"): the whole file — executive and case control, bulk data, comments, INCLUDE —
// read into a Deck that keeps its text.
//
// Syntax:
// - small field: columns 1-8 the card name, 8 data fields of 8 columns (9-72), 73-80 the
//   continuation marker; large field: name ending in `*`, 4 data fields of 16 columns; free
//   field: fields separated by commas (a `*` name is large free field, 4 data fields a line).
//   Tabs expand to 8-column stops; columns past 80 of fixed-format lines are ignored.
// - continuation lines: field 1 blank or starting with `+` (small) or `*` (large); they belong
//   to the card above (markers are not matched). `$` starts a comment; blank lines are ignored.
// - `BEGIN BULK` (or `BEGIN SUPER...`): when the main file has one (or a `CEND`), what comes
//   before it is executive / case control: kept, searched only for INCLUDE and BEGIN. Without
//   either, the whole file is bulk data. `ENDDATA` ends the bulk data; the rest is kept as text.
// - `INCLUDE 'name'` (the quoted name may continue over several lines) anywhere: the file is
//   resolved through `resolver` (deck_source.h) and read in place, in the current section.
//
// Cards the smoother needs, read strictly (an error names file, line and card):
// - GRID ID CP X1 X2 X3 CD PS SEID (GRDSET gives blank CP its default). A non-basic CP is
//   converted through CORD2R/C/S (chained through RID) and CORD1R/C/S (defined by grids); a
//   node whose CP cannot be resolved keeps its text, stays fixed and is named in a warning.
//   A non-blank PS (permanent single-point constraint) makes the node a connection node.
// - shells CTRIA3, CTRIAR (G1-G3), CQUAD4, CQUADR (G1-G4), CTRIA6 (G1-G3 corners, G4-G6 midside,
//   optional), CQUAD8 (G1-G4 corners, G5-G8 midside, optional): blank PID = EID.
// Cards whose grids are connection nodes (grid fields per the QRG; THRU ranges expanded over
// the existing grids): SPC SPC1 SPCD MPC SUPORT SUPORT1 ASET(1) BSET(1) CSET(1) QSET(1) OMIT(1)
// FORCE(1,2) MOMENT(1,2) PLOAD DAREA TEMP, RBE1 RBE2 RBE3 RBAR RBAR1 RROD RJOINT RTRPLT RSPLINE,
// CBAR CBEAM CBEND CBUSH CBUSH1D CBUSH2D CGAP CROD CONROD CTUBE CVISC CELAS1-4 CDAMP1-4
// CMASS1-4 CONM1 CONM2 CWELD CFAST CSEAM PLOTEL, solids CHEXA CPENTA CTETRA CPYRAM, other
// elements CSHEAR CQUAD CQUADX CTRIAX CTRIAX6, SET1, SET3 (DES = GRID / POINT), CORD1R/C/S. Every
// other card is kept as written and only counted. SET1 ids are taken as grid ids (a SET1 of
// elements whose ids are also grid ids fixes those grids: the safe side).
//
// Errors (InvalidArgumentError "<file>:<line>: <card> <id>: <problem>"; nothing is returned):
// malformed GRID or shell fields, a GRID or shell card with more than 8 lines, duplicate GRID or
// shell ids, a shell referencing a missing GRID or repeating one, a continuation line with no
// card above it, an INCLUDE that cannot be resolved (or any INCLUDE without a resolver), include
// cycles and nesting deeper than 32, a deck without shells.
#pragma once

#include <string>

#include "absl/status/statusor.h"
#include "core/deck/deck.h"
#include "core/deck/deck_source.h"

namespace shellsmooth::deck {

// Parses the Nastran deck `content` named `name`. `resolver` may be null (INCLUDE is then an
// error naming the statement).
absl::StatusOr<Deck> ReadNastranDeck(std::string content, std::string name,
                                     const FileResolver* resolver);

}  // namespace shellsmooth::deck
