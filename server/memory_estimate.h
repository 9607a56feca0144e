// Memory estimates behind admission (docs/api.md "Memory and admission", docs/formats.md
// "Memory"): what decoding an upload will peak at, what a decoded model holds, what a job on it
// needs while it runs and how large its result file can be. Each is an upper bound for the
// inputs the tests measure (tests/server/memory_estimate_test.cc: the bundled cases and
// adversarial files), so a reservation made from it covers the allocation that follows.
#pragma once

#include <cstdint>
#include <string_view>

#include "absl/strings/string_view.h"

#include "absl/status/statusor.h"
#include "core/brep/brep.h"
#include "core/deck/deck.h"
#include "core/deck/deck_mesh.h"
#include "core/mesh/shell_mesh.h"
#include "shellsmooth/v1/mesh.pb.h"

namespace shellsmooth::server {

// What decoding one payload costs.
struct DecodeCost {
  int64_t inflated_bytes = 0;  // the file bytes after gzip inflation (= the bytes when plain)
  int64_t peak_bytes = 0;      // peak heap of inflating, parsing and building the model
};

// Scans file bytes (inflating gzip piece by piece, keeping nothing): their inflated size and
// the decoders' peak, from counts a pass over the bytes gives (ASCII MSH: whitespace-separated
// numbers; binary MSH: bytes; decks: bytes and lines that are not blank; CAD models: bytes, with
// a fixed allowance for the tessellation, see memory_estimate.cc). Gzip beyond `inflate_limit`
// bytes (or the ratio bound of core/common/gzip.h) is a TooLargeError naming
// --max-upload-bytes; corrupt gzip INVALID_ARGUMENT naming `source`.
absl::StatusOr<DecodeCost> EstimateFileDecode(std::string_view bytes, v1::FileFormat format,
                                              bool geometry, int64_t inflate_limit,
                                              absl::string_view source);
// Packed documents: from the array lengths (`decoded_bytes`, the sum of DecodedBytes).
DecodeCost EstimateDocumentDecode(int64_t decoded_bytes);

// Bytes held by a decoded mesh / B-rep (array sizes and indexes).
int64_t ModelBytes(const ShellMesh& mesh);
int64_t ModelBytes(const Brep& brep);
// Bytes held by a deck read whole (its text, nodes, shells, references, indexes) and by the
// deck-to-mesh maps of its shell mesh.
int64_t ModelBytes(const deck::Deck& deck);
int64_t ModelBytes(const deck::DeckMesh& mesh);
// Upper bound of the deck written back (the text as read, every node's coordinate fields
// rewritten at their longest).
int64_t EstimateDeckResultBytes(const deck::Deck& deck);

// Peak a job needs beyond its inputs while it runs: the smoothing state on `mesh`, the
// initialisation of `brep` when it is not prepared yet (null when it is), and the result
// encoding (twice `result_bytes`: the stream and the string).
int64_t EstimateJobBytes(const ShellMesh& mesh, const Brep* brep_to_prepare, int64_t result_bytes);
// Peak of a quality evaluation of `mesh`.
int64_t EstimateEvaluationBytes(const ShellMesh& mesh);
// Bytes an initialised geometry holds (the cache's cost of an entry), from its B-rep.
int64_t EstimatePreparedBytes(const Brep& brep);

// Upper bound of the size of the result file of `mesh` in `format` (MSH ASCII, Nastran large
// field, VTU with the quality arrays): the longest line a node and an element can take.
int64_t EstimateResultBytes(const ShellMesh& mesh, v1::FileFormat format);

}  // namespace shellsmooth::server
