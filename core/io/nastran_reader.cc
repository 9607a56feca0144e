#include "core/io/nastran_reader.h"

#include <array>
#include <deque>
#include <charconv>
#include <cmath>
#include <limits>
#include <system_error>
#include <utility>
#include <vector>

#include "absl/container/flat_hash_map.h"
#include "absl/status/status.h"
#include "absl/strings/ascii.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "core/common/input_file.h"
#include "core/common/status_macros.h"

namespace shellsmooth {
namespace {

constexpr int kFixedLineColumns = 80;   // columns past 80 are ignored
constexpr int kNameColumns = 8;         // field 1
constexpr int kDataColumns = 64;        // fields 2-9 (columns 9-72)
constexpr int kSmallFieldsPerLine = 8;  // 8 columns each
constexpr int kLargeFieldsPerLine = 4;  // 16 columns each
constexpr int kMaxFreeFieldTokens = 10;

// One data field of a card (fields 2-9 of each line, in order), trimmed. Views into the
// deck or into DeckParser::expanded_lines_.
struct Field {
  std::string_view text;
  int64_t line = 0;
};

// A card's data fields are kept up to kMaxCardFields (what the cards read here use: GRID
// needs 8, CTRIA3 / CQUAD4 6); further continuation lines are parsed for their syntax and
// counted but not stored, so a card with millions of continuation lines costs no memory.
constexpr size_t kMaxCardFields = 24;
// Distinct names counted in NastranReadStats::skipped_cards; further names go to "(other)".
constexpr size_t kMaxSkippedCardNames = 256;

struct Card {
  std::string name;  // upper case, without the large-field '*'
  bool large = false;
  int64_t line = 0;      // line of field 1
  int64_t end_line = 0;  // last line of the card (its last continuation)
  std::vector<Field> data;  // at most kMaxCardFields
  // Tab-expanded copies of the card's fixed-format lines whose fields are kept (fields view
  // into them); deque: stable storage. At most kMaxCardFields / 4 + 1 lines.
  std::deque<std::string> expanded_lines;
};

// One physical line split into fields (views into the line).
struct SplitLine {
  std::string_view first;  // field 1 (name or continuation marker), trimmed
  std::vector<std::string_view> data;
  std::string_view continuation;  // field 10, trimmed
  bool free_field = false;
};

struct GridRecord {
  int64_t id = 0;
  Vec3 xyz = Vec3::Zero();
  int64_t line = 0;
};

struct ElementRecord {
  int64_t id = 0;
  int pid = 0;
  std::string_view name;  // "CTRIA3" / "CQUAD4"
  std::array<int64_t, 4> grids{0, 0, 0, 0};
  int num_grids = 0;
  int64_t line = 0;
};

constexpr std::array<std::string_view, 8> kGridFieldNames = {"ID", "CP", "X1", "X2",
                                                             "X3", "CD", "PS", "SEID"};
constexpr std::array<std::string_view, 6> kElementFieldNames = {"EID", "PID", "G1",
                                                                "G2",  "G3",  "G4"};

bool IsBlank(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v'; }

// absl::string_view is not std::string_view in Debian's Abseil build.
absl::string_view AV(std::string_view s) { return absl::string_view(s.data(), s.size()); }

constexpr std::string_view kOtherCards = "(other)";

// True when a comment-free, non-blank line continues the card above it: field 1 (before the
// first comma of a free-field line, else the first 8 columns up to a tab) is blank or starts
// with '+' or '*' — the same test SplitCardLine applies to the split line.
bool IsContinuationStart(std::string_view line);

std::string_view Trim(std::string_view s) {
  while (!s.empty() && IsBlank(s.front())) s.remove_prefix(1);
  while (!s.empty() && IsBlank(s.back())) s.remove_suffix(1);
  return s;
}

// Expands tabs to 8-column stops, keeping at most kFixedLineColumns columns.
std::string ExpandFixedLine(std::string_view line) {
  std::string out;
  out.reserve(kFixedLineColumns);
  for (char c : line) {
    if (out.size() >= static_cast<size_t>(kFixedLineColumns)) break;
    if (c == '\t') {
      do {
        out.push_back(' ');
      } while (out.size() % 8 != 0 && out.size() < static_cast<size_t>(kFixedLineColumns));
    } else {
      out.push_back(c);
    }
  }
  return out;
}

std::string_view Columns(std::string_view line, size_t begin, size_t count) {
  if (begin >= line.size()) return {};
  return line.substr(begin, count);
}

// Splits a (comment-free, non-blank, tab-free when fixed format) line into `out`.
// `parent_large`: field size of the card being continued, used for a blank continuation
// marker. Returns false when a free-field line has too many fields (`max_fields` set).
bool SplitCardLine(std::string_view line, bool parent_large, SplitLine& out,
                   std::vector<std::string_view>& tokens, size_t& max_fields) {
  out.data.clear();
  out.continuation = {};
  out.free_field = false;
  if (line.find(',') != std::string_view::npos) {
    out.free_field = true;
    tokens.clear();
    size_t start = 0;
    while (true) {
      size_t comma = line.find(',', start);
      tokens.push_back(Trim(line.substr(start, comma == std::string_view::npos
                                                   ? std::string_view::npos
                                                   : comma - start)));
      if (comma == std::string_view::npos) break;
      start = comma + 1;
      if (tokens.size() > static_cast<size_t>(kMaxFreeFieldTokens)) break;
    }
    out.first = tokens[0];
    const bool continuation =
        out.first.empty() || out.first[0] == '+' || out.first[0] == '*';
    bool large;
    if (continuation) {
      large = out.first.empty() ? parent_large : out.first[0] == '*';
    } else {
      large = out.first.back() == '*';
    }
    const size_t per_line = large ? kLargeFieldsPerLine : kSmallFieldsPerLine;
    if (tokens.size() > per_line + 2) {
      max_fields = per_line + 2;
      return false;
    }
    for (size_t i = 1; i < tokens.size() && i <= per_line; ++i) {
      out.data.emplace_back(tokens[i]);
    }
    // Missing trailing fields are blank: the next line's data start at the next 8 (or 4).
    out.data.resize(per_line);
    if (tokens.size() == per_line + 2) out.continuation = tokens.back();
    return true;
  }
  std::string_view fixed = line.substr(0, std::min<size_t>(line.size(), kFixedLineColumns));
  out.first = Trim(Columns(fixed, 0, kNameColumns));
  const bool continuation = out.first.empty() || out.first[0] == '+' || out.first[0] == '*';
  bool large;
  if (continuation) {
    large = out.first.empty() ? parent_large : out.first[0] == '*';
  } else {
    large = out.first.back() == '*';
  }
  const int width = large ? 16 : 8;
  const int count = kDataColumns / width;
  for (int i = 0; i < count; ++i) {
    std::string_view field = Trim(Columns(fixed, kNameColumns + i * width, width));
    out.data.emplace_back(field);
  }
  out.continuation = Trim(Columns(fixed, kNameColumns + kDataColumns, kNameColumns));
  return true;
}

bool IsContinuationStart(std::string_view line) {
  const size_t comma = line.find(',');
  size_t end = comma != std::string_view::npos ? comma : kNameColumns;
  if (comma == std::string_view::npos) end = std::min(end, line.find('\t'));
  const std::string_view first = Trim(line.substr(0, std::min(end, line.size())));
  return first.empty() || first[0] == '+' || first[0] == '*';
}

bool IsCardName(std::string_view name) {
  if (name.empty() || !absl::ascii_isalpha(static_cast<unsigned char>(name[0]))) return false;
  for (char c : name) {
    if (!absl::ascii_isalnum(static_cast<unsigned char>(c))) return false;
  }
  return true;
}

// Printable excerpt of a field for messages.
std::string Quote(std::string_view text) {
  std::string out = "'";
  for (char c : text.substr(0, 32)) {
    const unsigned char u = static_cast<unsigned char>(c);
    if (u >= 0x20 && u < 0x7f) {
      out.push_back(c);
    } else {
      absl::StrAppendFormat(&out, "\\x%02x", u);
    }
  }
  if (text.size() > 32) out += "...";
  out += "'";
  return out;
}

class DeckParser {
 public:
  DeckParser(std::string_view source, NastranReadStats* stats)
      : source_(source), stats_(stats) {}

  absl::StatusOr<ShellMesh> Parse(std::string_view content) {
    RETURN_IF_ERROR(ReadCards(content));
    return BuildMesh();
  }

 private:
  std::string Where(int64_t line) const { return absl::StrCat(source_, ":", line); }

  std::string CardLabel(const Card& card) const {
    std::string label = absl::StrCat(card.name, card.large ? "*" : "");
    if (!card.data.empty() && !card.data[0].text.empty()) {
      label.push_back(' ');
      label.append(card.data[0].text.substr(0, 20));
    }
    return label;
  }

  // True when `line` (comment stripped) reads BEGIN BULK, in any case and spacing.
  static bool IsBeginBulk(std::string_view line) {
    line = Trim(line.substr(0, std::min(line.find('$'), line.size())));
    if (line.size() < 5 || !absl::EqualsIgnoreCase(AV(line.substr(0, 5)), "BEGIN")) return false;
    return absl::EqualsIgnoreCase(AV(Trim(line.substr(5))), "BULK");
  }

  // Cuts the next line (without its '\n' and a trailing '\r') off `rest`.
  static std::string_view NextLine(std::string_view& rest) {
    const size_t end = std::min(rest.find('\n'), rest.size());
    std::string_view line = rest.substr(0, end);
    rest.remove_prefix(std::min(end + 1, rest.size()));
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    return line;
  }

  // Stores the fields of one line of `card` (up to kMaxCardFields).
  static void KeepFields(const SplitLine& split, int64_t line_no, Card& card) {
    for (std::string_view text : split.data) {
      if (card.data.size() >= kMaxCardFields) break;
      card.data.push_back(Field{text, line_no});
    }
  }

  // The deck is read line by line, straight from `content`: no per-line entry, and a card keeps
  // only its first kMaxCardFields fields, so memory grows with the GRID and element cards only
  // (comment, blank and continuation lines cost nothing).
  absl::Status ReadCards(std::string_view content) {
    // BEGIN BULK (outside comments): everything before it is skipped.
    std::string_view rest = content;
    int64_t line_no = 0;
    for (std::string_view scan = content; !scan.empty();) {
      const std::string_view line = NextLine(scan);
      ++line_no;
      if (IsBeginBulk(line)) {
        rest = scan;
        stats_->begin_bulk = true;
        break;
      }
    }
    if (!stats_->begin_bulk) line_no = 0;

    Card card;  // reused from card to card (keeps the capacity of `data`)
    bool has_card = false;
    SplitLine split;
    std::vector<std::string_view> tokens;
    std::string_view pending_marker;  // non-empty: field 10 of the last line promised more
    int64_t pending_line = 0;
    while (!rest.empty()) {
      std::string_view line = NextLine(rest);
      ++line_no;
      const size_t dollar = line.find('$');
      if (dollar != std::string_view::npos) {
        if (Trim(line.substr(0, dollar)).empty()) ++stats_->comment_lines;
        line = line.substr(0, dollar);
      }
      if (Trim(line).empty()) continue;
      const bool starts_card = !IsContinuationStart(line);
      if (starts_card && has_card) {
        if (!pending_marker.empty()) {
          return absl::InvalidArgumentError(absl::StrFormat(
              "%s: %s: missing continuation: field 10 %s promises a continuation line but "
              "line %d starts a new card",
              Where(pending_line), CardLabel(card), Quote(pending_marker), line_no));
        }
        RETURN_IF_ERROR(FinishCard(card));
        has_card = false;
      }
      if (starts_card) {
        card.data.clear();
        card.expanded_lines.clear();
      }
      // A tab-expanded line whose fields the card keeps needs a stable copy (the fields view
      // into it); a continuation past the kept fields is split for its syntax only, from a
      // scratch buffer.
      if (line.find('\t') != std::string_view::npos &&
          line.find(',') == std::string_view::npos) {
        if (starts_card || (has_card && card.data.size() < kMaxCardFields)) {
          card.expanded_lines.push_back(ExpandFixedLine(line));
          line = card.expanded_lines.back();
        } else {
          scratch_line_ = ExpandFixedLine(line);
          line = scratch_line_;
        }
      }
      size_t max_fields = 0;
      if (!SplitCardLine(line, has_card && card.large, split, tokens, max_fields)) {
        return absl::InvalidArgumentError(absl::StrFormat(
            "%s: free-field line has more than %d fields (field 1, %d data fields, field 10)",
            Where(line_no), max_fields, max_fields - 2));
      }
      if (!starts_card) {
        if (!has_card) {
          return absl::InvalidArgumentError(absl::StrFormat(
              "%s: continuation line %s without a card before it", Where(line_no),
              Quote(split.first)));
        }
        KeepFields(split, line_no, card);
        card.end_line = line_no;
      } else {
        std::string name(split.first);
        absl::AsciiStrToUpper(&name);
        const bool large = name.back() == '*';
        if (large) name.pop_back();
        if (!IsCardName(name)) {
          return absl::InvalidArgumentError(
              absl::StrFormat("%s: field 1 %s is not a bulk data card name", Where(line_no),
                              Quote(split.first)));
        }
        if (name == "ENDDATA") {
          stats_->enddata = true;
          pending_marker = {};
          break;
        }
        if (name == "INCLUDE") {
          return absl::InvalidArgumentError(absl::StrFormat(
              "%s: INCLUDE is not supported (merge the included file into the deck)",
              Where(line_no)));
        }
        card.name = std::move(name);
        card.large = large;
        card.line = line_no;
        card.end_line = line_no;
        KeepFields(split, line_no, card);
        has_card = true;
      }
      // The marker may view into a scratch expansion that the next line overwrites.
      pending_marker = split.continuation;
      if (!pending_marker.empty() && line.data() == scratch_line_.data()) {
        pending_marker_copy_.assign(pending_marker.data(), pending_marker.size());
        pending_marker = pending_marker_copy_;
      }
      pending_line = line_no;
    }
    if (has_card) {
      if (!pending_marker.empty()) {
        return absl::InvalidArgumentError(absl::StrFormat(
            "%s: %s: missing continuation: field 10 %s promises a continuation line but the "
            "deck ends",
            Where(pending_line), CardLabel(card), Quote(pending_marker)));
      }
      RETURN_IF_ERROR(FinishCard(card));
    }
    return absl::OkStatus();
  }

  // Field `index` of `card`, or nullptr when the card is shorter.
  static const Field* FieldAt(const Card& card, size_t index) {
    return index < card.data.size() ? &card.data[index] : nullptr;
  }

  absl::Status FieldError(const Card& card, size_t index, std::string_view field_name,
                          std::string_view problem) const {
    const Field* field = FieldAt(card, index);
    return absl::InvalidArgumentError(absl::StrFormat(
        "%s: %s: field %s %s %s", Where(field != nullptr ? field->line : card.line),
        CardLabel(card), field_name, field != nullptr ? Quote(field->text) : "''", problem));
  }

  absl::Status MissingField(const Card& card, size_t index, std::string_view field_name) const {
    if (index >= card.data.size()) {
      return absl::InvalidArgumentError(absl::StrFormat(
          "%s: %s: field %s is missing (the card ends on line %d: missing continuation line?)",
          Where(card.line), CardLabel(card), field_name, card.end_line));
    }
    return FieldError(card, index, field_name, "is blank but required");
  }

  // Integer field; `fallback` when blank (nullopt: required).
  absl::StatusOr<int64_t> IntegerField(const Card& card, size_t index,
                                       std::string_view field_name,
                                       std::optional<int64_t> fallback) const {
    const Field* field = FieldAt(card, index);
    if (field == nullptr || field->text.empty()) {
      if (fallback.has_value()) return *fallback;
      return MissingField(card, index, field_name);
    }
    std::optional<int64_t> value = ParseNastranInteger(field->text);
    if (!value.has_value()) {
      return FieldError(card, index, field_name,
                        ParseNastranReal(field->text).has_value()
                            ? "is a real number where an integer is expected"
                            : "is not an integer");
    }
    return *value;
  }

  absl::StatusOr<double> RealField(const Card& card, size_t index,
                                   std::string_view field_name) const {
    const Field* field = FieldAt(card, index);
    if (field == nullptr || field->text.empty()) return 0.0;
    std::optional<double> value = ParseNastranReal(field->text);
    if (!value.has_value()) {
      return FieldError(card, index, field_name,
                        "is not a finite real number (or is outside the double range)");
    }
    return *value;
  }

  absl::StatusOr<int64_t> PositiveId(const Card& card, size_t index,
                                     std::string_view field_name,
                                     std::optional<int64_t> fallback) const {
    ASSIGN_OR_RETURN(int64_t id, IntegerField(card, index, field_name, fallback));
    if (id < 1) return FieldError(card, index, field_name, "must be an integer >= 1");
    return id;
  }

  absl::Status FinishCard(const Card& card) {
    if (card.name == "GRID") return FinishGrid(card);
    if (card.name == "CTRIA3") return FinishElement(card, 3);
    if (card.name == "CQUAD4") return FinishElement(card, 4);
    auto it = stats_->skipped_cards.find(card.name);
    if (it == stats_->skipped_cards.end() &&
        stats_->skipped_cards.size() >= kMaxSkippedCardNames) {
      it = stats_->skipped_cards.try_emplace(std::string(kOtherCards)).first;
    } else if (it == stats_->skipped_cards.end()) {
      it = stats_->skipped_cards.try_emplace(card.name).first;
    }
    ++it->second;
    return absl::OkStatus();
  }

  absl::Status FinishGrid(const Card& card) {
    ++stats_->grid_cards;
    GridRecord grid;
    grid.line = card.line;
    ASSIGN_OR_RETURN(grid.id, PositiveId(card, 0, kGridFieldNames[0], std::nullopt));
    for (size_t index : {size_t{1}, size_t{5}}) {
      ASSIGN_OR_RETURN(int64_t cs, IntegerField(card, index, kGridFieldNames[index], 0));
      if (cs != 0) {
        return FieldError(card, index, kGridFieldNames[index],
                          "is a coordinate system id: coordinate systems are not supported "
                          "(only the basic system, blank or 0)");
      }
    }
    // A large-field GRID keeps X3 and CD on its continuation line; insist on it.
    if (card.large && card.data.size() <= 4) {
      return MissingField(card, 4, kGridFieldNames[4]);
    }
    for (int k = 0; k < 3; ++k) {
      ASSIGN_OR_RETURN(grid.xyz[k], RealField(card, 2 + k, kGridFieldNames[2 + k]));
    }
    auto [it, inserted] = grid_index_.emplace(grid.id, grids_.size());
    if (!inserted) {
      return absl::InvalidArgumentError(
          absl::StrFormat("%s: %s: duplicate GRID id %d (first defined at %s)",
                          Where(card.line), CardLabel(card), grid.id,
                          Where(grids_[it->second].line)));
    }
    grids_.push_back(grid);
    return absl::OkStatus();
  }

  absl::Status FinishElement(const Card& card, int num_grids) {
    ++(num_grids == 3 ? stats_->ctria3_cards : stats_->cquad4_cards);
    ElementRecord element;
    element.line = card.line;
    element.num_grids = num_grids;
    element.name = num_grids == 3 ? "CTRIA3" : "CQUAD4";
    ASSIGN_OR_RETURN(element.id, PositiveId(card, 0, kElementFieldNames[0], std::nullopt));
    ASSIGN_OR_RETURN(int64_t pid, PositiveId(card, 1, kElementFieldNames[1], element.id));
    if (pid > std::numeric_limits<int>::max()) {
      return FieldError(card, 1, kElementFieldNames[1], "does not fit a 32-bit integer");
    }
    element.pid = static_cast<int>(pid);
    for (int k = 0; k < num_grids; ++k) {
      ASSIGN_OR_RETURN(element.grids[k],
                       PositiveId(card, 2 + k, kElementFieldNames[2 + k], std::nullopt));
      for (int j = 0; j < k; ++j) {
        if (element.grids[j] == element.grids[k]) {
          return absl::InvalidArgumentError(absl::StrFormat(
              "%s: %s %d has a repeated node: GRID %d is both %s and %s",
              Where(card.data[2 + k].line), element.name, element.id, element.grids[k],
              kElementFieldNames[2 + j], kElementFieldNames[2 + k]));
        }
      }
    }
    auto [it, inserted] = element_index_.emplace(element.id, elements_.size());
    if (!inserted) {
      const ElementRecord& first = elements_[it->second];
      return absl::InvalidArgumentError(absl::StrFormat(
          "%s: %s %d: duplicate element id (first used by %s at %s)", Where(card.line),
          element.name, element.id, first.name, Where(first.line)));
    }
    elements_.push_back(element);
    return absl::OkStatus();
  }

  absl::StatusOr<ShellMesh> BuildMesh() {
    if (elements_.empty()) {
      int64_t skipped = 0;
      for (const auto& [name, count] : stats_->skipped_cards) skipped += count;
      return absl::InvalidArgumentError(absl::StrFormat(
          "%s: empty deck: no CTRIA3 or CQUAD4 element (%d GRID cards, %d other cards%s)",
          source_, stats_->grid_cards, skipped,
          stats_->begin_bulk ? "" : ", no BEGIN BULK line"));
    }
    if (grids_.size() > static_cast<size_t>(std::numeric_limits<int32_t>::max()) ||
        elements_.size() > static_cast<size_t>(std::numeric_limits<int32_t>::max())) {
      return absl::InvalidArgumentError(
          absl::StrFormat("%s: more than 2^31-1 GRID or element cards", source_));
    }
    ShellMesh mesh;
    mesh.node_tags.reserve(grids_.size());
    mesh.xyz.reserve(grids_.size());
    for (const GridRecord& grid : grids_) {
      mesh.node_tags.push_back(grid.id);
      mesh.xyz.push_back(grid.xyz);
    }
    mesh.classification.assign(grids_.size(), EntityRef{EntityDim::kNone, 0});
    mesh.element_tags.reserve(elements_.size());
    mesh.element_nodes.reserve(elements_.size());
    mesh.element_face.reserve(elements_.size());
    for (const ElementRecord& element : elements_) {
      std::array<int32_t, 4> nodes{-1, -1, -1, -1};
      for (int k = 0; k < element.num_grids; ++k) {
        auto it = grid_index_.find(element.grids[k]);
        if (it == grid_index_.end()) {
          return absl::InvalidArgumentError(absl::StrFormat(
              "%s: %s %d references undefined GRID %d (field %s)", Where(element.line),
              element.name, element.id, element.grids[k], kElementFieldNames[2 + k]));
        }
        nodes[k] = static_cast<int32_t>(it->second);
      }
      mesh.element_tags.push_back(element.id);
      mesh.element_nodes.push_back(nodes);
      mesh.element_face.push_back(element.pid);
    }
    mesh.node_index.reserve(grids_.size());
    for (const auto& [id, index] : grid_index_) {
      mesh.node_index.emplace(id, static_cast<int32_t>(index));
    }
    return mesh;
  }

  std::string source_;
  NastranReadStats* stats_;
  // Tab expansion of a line whose fields are not kept, and a copy of its continuation marker.
  std::string scratch_line_;
  std::string pending_marker_copy_;
  std::vector<GridRecord> grids_;
  absl::flat_hash_map<int64_t, size_t> grid_index_;
  std::vector<ElementRecord> elements_;
  absl::flat_hash_map<int64_t, size_t> element_index_;
};

bool IsDigit(char c) { return c >= '0' && c <= '9'; }

}  // namespace

std::optional<int64_t> ParseNastranInteger(std::string_view text) {
  bool negative = false;
  if (!text.empty() && (text[0] == '+' || text[0] == '-')) {
    negative = text[0] == '-';
    text.remove_prefix(1);
  }
  if (text.empty()) return std::nullopt;
  for (char c : text) {
    if (!IsDigit(c)) return std::nullopt;
  }
  // Parse the magnitude as unsigned so that INT64_MIN is representable.
  uint64_t magnitude = 0;
  auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), magnitude);
  if (ec != std::errc() || ptr != text.data() + text.size()) return std::nullopt;
  constexpr uint64_t kMax = static_cast<uint64_t>(std::numeric_limits<int64_t>::max());
  if (negative) {
    if (magnitude > kMax + 1) return std::nullopt;
    return magnitude == kMax + 1 ? std::numeric_limits<int64_t>::min()
                                 : -static_cast<int64_t>(magnitude);
  }
  if (magnitude > kMax) return std::nullopt;
  return static_cast<int64_t>(magnitude);
}

std::optional<double> ParseNastranReal(std::string_view text) {
  // Grammar: [sign] mantissa [ ([E|D] [sign] | sign) digits ], mantissa = digits [. [digits]]
  // or . digits. Rewritten as "<sign><mantissa>e<sign><digits>" for std::from_chars, which
  // adds at most one character ('e'): a stack buffer unless the field is unusually long.
  char stack[64];
  std::string heap;
  char* normalized = stack;
  if (text.size() + 2 > sizeof(stack)) {
    heap.resize(text.size() + 2);
    normalized = heap.data();
  }
  size_t n = 0;
  size_t i = 0;
  if (i < text.size() && (text[i] == '+' || text[i] == '-')) {
    if (text[i] == '-') normalized[n++] = '-';
    ++i;
  }
  int mantissa_digits = 0;
  bool point = false;
  for (; i < text.size(); ++i) {
    const char c = text[i];
    if (IsDigit(c)) {
      ++mantissa_digits;
      normalized[n++] = c;
    } else if (c == '.' && !point) {
      point = true;
      normalized[n++] = c;
    } else {
      break;
    }
  }
  if (mantissa_digits == 0) return std::nullopt;
  if (i < text.size()) {
    bool marker = false;
    if (text[i] == 'E' || text[i] == 'e' || text[i] == 'D' || text[i] == 'd') {
      marker = true;
      ++i;
    }
    normalized[n++] = 'e';
    bool sign = false;
    if (i < text.size() && (text[i] == '+' || text[i] == '-')) {
      sign = true;
      if (text[i] == '-') normalized[n++] = '-';
      ++i;
    }
    if (!marker && !sign) return std::nullopt;
    int exponent_digits = 0;
    for (; i < text.size(); ++i) {
      if (!IsDigit(text[i])) return std::nullopt;
      ++exponent_digits;
      normalized[n++] = text[i];
    }
    if (exponent_digits == 0) return std::nullopt;
  }
  double value = 0.0;
  auto [ptr, ec] = std::from_chars(normalized, normalized + n, value);
  if (ec != std::errc() || ptr != normalized + n) return std::nullopt;
  if (!std::isfinite(value)) return std::nullopt;
  return value;
}

absl::StatusOr<ShellMesh> ReadNastran(std::string_view content, std::string_view source_name,
                                      NastranReadStats* stats) {
  NastranReadStats local;
  NastranReadStats* out = stats != nullptr ? stats : &local;
  *out = NastranReadStats();
  DeckParser parser(source_name, out);
  return parser.Parse(content);
}

absl::StatusOr<ShellMesh> ReadNastranFile(const std::filesystem::path& path,
                                          NastranReadStats* stats) {
  ASSIGN_OR_RETURN(std::string content, ReadInputFile(path, "Nastran file"));
  return ReadNastran(content, path.string(), stats);
}

}  // namespace shellsmooth
