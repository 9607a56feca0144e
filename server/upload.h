// Assembly and decoding of an upload stream (service.proto UploadPart): the spec first, then
// geometry and mesh chunks, each payload either raw file bytes (format in its first chunk) or
// packed MeshDocument chunks (entities in the first one, blocks appended), never mixed.
//
// Memory (docs/api.md "Memory and admission"): every chunk is reserved in the server's memory
// budget before it is kept (file bytes appended once, document chunks kept as received, never
// merged or re-serialised), and the content hash is computed as the chunks stream in. Decoding
// reserves its estimated peak (server/memory_estimate.h) before it starts.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "core/brep/brep.h"
#include "core/cad/cad_format.h"
#include "core/deck/deck.h"
#include "core/mesh/shell_mesh.h"
#include "core/selection/named_sets.h"
#include "server/content_hash.h"
#include "server/memory_budget.h"
#include "shellsmooth/v1/service.pb.h"

namespace shellsmooth::server {

// One assembled payload (geometry or mesh).
struct UploadPayload {
  enum class Kind { kNone, kFileBytes, kDocument };
  Kind kind = Kind::kNone;
  v1::FileFormat format = v1::FILE_FORMAT_UNSPECIFIED;  // kFileBytes
  std::string bytes;  // kFileBytes: concatenated chunks, possibly gzip (inflated when decoded)
  std::vector<v1::MeshDocument> documents;  // kDocument: the chunks as received
  int64_t decoded_bytes = 0;  // kDocument: what the chunks decode to (DecodedBytes)
  int64_t size = 0;           // bytes received for this payload (wire size of the chunks)
  int64_t chunks = 0;
  std::string content_hash;  // hex SHA-256 of the content (see UploadAssembler)
  // Largest inflated size of gzip file bytes (the upload limit less the other payload's size).
  int64_t inflate_limit = -1;
};

struct Upload {
  bool has_spec = false;
  v1::UploadSpec spec;
  UploadPayload geometry;
  UploadPayload mesh;
};

// Accepts the parts of one upload in order. Errors: INVALID_ARGUMENT (a part with nothing set,
// the spec not first or repeated, a payload mixing bytes and documents, raw bytes without a
// format in the first chunk, a format changing mid-stream, VTU or a deck as geometry, a CAD
// format (STEP, IGES, BREP) as mesh, entities
// after the first document chunk), TooLargeError when the total exceeds `max_bytes` (the
// server's --max-upload-bytes), and the memory budget's errors when a chunk cannot be reserved
// in `reservation` (a kUpload reservation the caller owns; it grows with every chunk kept);
// FAILED_PRECONDITION for a CAD geometry when the server is built without OpenCASCADE.
//
// Content hash: raw file bytes hash as themselves (the SHA-256 of the file); documents hash
// their arrays block by block (dimension, tag, lengths and the packed values), so the same
// blocks give the same hash however they are cut into chunks.
class UploadAssembler {
 public:
  UploadAssembler(int64_t max_bytes, MemoryBudget::Reservation* reservation)
      : max_bytes_(max_bytes), reservation_(reservation) {}
  // `require_spec`: the first part must be the spec (Smooth, SubmitJob); otherwise optional.
  // Document chunks are moved out of `part`.
  absl::Status Add(v1::UploadPart* part, bool require_spec);
  // Ends the stream; returns the upload (hashes finished).
  Upload Finish();
  int64_t total_bytes() const { return total_; }
  bool has_spec() const { return upload_.has_spec; }
  const v1::UploadSpec& spec() const { return upload_.spec; }

 private:
  absl::Status AddChunk(v1::DataChunk* chunk, const char* what, UploadPayload* payload,
                        Sha256* hash);

  const int64_t max_bytes_;
  MemoryBudget::Reservation* reservation_;
  int64_t total_ = 0;
  int64_t parts_ = 0;
  size_t next_capacity_ = 0;
  int64_t largest_chunk_ = 0;
  Upload upload_;
  Sha256 geometry_hash_, mesh_hash_;
};

// The shell mesh of a payload (MSH bytes, deck bytes — the deck's shells —, either
// gzip-compressed, or documents).
// First grows `decode` (a kDecode reservation) to the estimated peak of decoding (errors: the
// budget's), then decodes; the payload's bytes and chunks are released as they are consumed.
// Errors name the node / element / entity (the core's messages, source name "mesh upload");
// gzip inflating beyond payload.inflate_limit is a TooLargeError.
// `sets` (may be null): the payload's named sets (core/selection/named_sets.h, source "mesh
// upload": MSH physical groups, a deck's sets), their bytes grown into `decode` too.
absl::StatusOr<ShellMesh> DecodeMesh(UploadPayload& payload, MemoryBudget::Reservation* decode,
                                     InputSets* sets = nullptr);

// The whole deck of a payload in a deck format (FILE_FORMAT_NASTRAN, _LSDYNA, _ABAQUS; possibly
// gzip), read from memory (server/deck_job.h ReadUploadedDeck: includes refused, a content of
// another format refused), its decoding peak reserved in `decode` first. The payload's bytes
// become the deck's text (moved).
absl::StatusOr<deck::Deck> DecodeDeck(UploadPayload& payload, MemoryBudget::Reservation* decode);

// The CAD format of a file format (FILE_FORMAT_STEP / IGES / BREP); nullopt for the others.
std::optional<cad::CadFormat> CadFormatOf(v1::FileFormat format);

// The spec's geometry options (SmoothOptions.facet_deflection: finite and >= 0), checked before
// any payload byte is read; INVALID_ARGUMENT naming the field.
absl::Status CheckGeometryOptions(const v1::SmoothOptions& options);

// The key of a geometry payload in the geometry cache, which is also its geometry_hash: the
// content hash for a faceted geometry; for a CAD model the hex SHA-256 of its content hash and
// `options`' facet_deflection (the same bytes with another deflection are another geometry;
// unset and 0 are the same, the default). INVALID_ARGUMENT when facet_deflection is set (not 0)
// for a faceted geometry.
absl::StatusOr<std::string> GeometryKey(const UploadPayload& geometry,
                                        const v1::SmoothOptions& options);

// The B-rep of a geometry payload, as above: MSH bytes (possibly gzip-compressed) or documents
// as the faceted B-rep they hold; a CAD model (FILE_FORMAT_STEP / IGES / BREP, possibly gzip)
// tessellated with chordal deflection `facet_deflection` (core/cad/cad_geometry.h
// ReadCadGeometry: the Brep's chordal_deflection and cad_diagonal set). Errors name the
// "geometry upload"; a CAD model on a server built without OpenCASCADE is FAILED_PRECONDITION;
// facet_deflection not 0 for a faceted geometry is INVALID_ARGUMENT.
absl::StatusOr<Brep> DecodeGeometry(UploadPayload& payload, MemoryBudget::Reservation* decode,
                                    double facet_deflection = 0.0);

// The format a result should have: `requested`, else the mesh's input format (documents: MSH).
v1::FileFormat ResultFormat(v1::FileFormat requested, const UploadPayload& mesh);

}  // namespace shellsmooth::server
