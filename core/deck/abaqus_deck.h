// Abaqus input files (Abaqus Keywords Reference; docs/formats.md "Abaqus input files") read into
// a Deck that keeps their text.
//
// Syntax: keyword lines `*NAME, PARAM=value, ...` (case-insensitive; a keyword line ending in a
// comma continues on the next line), `**` comment lines, comma-separated data lines. `*INCLUDE,
// INPUT=file` and the INPUT= parameter of a data keyword (`*NODE, INPUT=nodes.inp`) read the file
// through the resolver, in place. `*PART, NAME=` ... `*END PART` gives its nodes, elements and
// sets their own numbering (Deck::scopes); in the assembly, `instance.label` and `INSTANCE=`
// reach a part's nodes and sets through `*INSTANCE, PART=`. Nodes stay in the coordinates they
// are written in (part coordinates inside a part; instance placements are not applied, and are
// named in a warning).
//
// Read strictly (errors name file, line and keyword):
// - `*NODE` data `id, x, y, z` (missing coordinates are 0); `SYSTEM=C` is cylindrical
//   (r, theta degrees, z); `SYSTEM=S` and nodes after a non-blank `*SYSTEM` stay fixed with a
//   warning (those systems are not converted).
// - `*ELEMENT, TYPE=` S3 S3R S3RS STRI3 (3 corners), S4 S4R S4RS S4R5 S4RSW (4 corners), S8R S8R5
//   (4 corners, 4 midside nodes), STRI65 (3 corners, 3 midside): the smoothed shells.
// Connection nodes (a node label or a node set name, sets resolved through `*NSET` — with
// GENERATE, nested set names, ELSET= — and `*ELSET`): `*BOUNDARY` and `*CLOAD` (first field),
// `*COUPLING` (REF NODE and the SURFACE's nodes, `*SURFACE` of TYPE=NODE or ELEMENT),
// `*KINEMATIC COUPLING` (REF NODE, first field), `*RIGID BODY` (REF NODE, ELSET, PIN NSET, TIE
// NSET), `*MPC` (every node after the MPC type), `*EQUATION` (every term's node), and the nodes of
// every `*ELEMENT` of another TYPE (connectors, springs, dashpots, masses, beams, solids, ...),
// named "*ELEMENT TYPE=<type>". Every other keyword is kept as written.
#pragma once

#include <string>

#include "absl/status/statusor.h"
#include "core/deck/deck.h"
#include "core/deck/deck_source.h"

namespace shellsmooth::deck {

absl::StatusOr<Deck> ReadAbaqusDeck(std::string content, std::string name,
                                    const FileResolver* resolver);

}  // namespace shellsmooth::deck
