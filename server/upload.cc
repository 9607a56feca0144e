#include "server/upload.h"

#include "absl/strings/str_cat.h"
#include "core/brep/brep_builder.h"
#include "core/common/gzip.h"
#include "core/common/status_macros.h"
#include "core/io/msh_reader.h"
#include "core/io/nastran_reader.h"
#include "core/mesh/mesh_builder.h"
#include "proto/convert/smoothing_convert.h"
#include "server/sha256.h"

namespace shellsmooth::server {

absl::Status UploadAssembler::Add(const v1::UploadPart& part, bool require_spec) {
  const int64_t index = parts_++;
  switch (part.part_case()) {
    case v1::UploadPart::kSpec:
      if (upload_.has_spec) {
        return absl::InvalidArgumentError(
            absl::StrCat("upload part ", index, ": the spec was already sent"));
      }
      if (index != 0) {
        return absl::InvalidArgumentError(
            absl::StrCat("upload part ", index, ": the spec must be the first message"));
      }
      upload_.has_spec = true;
      upload_.spec = part.spec();
      return absl::OkStatus();
    case v1::UploadPart::kGeometry:
    case v1::UploadPart::kMesh:
      if (require_spec && !upload_.has_spec) {
        return absl::InvalidArgumentError(
            "upload part 0: the first message must be the spec (options)");
      }
      if (part.part_case() == v1::UploadPart::kGeometry) {
        return AddChunk(part.geometry(), "geometry", &upload_.geometry);
      }
      return AddChunk(part.mesh(), "mesh", &upload_.mesh);
    case v1::UploadPart::PART_NOT_SET:
      break;
  }
  return absl::InvalidArgumentError(
      absl::StrCat("upload part ", index, ": empty message (none of spec, geometry, mesh set)"));
}

absl::Status UploadAssembler::AddChunk(const v1::DataChunk& chunk, const char* what,
                                       UploadPayload* payload) {
  const std::string where = absl::StrCat(what, " chunk ", payload->chunks);
  int64_t size = 0;
  switch (chunk.data_case()) {
    case v1::DataChunk::kFileBytes: {
      if (payload->kind == UploadPayload::Kind::kDocument) {
        return absl::InvalidArgumentError(
            absl::StrCat(where, ": file bytes after MeshDocument chunks (do not mix)"));
      }
      if (payload->kind == UploadPayload::Kind::kNone) {
        if (chunk.format() == v1::FILE_FORMAT_UNSPECIFIED) {
          return absl::InvalidArgumentError(
              absl::StrCat(where, ": the first file-bytes chunk must name its format"));
        }
        if (!v1::FileFormat_IsValid(chunk.format())) {
          return absl::InvalidArgumentError(
              absl::StrCat(where, ": unknown file format ", chunk.format()));
        }
        if (chunk.format() == v1::FILE_FORMAT_VTU) {
          return absl::InvalidArgumentError(
              absl::StrCat(where, ": VTU is an output format only; send MSH or Nastran"));
        }
        if (std::string_view(what) == "geometry" && chunk.format() != v1::FILE_FORMAT_MSH) {
          return absl::InvalidArgumentError(
              absl::StrCat(where, ": the geometry must be a Gmsh MSH faceted B-rep"));
        }
        payload->kind = UploadPayload::Kind::kFileBytes;
        payload->format = chunk.format();
      } else if (chunk.format() != v1::FILE_FORMAT_UNSPECIFIED &&
                 chunk.format() != payload->format) {
        return absl::InvalidArgumentError(
            absl::StrCat(where, ": format changed mid-stream"));
      }
      size = static_cast<int64_t>(chunk.file_bytes().size());
      break;
    }
    case v1::DataChunk::kDocument:
      if (payload->kind == UploadPayload::Kind::kFileBytes) {
        return absl::InvalidArgumentError(
            absl::StrCat(where, ": MeshDocument after file-bytes chunks (do not mix)"));
      }
      if (payload->kind == UploadPayload::Kind::kDocument && chunk.document().has_entities()) {
        return absl::InvalidArgumentError(
            absl::StrCat(where, ": entities are allowed in the first chunk only"));
      }
      payload->kind = UploadPayload::Kind::kDocument;
      payload->format = v1::FILE_FORMAT_MSH;
      size = static_cast<int64_t>(chunk.document().ByteSizeLong());
      break;
    case v1::DataChunk::DATA_NOT_SET:
      return absl::InvalidArgumentError(absl::StrCat(where, ": empty chunk (no data set)"));
  }
  if (total_ + size > max_bytes_) {
    return absl::ResourceExhaustedError(
        absl::StrCat("upload exceeds the server limit of ", max_bytes_,
                     " bytes (--max-upload-bytes) at ", where));
  }
  total_ += size;
  payload->size += size;
  ++payload->chunks;
  if (payload->kind == UploadPayload::Kind::kFileBytes) {
    payload->bytes.append(chunk.file_bytes());
  } else {
    payload->document.MergeFrom(chunk.document());
  }
  return absl::OkStatus();
}

Upload UploadAssembler::Finish() {
  for (UploadPayload* p : {&upload_.geometry, &upload_.mesh}) {
    // A gzip payload may inflate into what the limit leaves beside the other payload.
    p->inflate_limit = max_bytes_ - (total_ - p->size);
    if (p->kind == UploadPayload::Kind::kFileBytes) {
      p->content_hash = Sha256Hex(p->bytes);
    } else if (p->kind == UploadPayload::Kind::kDocument) {
      std::string serialised;
      p->document.SerializeToString(&serialised);
      p->content_hash = Sha256Hex(serialised);
    }
  }
  return std::move(upload_);
}

namespace {

// The payload's file bytes: the received ones, or when they are gzip their inflated content
// in `storage` (bounded by payload.inflate_limit, so a gzip bomb gets the upload-limit error
// instead of the memory).
absl::StatusOr<std::string_view> FileBytes(const UploadPayload& payload, std::string_view name,
                                           std::string* storage) {
  if (!IsGzip(payload.bytes)) return std::string_view(payload.bytes);
  absl::StatusOr<std::string> inflated = InflateGzip(payload.bytes, payload.inflate_limit, name);
  if (absl::IsResourceExhausted(inflated.status())) {
    return absl::ResourceExhaustedError(absl::StrCat(
        inflated.status().message(),
        " (the server's --max-upload-bytes applies to the inflated size)"));
  }
  if (!inflated.ok()) return inflated.status();
  *storage = std::move(*inflated);
  return std::string_view(*storage);
}

}  // namespace

absl::StatusOr<ShellMesh> DecodeMesh(const UploadPayload& payload) {
  constexpr std::string_view kName = "mesh upload";
  switch (payload.kind) {
    case UploadPayload::Kind::kNone:
      return absl::InvalidArgumentError("the upload has no mesh (send mesh chunks)");
    case UploadPayload::Kind::kDocument: {
      ASSIGN_OR_RETURN(MshDocument doc, FromProto(payload.document));
      return BuildShellMesh(doc, kName);
    }
    case UploadPayload::Kind::kFileBytes: {
      std::string storage;
      ASSIGN_OR_RETURN(const std::string_view bytes, FileBytes(payload, kName, &storage));
      if (payload.format == v1::FILE_FORMAT_NASTRAN) return ReadNastran(bytes, kName);
      ASSIGN_OR_RETURN(MshDocument doc, ReadMsh(bytes, kName));
      return BuildShellMesh(doc, kName);
    }
  }
  return absl::InternalError("unreachable payload kind");
}

absl::StatusOr<Brep> DecodeGeometry(const UploadPayload& payload) {
  constexpr std::string_view kName = "geometry upload";
  switch (payload.kind) {
    case UploadPayload::Kind::kNone:
      return absl::InvalidArgumentError(
          "the upload has no geometry (send geometry chunks or name a geometry_hash)");
    case UploadPayload::Kind::kDocument: {
      ASSIGN_OR_RETURN(MshDocument doc, FromProto(payload.document));
      return BuildBrep(doc, kName);
    }
    case UploadPayload::Kind::kFileBytes: {
      std::string storage;
      ASSIGN_OR_RETURN(const std::string_view bytes, FileBytes(payload, kName, &storage));
      ASSIGN_OR_RETURN(MshDocument doc, ReadMsh(bytes, kName));
      return BuildBrep(doc, kName);
    }
  }
  return absl::InternalError("unreachable payload kind");
}

v1::FileFormat ResultFormat(v1::FileFormat requested, const UploadPayload& mesh) {
  if (requested != v1::FILE_FORMAT_UNSPECIFIED) return requested;
  if (mesh.kind == UploadPayload::Kind::kFileBytes) return mesh.format;
  return v1::FILE_FORMAT_MSH;
}

}  // namespace shellsmooth::server
