#include "core/io/msh_reader.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <iterator>
#include <limits>
#include <string>
#include <system_error>
#include <utility>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "core/common/input_file.h"
#include "core/common/status_macros.h"

namespace shellsmooth {

int MshNodesPerElement(int element_type) {
  // Node counts of gmsh 4.8 element types (gmsh.model.mesh.getElementProperties); 0 = unknown
  // or variable (34 polygon, 35 polyhedron, 69 polygon border, 133..136 xfem).
  static constexpr int16_t kNodes[] = {
      0,   2,   3,   4,   4,   8,   6,   5,   3,   6,    // 0..9
      9,   10,  27,  18,  14,  1,   8,   20,  15,  13,   // 10..19
      9,   10,  12,  15,  15,  21,  4,   5,   6,   20,   // 20..29
      35,  56,  22,  28,  0,   0,   16,  25,  36,  12,   // 30..39
      16,  20,  28,  36,  45,  55,  66,  49,  64,  81,   // 40..49
      100, 121, 18,  21,  24,  27,  30,  24,  28,  32,   // 50..59
      36,  40,  7,   8,   9,   10,  11,  0,   0,   0,    // 60..69
      0,   84,  120, 165, 220, 286, 0,   0,   0,   34,   // 70..79
      40,  46,  52,  58,  1,   1,   1,   1,   1,   1,    // 80..89
      0,   0,   64,  125, 216, 343, 512, 729, 1000, 32,  // 90..99
      44,  56,  68,  80,  92,  104, 0,   0,   0,   0,    // 100..109
      0,   0,   0,   0,   0,   0,   0,   0,   30,  55,   // 110..119
      91,  140, 204, 285, 385, 21,  29,  37,  45,  53,   // 120..129
      61,  69,  1,   0,   0,   0,   0,   16,             // 130..137
  };
  if (element_type < 0 || element_type >= static_cast<int>(std::size(kNodes))) return 0;
  return kNodes[element_type];
}

namespace {

// absl::string_view is not std::string_view in Debian's Abseil build.
absl::string_view AV(std::string_view s) { return absl::string_view(s.data(), s.size()); }

bool IsSpace(char c) {
  return c == ' ' || c == '\n' || c == '\r' || c == '\t' || c == '\v' || c == '\f';
}

// Shows at most 40 characters of a token in a message, with non-printable bytes escaped.
std::string Quote(std::string_view token) {
  std::string out = "'";
  const size_t n = std::min<size_t>(token.size(), 40);
  for (size_t i = 0; i < n; ++i) {
    const unsigned char c = static_cast<unsigned char>(token[i]);
    if (c >= 0x20 && c < 0x7f) {
      out.push_back(static_cast<char>(c));
    } else {
      absl::StrAppendFormat(&out, "\\x%02x", c);
    }
  }
  if (token.size() > n) out += "...";
  out += "'";
  return out;
}

// Cursor over the whole input with typed reads. In ASCII mode numbers are whitespace-separated
// tokens; in binary mode the numbers of the data sections are raw little-endian values (int =
// 4 bytes, size_t = 8 bytes, double = 8 bytes) while section headers stay ASCII.
class Parser {
 public:
  Parser(std::string_view data, std::string_view source)
      : data_(data), source_(source.data(), source.size()) {}

  absl::StatusOr<MshDocument> Parse();

 private:
  // ---- errors -----------------------------------------------------------------------------
  absl::Status ErrorAt(size_t at, absl::string_view what) const {
    if (binary_) {
      return absl::InvalidArgumentError(
          absl::StrCat(source_, ": byte offset ", at, ": ", what));
    }
    const auto end = data_.begin() + static_cast<std::ptrdiff_t>(std::min(at, data_.size()));
    const size_t line = 1 + static_cast<size_t>(std::count(data_.begin(), end, '\n'));
    return absl::InvalidArgumentError(absl::StrCat(source_, ":", line, ": ", what));
  }
  absl::Status Error(absl::string_view what) const { return ErrorAt(token_start_, what); }
  absl::Status EofError(absl::string_view what) const {
    return ErrorAt(data_.size(), absl::StrCat("unexpected end of file while reading ", what,
                                              " (file truncated?)"));
  }

  // ---- ASCII tokens -----------------------------------------------------------------------
  void SkipSpace() {
    while (pos_ < data_.size() && IsSpace(data_[pos_])) ++pos_;
  }
  std::string_view NextToken() {
    SkipSpace();
    token_start_ = pos_;
    while (pos_ < data_.size() && !IsSpace(data_[pos_])) ++pos_;
    return data_.substr(token_start_, pos_ - token_start_);
  }

  template <typename T>
  absl::Status AsciiInteger(absl::string_view what, T* out) {
    const std::string_view tok = NextToken();
    if (tok.empty()) return EofError(what);
    const char* first = tok.data();
    const char* last = tok.data() + tok.size();
    if (*first == '+' && tok.size() > 1) ++first;  // from_chars does not accept '+'
    auto [ptr, ec] = std::from_chars(first, last, *out);
    if (ec == std::errc::result_out_of_range) {
      return Error(absl::StrCat(what, " ", Quote(tok), " is out of range"));
    }
    if (ec != std::errc() || ptr != last) {
      return Error(absl::StrCat("expected ", what, " (an integer), found ", Quote(tok)));
    }
    return absl::OkStatus();
  }
  absl::Status AsciiDouble(absl::string_view what, double* out) {
    const std::string_view tok = NextToken();
    if (tok.empty()) return EofError(what);
    const char* first = tok.data();
    const char* last = tok.data() + tok.size();
    if (*first == '+' && tok.size() > 1) ++first;
    auto [ptr, ec] = std::from_chars(first, last, *out);
    if (ec == std::errc::result_out_of_range) {
      return Error(absl::StrCat(what, " ", Quote(tok), " is out of the range of a double"));
    }
    if (ec != std::errc() || ptr != last) {
      return Error(absl::StrCat("expected ", what, " (a number), found ", Quote(tok)));
    }
    if (!std::isfinite(*out)) {
      return Error(absl::StrCat(what, " is not finite: ", Quote(tok)));
    }
    return absl::OkStatus();
  }

  // ---- binary values ----------------------------------------------------------------------
  template <typename T>
  absl::Status Binary(absl::string_view what, T* out) {
    token_start_ = pos_;
    if (data_.size() - pos_ < sizeof(T)) return EofError(what);
    std::memcpy(out, data_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return absl::OkStatus();
  }

  // ---- typed reads (dispatch on the mode) -------------------------------------------------
  // A count (size_t in binary files).
  absl::Status Count(absl::string_view what, uint64_t* out) {
    if (binary_) return Binary(what, out);
    return AsciiInteger(what, out);
  }
  // An int (4 bytes in binary files).
  absl::Status Int(absl::string_view what, int* out) {
    if (binary_) {
      int32_t v = 0;
      RETURN_IF_ERROR(Binary(what, &v));
      *out = v;
      return absl::OkStatus();
    }
    return AsciiInteger(what, out);
  }
  // A node or element tag (size_t in binary files), which must be >= 1.
  absl::Status Tag(absl::string_view what, int64_t* out) {
    uint64_t v = 0;
    RETURN_IF_ERROR(Count(what, &v));
    if (v == 0 || v > static_cast<uint64_t>(std::numeric_limits<int64_t>::max())) {
      return Error(absl::StrCat(what, " must be a positive integer, found ", v));
    }
    *out = static_cast<int64_t>(v);
    return absl::OkStatus();
  }
  absl::Status Double(absl::string_view what, double* out) {
    if (binary_) {
      RETURN_IF_ERROR(Binary(what, out));
      if (!std::isfinite(*out)) return Error(absl::StrCat(what, " is not finite"));
      return absl::OkStatus();
    }
    return AsciiDouble(what, out);
  }
  absl::Status Vec3At(absl::string_view what, Vec3* out) {
    for (int k = 0; k < 3; ++k) RETURN_IF_ERROR(Double(what, &(*out)[k]));
    return absl::OkStatus();
  }
  // A tag that must be > 0 (entity tags).
  absl::Status PositiveInt(absl::string_view what, int* out) {
    RETURN_IF_ERROR(Int(what, out));
    if (*out <= 0) return Error(absl::StrCat(what, " must be positive, found ", *out));
    return absl::OkStatus();
  }
  // A signed tag that must be != 0 (physical tags, bounding entity tags).
  absl::Status NonZeroInt(absl::string_view what, int* out) {
    RETURN_IF_ERROR(Int(what, out));
    if (*out == 0) return Error(absl::StrCat(what, " must not be 0"));
    return absl::OkStatus();
  }

  // Rejects a declared count of items that the remaining input cannot hold: each item needs at
  // least `ascii_numbers` numbers (2 bytes each: a digit and a separator) in ASCII files and
  // `binary_bytes` bytes in binary files. Called before anything is allocated from `count`.
  absl::Status CheckCount(uint64_t count, uint64_t ascii_numbers, uint64_t binary_bytes,
                          absl::string_view what) {
    const uint64_t remaining = data_.size() - pos_;
    const uint64_t per_item = binary_ ? binary_bytes : 2 * ascii_numbers;
    if (per_item == 0 || count <= remaining / per_item) return absl::OkStatus();
    return Error(absl::StrCat("declared count of ", count, " ", what,
                              " is larger than the rest of the file can hold (", remaining,
                              " bytes left; corrupt count or truncated file)"));
  }

  // Reads a counted list of signed non-zero ints (physical tags, bounding tags).
  absl::Status IntList(absl::string_view count_what, absl::string_view what,
                       std::vector<int>* out) {
    uint64_t n = 0;
    RETURN_IF_ERROR(Count(count_what, &n));
    RETURN_IF_ERROR(CheckCount(n, 1, 4, what));
    Reserve(out, n);
    for (uint64_t i = 0; i < n; ++i) RETURN_IF_ERROR(NonZeroInt(what, &out->emplace_back()));
    return absl::OkStatus();
  }

  // Arrays grow with what was parsed, never with what a count declares: a count is only
  // checked against the bytes left (CheckCount), which in ASCII allows 2 bytes per number, so
  // sizing an array from it would cost up to 4 times the input before a value is read. The
  // first kReserveItems items are reserved at once (one allocation for ordinary blocks);
  // beyond, the vector doubles as values arrive.
  static constexpr uint64_t kReserveItems = uint64_t{1} << 12;
  template <typename T>
  static void Reserve(std::vector<T>* v, uint64_t declared) {
    v->reserve(v->size() + static_cast<size_t>(std::min(declared, kReserveItems)));
  }

  // Expects the `$End<name>` line closing a section.
  absl::Status ExpectEnd(absl::string_view name) {
    const std::string want = absl::StrCat("$End", name);
    const std::string_view tok = NextToken();
    if (tok.empty()) {
      return ErrorAt(data_.size(), absl::StrCat("missing ", want, " (file truncated?)"));
    }
    if (tok != want) {
      return Error(absl::StrCat("expected ", want, ", found ", Quote(tok),
                                " (more data than the section's counts declare?)"));
    }
    return absl::OkStatus();
  }

  // Binary files put one newline between an ASCII header line and the binary data.
  absl::Status SkipHeaderNewline(absl::string_view section) {
    if (!binary_) return absl::OkStatus();
    if (pos_ < data_.size() && data_[pos_] == '\r') ++pos_;
    if (pos_ >= data_.size() || data_[pos_] != '\n') {
      return ErrorAt(pos_, absl::StrCat("expected a newline after $", section));
    }
    ++pos_;
    return absl::OkStatus();
  }

  absl::Status ParseMeshFormat();
  absl::Status ParsePhysicalNames();
  absl::Status ParseEntities();
  absl::Status ParseNodes();
  absl::Status ParseElements();
  absl::Status ParseParametrizations();
  absl::Status SkipSection(absl::string_view name);
  absl::Status ParseBox(BoundingBox* box);

  std::string_view data_;
  absl::string_view source_;
  size_t pos_ = 0;
  size_t token_start_ = 0;
  bool binary_ = false;
  MshDocument doc_;
};

absl::StatusOr<MshDocument> Parser::Parse() {
  const std::string_view first = NextToken();
  if (first.empty()) return ErrorAt(0, "empty input: not a Gmsh MSH file");
  if (first != "$MeshFormat") {
    return Error(absl::StrCat("expected $MeshFormat at the start of the file, found ",
                              Quote(first), " (not a Gmsh MSH file?)"));
  }
  RETURN_IF_ERROR(ParseMeshFormat());
  bool have_entities = false;
  bool have_parametrizations = false;
  bool have_nodes = false;
  bool have_elements = false;
  while (true) {
    const std::string_view tok = NextToken();
    if (tok.empty()) break;
    if (tok.front() != '$' || tok.size() < 2) {
      return Error(absl::StrCat("expected a section header ($Name), found ", Quote(tok)));
    }
    const std::string_view name = tok.substr(1);
    if (name.substr(0, 3) == "End") {
      return Error(absl::StrCat("unexpected ", Quote(tok), " outside of its section"));
    }
    if (name == "MeshFormat") {
      return Error("$MeshFormat appears more than once");
    } else if (name == "PhysicalNames") {
      RETURN_IF_ERROR(ParsePhysicalNames());
    } else if (name == "Entities") {
      if (have_entities) return Error("$Entities appears more than once");
      have_entities = true;
      RETURN_IF_ERROR(ParseEntities());
    } else if (name == "Nodes") {
      have_nodes = true;
      RETURN_IF_ERROR(ParseNodes());
    } else if (name == "Elements") {
      have_elements = true;
      RETURN_IF_ERROR(ParseElements());
    } else if (name == "Parametrizations") {
      if (have_parametrizations) return Error("$Parametrizations appears more than once");
      have_parametrizations = true;
      RETURN_IF_ERROR(ParseParametrizations());
    } else {
      RETURN_IF_ERROR(SkipSection(AV(name)));
    }
  }
  if (!have_nodes) {
    return ErrorAt(data_.size(), "no $Nodes section (file truncated?)");
  }
  if (!have_elements) {
    return ErrorAt(data_.size(), "no $Elements section (file truncated?)");
  }
  return std::move(doc_);
}

absl::Status Parser::ParseMeshFormat() {
  const std::string_view version_tok = NextToken();
  if (version_tok.empty()) return EofError("MSH version");
  double version = 0;
  auto [ptr, ec] =
      std::from_chars(version_tok.data(), version_tok.data() + version_tok.size(), version);
  if (ec != std::errc() || ptr != version_tok.data() + version_tok.size()) {
    return Error(absl::StrCat("expected the MSH version number, found ", Quote(version_tok)));
  }
  if (version != 4.1) {
    return Error(absl::StrCat("unsupported MSH version ", AV(version_tok),
                              " (only 4.1 is supported)"));
  }
  int file_type = 0;
  RETURN_IF_ERROR(AsciiInteger("file type", &file_type));
  if (file_type != 0 && file_type != 1) {
    return Error(absl::StrCat("file type must be 0 (ASCII) or 1 (binary), found ", file_type));
  }
  int data_size = 0;
  RETURN_IF_ERROR(AsciiInteger("data size", &data_size));
  if (data_size != 8) {
    return Error(absl::StrCat("data size must be 8 (sizeof(size_t)), found ", data_size));
  }
  doc_.version = 4.1;
  if (file_type == 1) {
    binary_ = true;
    doc_.binary = true;
    RETURN_IF_ERROR(SkipHeaderNewline("MeshFormat"));
    int32_t one = 0;
    RETURN_IF_ERROR(Binary("endianness check int", &one));
    if (one != 1) {
      if (one == 0x01000000) {
        return Error("big-endian binary MSH files are not supported");
      }
      return Error(absl::StrCat("endianness check int must be 1, found ", one));
    }
  }
  return ExpectEnd("MeshFormat");
}

absl::Status Parser::ParsePhysicalNames() {
  // Always ASCII, also in binary files.
  uint64_t n = 0;
  RETURN_IF_ERROR(AsciiInteger("number of physical names", &n));
  RETURN_IF_ERROR(CheckCount(n, 3, 6, "physical names"));
  for (uint64_t i = 0; i < n; ++i) {
    MshPhysicalName entry;
    RETURN_IF_ERROR(AsciiInteger("physical name dimension", &entry.dim));
    if (entry.dim < 0 || entry.dim > 3) {
      return Error(absl::StrCat("physical name dimension must be 0..3, found ", entry.dim));
    }
    RETURN_IF_ERROR(AsciiInteger("physical tag", &entry.tag));
    if (entry.tag == 0) return Error("physical tag must not be 0");
    SkipSpace();
    token_start_ = pos_;
    if (pos_ >= data_.size()) return EofError("physical name");
    if (data_[pos_] != '"') return Error("expected a quoted physical name");
    const size_t close = data_.find_first_of("\"\n", pos_ + 1);
    if (close == std::string_view::npos || data_[close] != '"') {
      return Error("unterminated quoted physical name");
    }
    entry.name = std::string(data_.substr(pos_ + 1, close - pos_ - 1));
    pos_ = close + 1;
    doc_.physical_names.push_back(std::move(entry));
  }
  return ExpectEnd("PhysicalNames");
}

absl::Status Parser::ParseBox(BoundingBox* box) {
  RETURN_IF_ERROR(Vec3At("bounding box coordinate", &box->min));
  return Vec3At("bounding box coordinate", &box->max);
}

absl::Status Parser::ParseEntities() {
  const size_t header = token_start_;
  RETURN_IF_ERROR(SkipHeaderNewline("Entities"));
  uint64_t counts[4] = {0, 0, 0, 0};
  static constexpr const char* kCountNames[4] = {"number of points", "number of curves",
                                                  "number of surfaces", "number of volumes"};
  // Smallest encodings: point = tag xyz nphys (5 numbers; 4+24+8 bytes), other = tag box nphys
  // nbound (9 numbers; 4+48+8+8 bytes).
  static constexpr const char* kItemNames[4] = {"point entities", "curve entities",
                                                 "surface entities", "volume entities"};
  for (int d = 0; d < 4; ++d) {
    RETURN_IF_ERROR(Count(kCountNames[d], &counts[d]));
    RETURN_IF_ERROR(CheckCount(counts[d], d == 0 ? 5 : 9, d == 0 ? 36 : 68, kItemNames[d]));
  }
  // Entities are appended one by one (no reserve): memory grows with what was parsed, not
  // with the declared counts.
  Topology& topo = doc_.entities;
  for (uint64_t i = 0; i < counts[0]; ++i) {
    PointEntity& p = topo.points.emplace_back();
    RETURN_IF_ERROR(PositiveInt("point entity tag", &p.tag));
    RETURN_IF_ERROR(Vec3At("point entity coordinate", &p.xyz));
    RETURN_IF_ERROR(IntList("number of physical tags", "physical tag", &p.physical_tags));
  }
  for (uint64_t i = 0; i < counts[1]; ++i) {
    CurveEntity& c = topo.curves.emplace_back();
    RETURN_IF_ERROR(PositiveInt("curve entity tag", &c.tag));
    RETURN_IF_ERROR(ParseBox(&c.box));
    RETURN_IF_ERROR(IntList("number of physical tags", "physical tag", &c.physical_tags));
    RETURN_IF_ERROR(
        IntList("number of bounding points", "bounding point tag", &c.bounding_points));
  }
  for (uint64_t i = 0; i < counts[2]; ++i) {
    SurfaceEntity& s = topo.surfaces.emplace_back();
    RETURN_IF_ERROR(PositiveInt("surface entity tag", &s.tag));
    RETURN_IF_ERROR(ParseBox(&s.box));
    RETURN_IF_ERROR(IntList("number of physical tags", "physical tag", &s.physical_tags));
    RETURN_IF_ERROR(
        IntList("number of bounding curves", "bounding curve tag", &s.bounding_curves));
  }
  for (uint64_t i = 0; i < counts[3]; ++i) {
    VolumeEntity& v = topo.volumes.emplace_back();
    RETURN_IF_ERROR(PositiveInt("volume entity tag", &v.tag));
    RETURN_IF_ERROR(ParseBox(&v.box));
    RETURN_IF_ERROR(IntList("number of physical tags", "physical tag", &v.physical_tags));
    RETURN_IF_ERROR(
        IntList("number of bounding surfaces", "bounding surface tag", &v.bounding_surfaces));
  }
  RETURN_IF_ERROR(ExpectEnd("Entities"));
  EntityRef duplicate;
  if (!topo.BuildIndex(&duplicate)) {
    static constexpr const char* kDimNames[3] = {"point", "curve", "surface"};
    return ErrorAt(header, absl::StrCat("$Entities declares ",
                                        kDimNames[static_cast<int>(duplicate.dim)], " ",
                                        duplicate.tag, " more than once"));
  }
  return absl::OkStatus();
}

absl::Status Parser::ParseNodes() {
  RETURN_IF_ERROR(SkipHeaderNewline("Nodes"));
  uint64_t num_blocks = 0, num_nodes = 0, min_tag = 0, max_tag = 0;
  RETURN_IF_ERROR(Count("number of node blocks", &num_blocks));
  RETURN_IF_ERROR(CheckCount(num_blocks, 4, 20, "node blocks"));
  RETURN_IF_ERROR(Count("number of nodes", &num_nodes));
  RETURN_IF_ERROR(CheckCount(num_nodes, 4, 32, "nodes"));
  RETURN_IF_ERROR(Count("minimum node tag", &min_tag));
  RETURN_IF_ERROR(Count("maximum node tag", &max_tag));
  uint64_t total = 0;
  for (uint64_t b = 0; b < num_blocks; ++b) {
    MshNodeBlock block;
    RETURN_IF_ERROR(Int("node block entity dimension", &block.entity_dim));
    if (block.entity_dim < 0 || block.entity_dim > 3) {
      return Error(absl::StrCat("node block entity dimension must be 0..3, found ",
                                block.entity_dim));
    }
    RETURN_IF_ERROR(PositiveInt("node block entity tag", &block.entity_tag));
    int parametric = 0;
    RETURN_IF_ERROR(Int("node block parametric flag", &parametric));
    if (parametric != 0 && parametric != 1) {
      return Error(absl::StrCat("node block parametric flag must be 0 or 1, found ", parametric));
    }
    if (parametric == 1 && block.entity_dim == 3) {
      return Error(absl::StrCat("parametric nodes on volume ", block.entity_tag,
                                " (u v w) are not supported"));
    }
    block.parametric = parametric == 1;
    const int num_param = block.parametric ? block.entity_dim : 0;
    uint64_t n = 0;
    RETURN_IF_ERROR(Count("number of nodes in block", &n));
    if (n > num_nodes - total) {
      return Error(absl::StrCat("node blocks hold more nodes than the declared total of ",
                                num_nodes));
    }
    RETURN_IF_ERROR(CheckCount(n, 4 + num_param, 8 * (4 + num_param), "nodes in block"));
    total += n;
    Reserve(&block.tags, n);
    for (uint64_t i = 0; i < n; ++i) RETURN_IF_ERROR(Tag("node tag", &block.tags.emplace_back()));
    Reserve(&block.xyz, n);
    if (block.parametric) Reserve(&block.uv, n);
    for (uint64_t i = 0; i < n; ++i) {
      RETURN_IF_ERROR(Vec3At("node coordinate", &block.xyz.emplace_back()));
      if (!block.parametric) continue;
      Vec2& uv = block.uv.emplace_back(Vec2::Zero());
      for (int k = 0; k < num_param; ++k) {
        RETURN_IF_ERROR(Double("node parametric coordinate", &uv[k]));
      }
    }
    // An empty block declares nothing (and would cost a block per 8 bytes of input).
    if (n > 0) doc_.node_blocks.push_back(std::move(block));
  }
  if (total != num_nodes) {
    return Error(absl::StrCat("$Nodes declares ", num_nodes, " nodes but its blocks hold ",
                              total));
  }
  return ExpectEnd("Nodes");
}

absl::Status Parser::ParseElements() {
  RETURN_IF_ERROR(SkipHeaderNewline("Elements"));
  uint64_t num_blocks = 0, num_elements = 0, min_tag = 0, max_tag = 0;
  RETURN_IF_ERROR(Count("number of element blocks", &num_blocks));
  RETURN_IF_ERROR(CheckCount(num_blocks, 4, 20, "element blocks"));
  RETURN_IF_ERROR(Count("number of elements", &num_elements));
  RETURN_IF_ERROR(CheckCount(num_elements, 2, 16, "elements"));
  RETURN_IF_ERROR(Count("minimum element tag", &min_tag));
  RETURN_IF_ERROR(Count("maximum element tag", &max_tag));
  uint64_t total = 0;
  for (uint64_t b = 0; b < num_blocks; ++b) {
    MshElementBlock block;
    RETURN_IF_ERROR(Int("element block entity dimension", &block.entity_dim));
    if (block.entity_dim < 0 || block.entity_dim > 3) {
      return Error(absl::StrCat("element block entity dimension must be 0..3, found ",
                                block.entity_dim));
    }
    RETURN_IF_ERROR(PositiveInt("element block entity tag", &block.entity_tag));
    RETURN_IF_ERROR(Int("element type", &block.element_type));
    block.nodes_per_element = MshNodesPerElement(block.element_type);
    if (block.nodes_per_element == 0) {
      return Error(absl::StrCat("unknown element type ", block.element_type,
                                " (node count not known)"));
    }
    uint64_t n = 0;
    RETURN_IF_ERROR(Count("number of elements in block", &n));
    if (n > num_elements - total) {
      return Error(absl::StrCat("element blocks hold more elements than the declared total of ",
                                num_elements));
    }
    const uint64_t npe = static_cast<uint64_t>(block.nodes_per_element);
    RETURN_IF_ERROR(CheckCount(n, 1 + npe, 8 * (1 + npe), "elements in block"));
    total += n;
    Reserve(&block.tags, n);
    Reserve(&block.node_tags, n * npe);
    for (uint64_t i = 0; i < n; ++i) {
      RETURN_IF_ERROR(Tag("element tag", &block.tags.emplace_back()));
      for (uint64_t k = 0; k < npe; ++k) {
        RETURN_IF_ERROR(Tag("element node tag", &block.node_tags.emplace_back()));
      }
    }
    if (n > 0) doc_.element_blocks.push_back(std::move(block));
  }
  if (total != num_elements) {
    return Error(absl::StrCat("$Elements declares ", num_elements,
                              " elements but its blocks hold ", total));
  }
  return ExpectEnd("Elements");
}

absl::Status Parser::ParseParametrizations() {
  RETURN_IF_ERROR(SkipHeaderNewline("Parametrizations"));
  uint64_t num_curves = 0, num_surfaces = 0;
  RETURN_IF_ERROR(Count("number of curve parametrizations", &num_curves));
  RETURN_IF_ERROR(Count("number of surface parametrizations", &num_surfaces));
  RETURN_IF_ERROR(CheckCount(num_curves, 2, 12, "curve parametrizations"));
  for (uint64_t c = 0; c < num_curves; ++c) {
    int tag = 0;
    RETURN_IF_ERROR(PositiveInt("parametrized curve tag", &tag));
    uint64_t n = 0;
    RETURN_IF_ERROR(Count("number of curve parametrization nodes", &n));
    RETURN_IF_ERROR(CheckCount(n, 4, 32, "curve parametrization nodes"));
    double value = 0;
    for (uint64_t i = 0; i < 4 * n; ++i) {
      RETURN_IF_ERROR(Double("curve parametrization value", &value));
    }
  }
  RETURN_IF_ERROR(CheckCount(num_surfaces, 3, 20, "surface parametrizations"));
  for (uint64_t s = 0; s < num_surfaces; ++s) {
    MshSurfaceParametrization param;
    RETURN_IF_ERROR(PositiveInt("parametrized surface tag", &param.surface_tag));
    uint64_t n = 0, num_triangles = 0;
    RETURN_IF_ERROR(Count("number of surface parametrization nodes", &n));
    RETURN_IF_ERROR(Count("number of surface parametrization triangles", &num_triangles));
    RETURN_IF_ERROR(CheckCount(n, 11, 88, "surface parametrization nodes"));
    Reserve(&param.xyz, n);
    Reserve(&param.uv, n);
    Reserve(&param.curvature_max, n);
    Reserve(&param.curvature_min, n);
    for (uint64_t i = 0; i < n; ++i) {
      RETURN_IF_ERROR(Vec3At("surface parametrization coordinate", &param.xyz.emplace_back()));
      Vec2& uv = param.uv.emplace_back();
      RETURN_IF_ERROR(Double("surface parametrization u", &uv.x()));
      RETURN_IF_ERROR(Double("surface parametrization v", &uv.y()));
      RETURN_IF_ERROR(
          Vec3At("surface parametrization curvature", &param.curvature_max.emplace_back()));
      RETURN_IF_ERROR(
          Vec3At("surface parametrization curvature", &param.curvature_min.emplace_back()));
    }
    RETURN_IF_ERROR(CheckCount(num_triangles, 3, 12, "surface parametrization triangles"));
    Reserve(&param.triangles, num_triangles);
    for (uint64_t t = 0; t < num_triangles; ++t) {
      auto& tri = param.triangles.emplace_back();
      for (int k = 0; k < 3; ++k) {
        int index = 0;
        RETURN_IF_ERROR(Int("surface parametrization triangle node index", &index));
        if (index < 0 || static_cast<uint64_t>(index) >= n) {
          return Error(absl::StrCat("surface parametrization triangle node index ", index,
                                    " is out of range [0, ", n, ") of surface ",
                                    param.surface_tag));
        }
        tri[k] = index;
      }
    }
    doc_.surface_parametrizations.push_back(std::move(param));
  }
  return ExpectEnd("Parametrizations");
}

absl::Status Parser::SkipSection(absl::string_view name) {
  const size_t header = token_start_;
  const std::string end_marker = absl::StrCat("\n$End", name);
  const std::string_view marker(end_marker);
  size_t at = data_.find(marker, pos_);
  while (at != std::string_view::npos) {
    const size_t after = at + end_marker.size();
    if (after >= data_.size() || IsSpace(data_[after])) {
      // Each distinct name once (a flood of small sections costs nothing), at most 64 names.
      if (doc_.skipped_sections.size() < 64 &&
          std::find(doc_.skipped_sections.begin(), doc_.skipped_sections.end(),
                    std::string_view(name.data(), name.size())) ==
              doc_.skipped_sections.end()) {
        doc_.skipped_sections.emplace_back(name.data(), name.size());
      }
      pos_ = after;
      return absl::OkStatus();
    }
    at = data_.find(marker, at + 1);
  }
  return ErrorAt(header, absl::StrCat("section $", name, " has no $End", name,
                                      " (file truncated?)"));
}

}  // namespace

absl::StatusOr<MshDocument> ReadMsh(std::string_view content, std::string_view source_name) {
  Parser parser(content, source_name);
  return parser.Parse();
}

absl::StatusOr<MshDocument> ReadMshFile(const std::filesystem::path& path) {
  ASSIGN_OR_RETURN(std::string content, ReadInputFile(path, "MSH file"));
  return ReadMsh(content, path.string());
}

}  // namespace shellsmooth
