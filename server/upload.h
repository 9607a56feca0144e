// Assembly and decoding of an upload stream (service.proto UploadPart): the spec first, then
// geometry and mesh chunks, each payload either raw file bytes (format in its first chunk) or
// packed MeshDocument chunks (entities in the first one, blocks appended), never mixed.
#pragma once

#include <cstdint>
#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "core/brep/brep.h"
#include "core/mesh/shell_mesh.h"
#include "shellsmooth/v1/service.pb.h"

namespace shellsmooth::server {

// One assembled payload (geometry or mesh).
struct UploadPayload {
  enum class Kind { kNone, kFileBytes, kDocument };
  Kind kind = Kind::kNone;
  v1::FileFormat format = v1::FILE_FORMAT_UNSPECIFIED;  // kFileBytes
  std::string bytes;  // kFileBytes: concatenated chunks, possibly gzip (inflated when decoded)
  v1::MeshDocument document;                              // kDocument: merged chunks
  int64_t size = 0;   // bytes received for this payload
  int64_t chunks = 0;
  std::string content_hash;  // hex SHA-256 of the received chunks (file bytes or serialised)
  // Largest inflated size of gzip file bytes (the upload limit less the other payload's size);
  // negative: only the ratio bound of core/common/gzip.h.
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
// format in the first chunk, a format changing mid-stream, VTU or Nastran as geometry),
// RESOURCE_EXHAUSTED when the total exceeds `max_bytes` (the server's --max-upload-bytes).
class UploadAssembler {
 public:
  explicit UploadAssembler(int64_t max_bytes) : max_bytes_(max_bytes) {}
  // `require_spec`: the first part must be the spec (Smooth, SubmitJob); otherwise optional.
  absl::Status Add(const v1::UploadPart& part, bool require_spec);
  // Ends the stream; returns the upload (hashes computed).
  Upload Finish();
  int64_t total_bytes() const { return total_; }

 private:
  absl::Status AddChunk(const v1::DataChunk& chunk, const char* what, UploadPayload* payload);

  const int64_t max_bytes_;
  int64_t total_ = 0;
  int64_t parts_ = 0;
  Upload upload_;
  std::string geometry_hash_state_, mesh_hash_state_;
};

// The shell mesh of a payload (MSH bytes, Nastran bytes, either gzip-compressed, or a
// MeshDocument). Errors name the node / element / entity (the core's messages, source name
// "mesh upload"); gzip inflating beyond payload.inflate_limit is RESOURCE_EXHAUSTED.
absl::StatusOr<ShellMesh> DecodeMesh(const UploadPayload& payload);

// The faceted B-rep of a payload (MSH bytes, possibly gzip-compressed, or a MeshDocument).
absl::StatusOr<Brep> DecodeGeometry(const UploadPayload& payload);

// The format a result should have: `requested`, else the mesh's input format (documents: MSH).
v1::FileFormat ResultFormat(v1::FileFormat requested, const UploadPayload& mesh);

}  // namespace shellsmooth::server
