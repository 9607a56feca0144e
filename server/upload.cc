#include "server/upload.h"

#include <cmath>

#include "absl/strings/str_cat.h"
#include "core/brep/brep_builder.h"
#include "core/cad/cad_geometry.h"
#include "core/common/gzip.h"
#include "core/common/status_macros.h"
#include "core/io/msh_reader.h"
#include "core/deck/deck_mesh.h"
#include "core/mesh/mesh_builder.h"
#include "proto/convert/smoothing_convert.h"
#include "server/byte_size.h"
#include "server/deck_job.h"
#include "server/held_nodes.h"
#include "server/memory_estimate.h"
#include "server/status_mapping.h"

namespace shellsmooth::server {
namespace {

// absl::string_view is not std::string_view in Debian's Abseil build.
absl::string_view AV(std::string_view s) { return absl::string_view(s.data(), s.size()); }

template <typename T>
void HashValue(Sha256* hash, T value) {
  hash->Update(std::string_view(reinterpret_cast<const char*>(&value), sizeof(T)));
}

template <typename T>
void HashArray(Sha256* hash, const google::protobuf::RepeatedField<T>& values) {
  HashValue<int64_t>(hash, values.size());
  hash->Update(std::string_view(reinterpret_cast<const char*>(values.data()),
                                sizeof(T) * static_cast<size_t>(values.size())));
}

// The arrays of a document chunk, block by block, with their lengths (no re-serialisation).
void HashDocument(Sha256* hash, const v1::MeshDocument& doc) {
  if (doc.has_entities()) {
    hash->Update("E");
    for (const v1::PointEntity& p : doc.entities().points()) {
      HashValue(hash, p.tag());
      for (double v : {p.x(), p.y(), p.z()}) HashValue(hash, v);
    }
    hash->Update("C");
    for (const v1::CurveEntity& c : doc.entities().curves()) {
      HashValue(hash, c.tag());
      HashArray(hash, c.bounding_points());
    }
    hash->Update("S");
    for (const v1::SurfaceEntity& s : doc.entities().surfaces()) {
      HashValue(hash, s.tag());
      HashArray(hash, s.bounding_curves());
    }
  }
  for (const v1::NodeBlock& b : doc.node_blocks()) {
    hash->Update("N");
    HashValue(hash, b.entity_dim());
    HashValue(hash, b.entity_tag());
    HashArray(hash, b.tags());
    HashArray(hash, b.xyz());
  }
  for (const v1::ElementBlock& b : doc.element_blocks()) {
    hash->Update("L");
    HashValue(hash, b.entity_dim());
    HashValue(hash, b.entity_tag());
    HashValue(hash, b.element_type());
    HashArray(hash, b.tags());
    HashArray(hash, b.node_tags());
  }
}

}  // namespace

absl::Status UploadAssembler::Add(v1::UploadPart* part, bool require_spec) {
  const int64_t index = parts_++;
  switch (part->part_case()) {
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
      upload_.spec.Swap(part->mutable_spec());
      return absl::OkStatus();
    case v1::UploadPart::kGeometry:
    case v1::UploadPart::kMesh:
      if (require_spec && !upload_.has_spec) {
        return absl::InvalidArgumentError(
            "upload part 0: the first message must be the spec (options)");
      }
      if (part->part_case() == v1::UploadPart::kGeometry) {
        return AddChunk(part->mutable_geometry(), "geometry", &upload_.geometry, &geometry_hash_);
      }
      return AddChunk(part->mutable_mesh(), "mesh", &upload_.mesh, &mesh_hash_);
    case v1::UploadPart::PART_NOT_SET:
      break;
  }
  return absl::InvalidArgumentError(
      absl::StrCat("upload part ", index, ": empty message (none of spec, geometry, mesh set)"));
}

absl::Status UploadAssembler::AddChunk(v1::DataChunk* chunk, const char* what,
                                       UploadPayload* payload, Sha256* hash) {
  const std::string where = absl::StrCat(what, " chunk ", payload->chunks);
  int64_t size = 0;
  int64_t held = 0;  // what keeping the chunk costs in memory
  switch (chunk->data_case()) {
    case v1::DataChunk::kFileBytes: {
      if (payload->kind == UploadPayload::Kind::kDocument) {
        return absl::InvalidArgumentError(
            absl::StrCat(where, ": file bytes after MeshDocument chunks (do not mix)"));
      }
      if (payload->kind == UploadPayload::Kind::kNone) {
        if (chunk->format() == v1::FILE_FORMAT_UNSPECIFIED) {
          return absl::InvalidArgumentError(
              absl::StrCat(where, ": the first file-bytes chunk must name its format"));
        }
        if (!v1::FileFormat_IsValid(chunk->format())) {
          return absl::InvalidArgumentError(
              absl::StrCat(where, ": unknown file format ", chunk->format()));
        }
        if (chunk->format() == v1::FILE_FORMAT_VTU) {
          return absl::InvalidArgumentError(
              absl::StrCat(where, ": VTU is an output format only; send MSH or a deck (Nastran, LS-DYNA, Abaqus)"));
        }
        const bool cad = CadFormatOf(chunk->format()).has_value();
        if (std::string_view(what) == "geometry") {
          if (chunk->format() != v1::FILE_FORMAT_MSH && !cad) {
            return absl::InvalidArgumentError(absl::StrCat(
                where, ": the geometry must be a Gmsh MSH faceted B-rep or a CAD model "
                       "(FILE_FORMAT_STEP, FILE_FORMAT_IGES, FILE_FORMAT_BREP), not ",
                v1::FileFormat_Name(chunk->format())));
          }
          if (cad && !cad::CadReaderAvailable()) {
            return absl::FailedPreconditionError(absl::StrCat(
                where, ": ", v1::FileFormat_Name(chunk->format()),
                ": this server is built without OpenCASCADE and reads no CAD geometry (send a "
                "faceted MSH geometry)"));
          }
        } else if (cad) {
          return absl::InvalidArgumentError(absl::StrCat(
              where, ": ", v1::FileFormat_Name(chunk->format()),
              " is a CAD geometry format; a mesh upload is MSH or a deck (Nastran, LS-DYNA, "
              "Abaqus)"));
        }
      } else if (chunk->format() != v1::FILE_FORMAT_UNSPECIFIED &&
                 chunk->format() != payload->format) {
        return absl::InvalidArgumentError(absl::StrCat(where, ": format changed mid-stream"));
      }
      size = static_cast<int64_t>(chunk->file_bytes().size());
      // The string's capacity is what it costs: grown here, by doubling, and reserved as such.
      const size_t needed = payload->bytes.size() + chunk->file_bytes().size();
      if (needed > payload->bytes.capacity()) {
        const size_t capacity = std::max(needed, 2 * payload->bytes.capacity());
        held = static_cast<int64_t>(capacity - payload->bytes.capacity());
        next_capacity_ = capacity;
      }
      break;
    }
    case v1::DataChunk::kDocument:
      if (payload->kind == UploadPayload::Kind::kFileBytes) {
        return absl::InvalidArgumentError(
            absl::StrCat(where, ": MeshDocument after file-bytes chunks (do not mix)"));
      }
      if (payload->kind == UploadPayload::Kind::kDocument && chunk->document().has_entities()) {
        return absl::InvalidArgumentError(
            absl::StrCat(where, ": entities are allowed in the first chunk only"));
      }
      size = static_cast<int64_t>(chunk->document().ByteSizeLong());
      held = static_cast<int64_t>(chunk->document().SpaceUsedLong());
      break;
    case v1::DataChunk::DATA_NOT_SET:
      return absl::InvalidArgumentError(absl::StrCat(where, ": empty chunk (no data set)"));
  }
  if (total_ + size > max_bytes_) {
    return TooLargeError(
        absl::StrCat("upload exceeds the server limit of ", FormatBytes(max_bytes_),
                     " (--max-upload-bytes) at ", where,
                     ": too large for this server (send a smaller input, or use a server with a "
                     "larger limit)"),
        "--max-upload-bytes", total_ + size, max_bytes_);
  }
  // The message the call reads into is as large as the largest chunk so far.
  if (size > largest_chunk_) {
    held += size - largest_chunk_;
    largest_chunk_ = size;
  }
  // Before the chunk is kept: a chunk the budget cannot hold stops the upload here.
  RETURN_IF_ERROR(reservation_->Grow(held, absl::StrCat("this upload (", where, ")")));
  total_ += size;
  payload->size += size;
  ++payload->chunks;
  if (chunk->data_case() == v1::DataChunk::kFileBytes) {
    if (payload->kind == UploadPayload::Kind::kNone) {
      payload->kind = UploadPayload::Kind::kFileBytes;
      payload->format = chunk->format();
    }
    hash->Update(chunk->file_bytes());
    if (held > 0) payload->bytes.reserve(next_capacity_);
    payload->bytes.append(chunk->file_bytes());
  } else {
    payload->kind = UploadPayload::Kind::kDocument;
    payload->format = v1::FILE_FORMAT_MSH;
    HashDocument(hash, chunk->document());
    payload->decoded_bytes += DecodedBytes(chunk->document());
    payload->documents.emplace_back().Swap(chunk->mutable_document());
  }
  return absl::OkStatus();
}

Upload UploadAssembler::Finish() {
  for (auto [p, hash] : {std::pair{&upload_.geometry, &geometry_hash_},
                         std::pair{&upload_.mesh, &mesh_hash_}}) {
    // A gzip payload may inflate into what the limit leaves beside the other payload.
    p->inflate_limit = max_bytes_ - (total_ - p->size);
    if (p->kind != UploadPayload::Kind::kNone) p->content_hash = hash->HexDigest();
  }
  return std::move(upload_);
}

namespace {

// Reserves the decoding peak of `payload`, then returns its document (file bytes parsed as
// MSH, inflated first when gzip, or the chunks converted one by one and released).
absl::StatusOr<MshDocument> DecodeMshDocument(UploadPayload& payload, std::string_view name,
                                              bool geometry, MemoryBudget::Reservation* decode) {
  if (payload.kind == UploadPayload::Kind::kDocument) {
    RETURN_IF_ERROR(decode->Grow(EstimateDocumentDecode(payload.decoded_bytes).peak_bytes,
                                 absl::StrCat("decoding the ", std::string(name))));
    MshDocument doc;
    for (size_t c = 0; c < payload.documents.size(); ++c) {
      absl::Status appended =
          AppendFromProto(payload.documents[c], static_cast<int64_t>(c), &doc);
      if (!appended.ok()) {
        return absl::Status(appended.code(), absl::StrCat(std::string(name), ": ", appended.message()));
      }
      v1::MeshDocument().Swap(&payload.documents[c]);  // free the chunk now
    }
    payload.documents.clear();
    return doc;
  }
  ASSIGN_OR_RETURN(DecodeCost cost, EstimateFileDecode(payload.bytes, payload.format, geometry,
                                                       payload.inflate_limit, AV(name)));
  RETURN_IF_ERROR(decode->Grow(cost.peak_bytes, absl::StrCat("decoding the ", std::string(name), " (",
                                                             FormatBytes(payload.size), ")")));
  std::string inflated;
  if (IsGzip(payload.bytes)) {
    ASSIGN_OR_RETURN(inflated, InflateGzip(payload.bytes, cost.inflated_bytes, name));
    std::string().swap(payload.bytes);
  }
  const std::string& content = inflated.empty() ? payload.bytes : inflated;
  // A deck declared as MSH: say so rather than fail somewhere in the MSH parser.
  int64_t line = 0;
  if (const v1::FileFormat looks = SniffFormat(content, &line);
      looks != v1::FILE_FORMAT_UNSPECIFIED && looks != v1::FILE_FORMAT_MSH) {
    return absl::InvalidArgumentError(absl::StrCat(
        std::string(name), ": declared FILE_FORMAT_MSH but the content is a ",
        v1::FileFormat_Name(looks), " deck (line ", line, "); send it with its own format"));
  }
  return ReadMsh(content, name);
}

}  // namespace

absl::StatusOr<ShellMesh> DecodeMesh(UploadPayload& payload, MemoryBudget::Reservation* decode,
                                     InputSets* sets) {
  constexpr std::string_view kName = "mesh upload";
  // The named sets into `sets`, their bytes reserved.
  auto keep_sets = [&](InputSets read) -> absl::Status {
    RETURN_IF_ERROR(decode->Grow(InputSetsBytes(read), "the named sets of the mesh upload"));
    *sets = std::move(read);
    return absl::OkStatus();
  };
  if (payload.kind == UploadPayload::Kind::kNone) {
    return absl::InvalidArgumentError("the upload has no mesh (send mesh chunks)");
  }
  if (payload.kind == UploadPayload::Kind::kFileBytes && DeckFormatOf(payload.format).has_value()) {
    // A deck's shell mesh (EvaluateQuality); smoothing jobs keep the whole deck (DecodeDeck).
    ASSIGN_OR_RETURN(deck::Deck deck, DecodeDeck(payload, decode));
    ASSIGN_OR_RETURN(deck::DeckMesh mesh, deck::BuildDeckMesh(deck));
    if (sets != nullptr) RETURN_IF_ERROR(keep_sets(DeckSets(deck)));
    return std::move(mesh.mesh);
  }
  ASSIGN_OR_RETURN(MshDocument doc, DecodeMshDocument(payload, kName, false, decode));
  if (sets != nullptr) RETURN_IF_ERROR(keep_sets(MshSets(doc, std::string(kName))));
  return BuildShellMesh(doc, kName);
}

absl::StatusOr<deck::Deck> DecodeDeck(UploadPayload& payload, MemoryBudget::Reservation* decode) {
  constexpr std::string_view kName = "mesh upload";
  if (payload.kind != UploadPayload::Kind::kFileBytes || !DeckFormatOf(payload.format)) {
    return absl::InvalidArgumentError("the mesh upload is not a deck (send file bytes in a deck format)");
  }
  ASSIGN_OR_RETURN(DecodeCost cost, EstimateFileDecode(payload.bytes, payload.format, false,
                                                       payload.inflate_limit, AV(kName)));
  RETURN_IF_ERROR(decode->Grow(cost.peak_bytes, absl::StrCat("decoding the mesh upload (",
                                                             FormatBytes(payload.size), ")")));
  std::string content;
  if (IsGzip(payload.bytes)) {
    ASSIGN_OR_RETURN(content, InflateGzip(payload.bytes, cost.inflated_bytes, kName));
    std::string().swap(payload.bytes);
  } else {
    content = std::move(payload.bytes);  // the deck keeps the bytes: moved, not copied
    payload.bytes = std::string();
  }
  return ReadUploadedDeck(std::move(content), std::string(kName), payload.format);
}

std::optional<cad::CadFormat> CadFormatOf(v1::FileFormat format) {
  switch (format) {
    case v1::FILE_FORMAT_STEP: return cad::CadFormat::kStep;
    case v1::FILE_FORMAT_IGES: return cad::CadFormat::kIges;
    case v1::FILE_FORMAT_BREP: return cad::CadFormat::kBrep;
    default: return std::nullopt;
  }
}

absl::Status CheckGeometryOptions(const v1::SmoothOptions& options) {
  const double d = options.facet_deflection();
  if (!std::isfinite(d) || d < 0.0) {
    return absl::InvalidArgumentError(absl::StrCat(
        "spec.options.facet_deflection: must be a finite length >= 0 (model units; 0: the "
        "default), got ",
        d));
  }
  return absl::OkStatus();
}

namespace {

bool IsCadPayload(const UploadPayload& payload) {
  return payload.kind == UploadPayload::Kind::kFileBytes && CadFormatOf(payload.format).has_value();
}

absl::Status CheckFacetedDeflection(double facet_deflection) {
  if (facet_deflection == 0.0) return absl::OkStatus();
  return absl::InvalidArgumentError(absl::StrCat(
      "spec.options.facet_deflection (", facet_deflection,
      ") applies to a CAD geometry upload (FILE_FORMAT_STEP, IGES, BREP); this geometry upload "
      "is a faceted MSH B-rep"));
}

}  // namespace

absl::StatusOr<std::string> GeometryKey(const UploadPayload& geometry,
                                        const v1::SmoothOptions& options) {
  const double deflection = options.facet_deflection();
  if (!IsCadPayload(geometry)) {
    RETURN_IF_ERROR(CheckFacetedDeflection(deflection));
    return geometry.content_hash;
  }
  Sha256 key;
  key.Update("shellsmooth CAD geometry\n");
  key.Update(geometry.content_hash);
  key.Update("\nfacet_deflection\n");
  key.Update(std::string_view(reinterpret_cast<const char*>(&deflection), sizeof(deflection)));
  return key.HexDigest();
}

absl::StatusOr<Brep> DecodeGeometry(UploadPayload& payload, MemoryBudget::Reservation* decode,
                                    double facet_deflection) {
  constexpr std::string_view kName = "geometry upload";
  if (payload.kind == UploadPayload::Kind::kNone) {
    return absl::InvalidArgumentError(
        "the upload has no geometry (send geometry chunks or name a geometry_hash)");
  }
  if (IsCadPayload(payload)) {
    ASSIGN_OR_RETURN(DecodeCost cost, EstimateFileDecode(payload.bytes, payload.format, true,
                                                         payload.inflate_limit, AV(kName)));
    RETURN_IF_ERROR(decode->Grow(cost.peak_bytes, absl::StrCat("reading the CAD geometry upload (",
                                                               FormatBytes(payload.size), ")")));
    std::string content;
    if (IsGzip(payload.bytes)) {
      ASSIGN_OR_RETURN(content, InflateGzip(payload.bytes, cost.inflated_bytes, kName));
    } else {
      content = std::move(payload.bytes);
    }
    payload.bytes = std::string();
    return cad::ReadCadGeometry(content, std::string(kName), *CadFormatOf(payload.format),
                                facet_deflection);
  }
  RETURN_IF_ERROR(CheckFacetedDeflection(facet_deflection));
  ASSIGN_OR_RETURN(MshDocument doc, DecodeMshDocument(payload, kName, true, decode));
  return BuildBrep(doc, kName);
}

v1::FileFormat ResultFormat(v1::FileFormat requested, const UploadPayload& mesh) {
  if (requested != v1::FILE_FORMAT_UNSPECIFIED) return requested;
  if (mesh.kind == UploadPayload::Kind::kFileBytes) return mesh.format;
  return v1::FILE_FORMAT_MSH;
}

}  // namespace shellsmooth::server
