#include "server/memory_estimate.h"

#include <zlib.h>

#include <algorithm>
#include <array>
#include <limits>

#include "absl/strings/str_cat.h"
#include "core/common/gzip.h"
#include "server/byte_size.h"
#include "server/status_mapping.h"

namespace shellsmooth::server {
namespace {

// Peak heap per unit a pass over the bytes counts, measured on the bundled cases and on the
// adversarial files of tests/io_memory and tests/server/memory_estimate_test.cc (docs/formats.md
// "Memory"): an ASCII MSH number costs at most 8 bytes in the document and about as much again
// in the mesh or B-rep built from it, with the vectors' growth on top; binary MSH numbers are 8
// bytes on both sides.
constexpr int64_t kMshAsciiPerNumber = 64;
constexpr int64_t kMshBinaryPerByte = 4;
// A deck (core/deck, any format) read whole: the text it keeps (the input, moved in) plus the
// parser's transients (under 1.7 x the input for set and continuation lines,
// tests/io_decks/deck_memory_test.cc), and per line that can hold one a node (about 200 bytes
// with its index entry) or shell (70), a reference and its shell-mesh node or element
// (docs/formats.md "Analysis decks" Memory; measured: at most 370 bytes per such line on the
// shortest node and shell lines).
// References (set members, constraint nodes) before they are resolved: 16 bytes each in a vector
// that doubles, so up to 32 bytes per reference of at least 4 input bytes when they are distinct
// (8 per byte, in kDeckPerByte), and repeated ones are compacted at 2^20 entries (under 32 MiB).
constexpr int64_t kDeckPerByte = 12;
constexpr int64_t kDeckRepeatedReferencesPerByte = 16;
constexpr int64_t kDeckRepeatedReferencesCap = int64_t{32} << 20;
constexpr int64_t kDeckPerLine = 480;
constexpr int64_t kDocumentPerDecodedByte = 4;
// A CAD model (FILE_FORMAT_STEP / IGES / BREP) read through OpenCASCADE and tessellated
// (core/cad): the file's entity graph, the transferred shape, the triangulation, the document
// and the Brep built from it. The parse costs per input byte; the tessellation's size depends on
// the facet deflection and the model's curvature, unknown before the model is read, and gets a
// fixed allowance. Measured on the bundled linkrods STEP model (1.8 MB, resident-set growth,
// tests/server/memory_estimate_test.cc; docs/benchmarks.md): a peak of at most 27 MB at
// deflections from the default down to 0.0005 mm (19k facet points), so the bound below (89 MB
// for it) holds with a margin of 3x. The allowance covers a tessellation some 25 times the
// default's; a deflection far below the default can exceed the bound while the model is read
// (the B-rep is then booked at its real size, ModelBytes, before it is kept, and refused when
// the budget cannot hold it).
constexpr int64_t kCadPerByte = 32;
constexpr int64_t kCadFixedBytes = int64_t{32} << 20;
constexpr int64_t kFixedDecodeBytes = int64_t{1} << 20;

// Counts, over the bytes fed piece by piece, what the estimate needs.
class Scanner {
 public:
  explicit Scanner(v1::FileFormat format) : format_(format) {}

  void Feed(std::string_view piece) {
    if (IsCad()) return;  // costed by bytes
    if (format_ == v1::FILE_FORMAT_NASTRAN || format_ == v1::FILE_FORMAT_LSDYNA ||
        format_ == v1::FILE_FORMAT_ABAQUS) {
      // The lines that can hold a node or a shell: Nastran, a line that starts a card (field 1
      // not blank, '+', '*', '$' or ','; continuations add no node); keyword decks, a data line
      // (its first non-blank character not '$' or '*', a comment or a keyword). Other lines
      // cost what their bytes do (set lines: references, de-duplicated as they accumulate).
      const bool nastran = format_ == v1::FILE_FORMAT_NASTRAN;
      for (char c : piece) {
        if (c == '\n') {
          at_line_start_ = true;
          continue;
        }
        if (!at_line_start_) continue;
        if (c == ' ' || c == '\t' || c == '\r') {
          if (nastran) at_line_start_ = false;  // field 1 blank
          continue;
        }
        if (c != '$' && c != '*' && (!nastran || (c != '+' && c != ','))) ++units_;
        at_line_start_ = false;
      }
      return;
    }
    // MSH: whitespace-separated tokens (an upper bound of the numbers of an ASCII file; binary
    // files are counted by bytes, see Finish).
    for (char c : piece) {
      const bool space = c == ' ' || c == '\n' || c == '\r' || c == '\t';
      if (!space && in_space_) ++units_;
      in_space_ = space;
    }
    if (!header_.full()) header_.Append(piece);
  }

  int64_t PeakBytes(int64_t bytes) const {
    if (IsCad()) return kCadFixedBytes + kCadPerByte * bytes;
    if (format_ == v1::FILE_FORMAT_NASTRAN || format_ == v1::FILE_FORMAT_LSDYNA ||
        format_ == v1::FILE_FORMAT_ABAQUS) {
      return kFixedDecodeBytes + kDeckPerByte * bytes +
             std::min(kDeckRepeatedReferencesPerByte * bytes, kDeckRepeatedReferencesCap) +
             kDeckPerLine * units_;
    }
    if (header_.binary()) return kFixedDecodeBytes + kMshBinaryPerByte * bytes;
    return kFixedDecodeBytes + kMshAsciiPerNumber * units_;
  }

 private:
  // The first bytes, enough to read "$MeshFormat\n4.1 1 8": is the file binary?
  struct Header {
    std::string text;
    bool full() const { return text.size() >= 64; }
    void Append(std::string_view piece) {
      text.append(piece.substr(0, std::min(piece.size(), 64 - text.size())));
    }
    bool binary() const {
      const size_t at = text.find("$MeshFormat");
      if (at == std::string::npos) return false;
      size_t i = at + 11;
      auto skip = [&] {
        while (i < text.size() && (text[i] == ' ' || text[i] == '\n' || text[i] == '\r')) ++i;
      };
      skip();
      while (i < text.size() && text[i] != ' ' && text[i] != '\n') ++i;  // version
      skip();
      return i < text.size() && text[i] == '1';
    }
  };

  bool IsCad() const {
    return format_ == v1::FILE_FORMAT_STEP || format_ == v1::FILE_FORMAT_IGES ||
           format_ == v1::FILE_FORMAT_BREP;
  }

  const v1::FileFormat format_;
  int64_t units_ = 0;
  bool in_space_ = true;
  bool at_line_start_ = true;
  Header header_;
};

}  // namespace

absl::StatusOr<DecodeCost> EstimateFileDecode(std::string_view bytes, v1::FileFormat format,
                                              bool geometry, int64_t inflate_limit,
                                              absl::string_view source) {
  (void)geometry;  // B-reps and meshes cost the same per number (measured).
  Scanner scanner(format);
  DecodeCost cost;
  if (!IsGzip(bytes)) {
    scanner.Feed(bytes);
    cost.inflated_bytes = 0;  // nothing beyond the upload itself
    cost.peak_bytes = scanner.PeakBytes(static_cast<int64_t>(bytes.size()));
    return cost;
  }
  // Inflate once to count, in 256 KiB pieces, applying the bounds of InflateGzip (the byte
  // limit and the ratio bound), so the real inflation after admission cannot exceed them.
  z_stream stream{};
  if (inflateInit2(&stream, 15 + 16) != Z_OK) {
    return absl::InternalError(absl::StrCat(source, ": cannot start gzip decompression"));
  }
  struct Closer {
    z_stream* s;
    ~Closer() { inflateEnd(s); }
  } closer{&stream};
  if (bytes.size() > std::numeric_limits<uInt>::max()) {
    return TooLargeError(absl::StrCat(source, ": gzip input larger than 4 GiB"),
                         "--max-upload-bytes");
  }
  std::array<char, 1 << 18> buffer;
  stream.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(bytes.data()));
  stream.avail_in = static_cast<uInt>(bytes.size());
  const uint64_t limit = inflate_limit < 0 ? std::numeric_limits<uint64_t>::max()
                                           : static_cast<uint64_t>(inflate_limit);
  uint64_t total = 0;
  for (;;) {
    stream.next_out = reinterpret_cast<Bytef*>(buffer.data());
    stream.avail_out = static_cast<uInt>(buffer.size());
    const int rc = inflate(&stream, Z_NO_FLUSH);
    const size_t produced = buffer.size() - stream.avail_out;
    total += produced;
    const uint64_t consumed = bytes.size() - stream.avail_in;
    if (total > limit) {
      return TooLargeError(
          absl::StrCat(source, ": gzip data inflates to more than ", FormatBytes(inflate_limit),
                       ", the limit for this upload (the server's --max-upload-bytes applies to "
                       "the inflated size)"),
          "--max-upload-bytes", static_cast<int64_t>(total), inflate_limit);
    }
    if (total > static_cast<uint64_t>(kGzipMinAllowance) &&
        total / static_cast<uint64_t>(kGzipMaxRatio) > consumed) {
      return TooLargeError(
          absl::StrCat(source, ": gzip data inflates more than ", kGzipMaxRatio,
                       " times, which no mesh file does: refused as a possible gzip bomb (the "
                       "server's --max-upload-bytes applies to the inflated size)"),
          "--max-upload-bytes");
    }
    scanner.Feed(std::string_view(buffer.data(), produced));
    if (rc == Z_STREAM_END) {
      if (stream.avail_in == 0) break;
      if (!IsGzip(bytes.substr(consumed)) || inflateReset(&stream) != Z_OK) {
        return absl::InvalidArgumentError(absl::StrCat(
            source, ": unexpected data after the end of the gzip stream at byte ", consumed));
      }
      continue;
    }
    if (rc == Z_OK) continue;
    if (rc == Z_BUF_ERROR && stream.avail_in == 0) {
      return absl::InvalidArgumentError(
          absl::StrCat(source, ": gzip data ends before the end of its stream (truncated?)"));
    }
    return absl::InvalidArgumentError(absl::StrCat(source, ": corrupt gzip data at byte ",
                                                   consumed));
  }
  cost.inflated_bytes = static_cast<int64_t>(total);
  // The inflated string (with its doubling growth) and the parse.
  cost.peak_bytes = 2 * cost.inflated_bytes + scanner.PeakBytes(cost.inflated_bytes);
  return cost;
}

DecodeCost EstimateDocumentDecode(int64_t decoded_bytes) {
  DecodeCost cost;
  cost.peak_bytes = kFixedDecodeBytes + kDocumentPerDecodedByte * decoded_bytes;
  return cost;
}

namespace {

template <typename V>
int64_t ArrayBytes(const V& v) {
  return static_cast<int64_t>(v.capacity() * sizeof(typename V::value_type));
}

template <typename M>
int64_t MapBytes(const M& m) {
  return static_cast<int64_t>(m.capacity() * (sizeof(typename M::value_type) + 1));
}

int64_t TopologyBytes(const Topology& t) {
  int64_t bytes = ArrayBytes(t.points) + ArrayBytes(t.curves) + ArrayBytes(t.surfaces) +
                  ArrayBytes(t.volumes);
  for (const auto& c : t.curves) bytes += ArrayBytes(c.bounding_points) + ArrayBytes(c.physical_tags);
  for (const auto& s : t.surfaces) {
    bytes += ArrayBytes(s.bounding_curves) + ArrayBytes(s.physical_tags);
  }
  // The tag indexes.
  return bytes + 48 * static_cast<int64_t>(t.points.size() + t.curves.size() + t.surfaces.size() +
                                          t.volumes.size());
}

}  // namespace

int64_t ModelBytes(const ShellMesh& mesh) {
  int64_t bytes = TopologyBytes(mesh.topology) + ArrayBytes(mesh.node_tags) +
                  ArrayBytes(mesh.xyz) + ArrayBytes(mesh.classification) +
                  ArrayBytes(mesh.element_tags) + ArrayBytes(mesh.element_nodes) +
                  ArrayBytes(mesh.element_face) + ArrayBytes(mesh.lines) +
                  ArrayBytes(mesh.points) + ArrayBytes(mesh.curve_chains) +
                  MapBytes(mesh.node_index);
  for (const CurveNodeChain& c : mesh.curve_chains) bytes += ArrayBytes(c.nodes);
  return bytes;
}

int64_t ModelBytes(const Brep& brep) {
  int64_t bytes = TopologyBytes(brep.topology) + ArrayBytes(brep.point_tags) +
                  ArrayBytes(brep.points) + ArrayBytes(brep.vertices) +
                  ArrayBytes(brep.curves) + ArrayBytes(brep.faces) +
                  MapBytes(brep.vertex_index) + MapBytes(brep.curve_index) +
                  MapBytes(brep.face_index);
  for (const BrepCurve& c : brep.curves) bytes += ArrayBytes(c.polyline) + ArrayBytes(c.faces);
  for (const BrepFace& f : brep.faces) {
    bytes += ArrayBytes(f.facets) + ArrayBytes(f.loops);
    for (const auto& loop : f.loops) bytes += ArrayBytes(loop);
  }
  return bytes;
}

namespace {

// Working memory of a job per byte of its decoded mesh (the smoother's per-node and per-element
// state, the sparse systems of the global scheme, the quality reports before and after) and of
// the geometry initialisation per byte of its B-rep (indexes, parametrisations), measured on the
// bundled cases (docs/benchmarks.md "Server memory").
constexpr int64_t kJobPerMeshByte = 24;
constexpr int64_t kPreparePerBrepByte = 16;
constexpr int64_t kFixedJobBytes = int64_t{4} << 20;

}  // namespace

int64_t EstimatePreparedBytes(const Brep& brep) {
  int64_t facets = 0;
  for (const BrepFace& f : brep.faces) facets += static_cast<int64_t>(f.facets.size());
  return std::max<int64_t>(
      kPreparePerBrepByte * ModelBytes(brep),
      96 * static_cast<int64_t>(brep.points.size()) + 128 * facets);
}

int64_t EstimateJobBytes(const ShellMesh& mesh, const Brep* brep_to_prepare,
                         int64_t result_bytes) {
  int64_t bytes = kFixedJobBytes + kJobPerMeshByte * ModelBytes(mesh) + 2 * result_bytes;
  if (brep_to_prepare != nullptr) bytes += EstimatePreparedBytes(*brep_to_prepare);
  return bytes;
}

int64_t EstimateEvaluationBytes(const ShellMesh& mesh) {
  return kFixedJobBytes + 4 * ModelBytes(mesh);
}

int64_t ModelBytes(const deck::Deck& deck) {
  int64_t bytes = ArrayBytes(deck.files) + ArrayBytes(deck.nodes) + ArrayBytes(deck.shells) +
                  ArrayBytes(deck.references) + MapBytes(deck.node_index) +
                  MapBytes(deck.card_counts) + MapBytes(deck.name_lookup);
  for (const deck::DeckFile& f : deck.files) bytes += static_cast<int64_t>(f.content.capacity());
  for (const std::string& n : deck.names) bytes += static_cast<int64_t>(n.capacity()) + 32;
  for (const std::string& w : deck.warnings) bytes += static_cast<int64_t>(w.capacity()) + 32;
  return bytes;
}

int64_t ModelBytes(const deck::DeckMesh& mesh) {
  return ModelBytes(mesh.mesh) + ArrayBytes(mesh.deck_nodes) + ArrayBytes(mesh.mesh_nodes) +
         static_cast<int64_t>(mesh.connection.size() / 8);
}

int64_t EstimateDeckResultBytes(const deck::Deck& deck) {
  // The text as read; a rewritten free-format value takes at most 24 characters more than it had,
  // a large-field GRID without its continuation gains one 81-character line.
  int64_t bytes = int64_t{64} << 10;
  for (const deck::DeckFile& f : deck.files) bytes += static_cast<int64_t>(f.content.size());
  return bytes + (3 * 24 + 82) * static_cast<int64_t>(deck.nodes.size());
}

int64_t EstimateResultBytes(const ShellMesh& mesh, v1::FileFormat format) {
  const int64_t nodes = mesh.NumNodes();
  const int64_t cells = mesh.NumElements() + static_cast<int64_t>(mesh.lines.size()) +
                        static_cast<int64_t>(mesh.points.size());
  const int64_t entities = static_cast<int64_t>(
      mesh.topology.points.size() + mesh.topology.curves.size() + mesh.topology.surfaces.size());
  constexpr int64_t kHeader = int64_t{64} << 10;
  switch (format) {
    case v1::FILE_FORMAT_NASTRAN:
      // GRID* and the element cards: two 81-character lines each at most.
      return kHeader + 170 * (nodes + cells);
    case v1::FILE_FORMAT_VTU:
      // Coordinates; connectivity, offsets, types and the quality cell arrays.
      return kHeader + 96 * nodes + 640 * cells;
    default:
      // MSH: tag line and coordinate line per node (3 × 24 characters), an element line of
      // tags. LS-DYNA (one 73- or 81-column line per node, 49 or 61 per shell) and Abaqus (one
      // line of 4 comma-separated numbers per node, of 5 per shell) fit the same bound.
      return kHeader + 110 * (nodes + cells) + 256 * entities;
  }
}

}  // namespace shellsmooth::server
