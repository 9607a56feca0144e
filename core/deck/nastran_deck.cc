#include "core/deck/nastran_deck.h"

#include <algorithm>
#include <array>
#include <map>
#include <optional>
#include <utility>
#include <vector>

#include "absl/container/flat_hash_map.h"
#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "core/common/status_macros.h"
#include "core/deck/connection_nodes.h"
#include "core/deck/deck_sets.h"
#include "core/deck/deck_text.h"
#include "core/deck/number_format.h"

namespace shellsmooth::deck {
namespace {

constexpr size_t kFixedColumns = 80;
constexpr int kMaxStrictLines = 8;
constexpr int kMaxIncludeDepth = 32;

// Grid fields of a card that references grids (indices into the card's data fields, field 2 of
// the first line = 0; a large-field card's two physical lines make one logical line of 8).
struct Rule {
  enum Kind : uint8_t {
    kFields,   // `positions` (within the first logical line or absolute, see `periodic`)
    kRbe3,     // REFGRID, then weight / component / grids groups, UM pairs
    kCweld,    // GS GA GB, plus GA1-8 GB1-8 when TYPE is GRIDID
    kSet3,     // DES = GRID / POINT: ids from field 2 on
    kRspline,  // G1 at 2, then G2 C2 G3 C3 ...: odd fields from 3
  };
  Kind kind = kFields;
  std::vector<int> positions;  // integer fields that hold a grid (absolute indices)
  bool periodic = false;       // positions repeat every 8 fields (continuation lines)
  int list_from = -1;          // every integer field from here on (THRU ranges; a real stops)
  int range_from = -1, range_to = -1;  // integer fields in [from, to] (blanks skipped)
};

const absl::flat_hash_map<std::string, Rule>& Rules() {
  static const auto* rules = [] {
    auto* r = new absl::flat_hash_map<std::string, Rule>();
    auto fields = [&](std::initializer_list<const char*> names, std::vector<int> positions,
                      bool periodic = false) {
      for (const char* n : names) {
        Rule rule;
        rule.positions = positions;
        rule.periodic = periodic;
        (*r)[n] = rule;
      }
    };
    auto list = [&](std::initializer_list<const char*> names, int from,
                    std::vector<int> positions = {}) {
      for (const char* n : names) {
        Rule rule;
        rule.list_from = from;
        rule.positions = positions;
        (*r)[n] = rule;
      }
    };
    auto range = [&](const char* name, int from, int to) {
      Rule rule;
      rule.range_from = from;
      rule.range_to = to;
      (*r)[name] = rule;
    };
    auto special = [&](const char* name, Rule::Kind kind) {
      Rule rule;
      rule.kind = kind;
      (*r)[name] = rule;
    };
    fields({"SPC", "SPCD", "MPC", "DAREA"}, {1, 4}, true);
    fields({"SUPORT", "ASET", "BSET", "CSET", "QSET", "OMIT"}, {0, 2, 4, 6}, true);
    fields({"SUPORT1", "TEMP", "RBE1"}, {1, 3, 5}, true);
    list({"SPC1"}, 2);
    list({"SET1", "ASET1", "BSET1", "CSET1", "QSET1", "OMIT1"}, 1);
    list({"RBE2"}, 3, {1});
    fields({"FORCE", "MOMENT", "CONM1", "CONM2"}, {1});
    fields({"FORCE1", "MOMENT1"}, {1, 3, 4});
    fields({"FORCE2", "MOMENT2"}, {1, 3, 4, 5, 6});
    fields({"PLOAD"}, {2, 3, 4, 5});
    fields({"CBAR", "CBUSH", "CGAP", "CBEND"}, {2, 3, 4});
    fields({"CBEAM"}, {2, 3, 4, 16, 17});
    fields({"CROD", "CTUBE", "CVISC", "CBUSH1D", "CBUSH2D", "CELAS3", "CELAS4", "CDAMP3", "CDAMP4",
            "CMASS3", "CMASS4"},
           {2, 3});
    fields({"CONROD", "RBAR", "RBAR1", "RROD", "RJOINT", "PLOTEL"}, {1, 2});
    fields({"RTRPLT"}, {1, 2, 3});
    fields({"CELAS1", "CELAS2", "CDAMP1", "CDAMP2", "CMASS1", "CMASS2"}, {2, 4});
    fields({"CFAST"}, {5, 6, 7});
    fields({"CSEAM"}, {8, 9});
    range("CSHEAR", 2, 5);
    range("CQUAD", 2, 10);
    range("CQUADX", 2, 10);
    range("CTRIAX", 2, 7);
    range("CTRIAX6", 2, 7);
    range("CHEXA", 2, 21);
    range("CPENTA", 2, 16);
    range("CTETRA", 2, 11);
    range("CPYRAM", 2, 14);
    special("RBE3", Rule::kRbe3);
    special("CWELD", Rule::kCweld);
    special("SET3", Rule::kSet3);
    special("RSPLINE", Rule::kRspline);
    return r;
  }();
  return *rules;
}

bool IsRealText(std::string_view text) {
  return !ParseInteger(text).has_value() && ParseReal(text, true).has_value();
}

// Streams the data fields of one referencing card into PendingReferences.
class ReferenceCollector {
 public:
  void Start(const Rule* rule, int16_t name) {
    rule_ = rule;
    set_ = nullptr;
    name_ = name;
    previous_ = 0;
    has_previous_ = false;
    thru_ = false;
    stopped_ = false;
    rbe3_ = kWeight;
    gridid_ = false;
    set3_grids_ = false;
  }

  // The grids of the list fields (ids and THRU ranges) from now on are also added to `set`
  // (SET1, once its SID is read).
  void CollectInto(SetLabels* set) { set_ = set; }

  void Field(int index, std::string_view text, PendingReferences& refs) {
    if (rule_ == nullptr || text.empty()) return;
    switch (rule_->kind) {
      case Rule::kFields: {
        const int base = rule_->periodic ? index % 8 : index;
        bool at_position = std::find(rule_->positions.begin(), rule_->positions.end(), base) !=
                           rule_->positions.end();
        if (at_position && (!rule_->periodic || index >= 0)) {
          Grid(text, refs);
          return;
        }
        if (rule_->range_from >= 0 && index >= rule_->range_from && index <= rule_->range_to) {
          Grid(text, refs);
          return;
        }
        if (rule_->list_from >= 0 && index >= rule_->list_from) List(text, refs);
        return;
      }
      case Rule::kRbe3:
        if (index == 2) {
          Grid(text, refs);
        } else if (index >= 4) {
          Rbe3(text, refs);
        }
        return;
      case Rule::kCweld:
        if (index == 3) gridid_ = EqualsIgnoreCase(text, "GRIDID");
        if (index == 2 || index == 4 || index == 5 || (gridid_ && index >= 8 && index <= 23)) {
          Grid(text, refs);
        }
        return;
      case Rule::kSet3:
        if (index == 1) {
          set3_grids_ = EqualsIgnoreCase(text, "GRID") || EqualsIgnoreCase(text, "POINT");
        } else if (index >= 2 && set3_grids_) {
          List(text, refs);
        }
        return;
      case Rule::kRspline:
        if (index == 2 || (index >= 3 && index % 2 == 1)) Grid(text, refs);
        return;
    }
  }

 private:
  enum Rbe3State { kWeight, kComponent, kGrids, kUmGrid, kUmComponent, kDone };

  void Grid(std::string_view text, PendingReferences& refs) {
    std::optional<int64_t> id = ParseInteger(text);
    if (id.has_value() && *id > 0) refs.Add(*id, 0, name_);
  }

  // A grid list with THRU ranges; a real ends it (RBE2 ALPHA), words are skipped.
  void List(std::string_view text, PendingReferences& refs) {
    if (stopped_) return;
    if (EqualsIgnoreCase(text, "THRU")) {
      thru_ = has_previous_;
      return;
    }
    std::optional<int64_t> id = ParseInteger(text);
    if (!id.has_value()) {
      if (IsRealText(text)) stopped_ = true;
      return;
    }
    if (thru_) {
      refs.AddRange(previous_, *id, 0, name_);
      if (set_ != nullptr) set_->AddRange(previous_, *id);
      thru_ = false;
      has_previous_ = false;
      return;
    }
    if (*id > 0) {
      refs.Add(*id, 0, name_);
      if (set_ != nullptr) set_->Add(*id);
    }
    previous_ = *id;
    has_previous_ = true;
  }

  void Rbe3(std::string_view text, PendingReferences& refs) {
    if (EqualsIgnoreCase(text, "UM")) {
      rbe3_ = kUmGrid;
      return;
    }
    if (EqualsIgnoreCase(text, "ALPHA") || EqualsIgnoreCase(text, "TREF")) {
      rbe3_ = kDone;
      return;
    }
    const bool real = IsRealText(text);
    switch (rbe3_) {
      case kWeight:
        rbe3_ = kComponent;
        return;
      case kComponent:
        rbe3_ = kGrids;
        return;
      case kGrids:
        if (real) {
          rbe3_ = kComponent;
        } else {
          Grid(text, refs);
        }
        return;
      case kUmGrid:
        Grid(text, refs);
        rbe3_ = kUmComponent;
        return;
      case kUmComponent:
        rbe3_ = kUmGrid;
        return;
      case kDone:
        return;
    }
  }

  const Rule* rule_ = nullptr;
  SetLabels* set_ = nullptr;
  int16_t name_ = 0;
  int64_t previous_ = 0;
  bool has_previous_ = false, thru_ = false, stopped_ = false;
  Rbe3State rbe3_ = kWeight;
  bool gridid_ = false, set3_grids_ = false;
};

enum class CardKind : uint8_t { kOther, kGrid, kShell, kCord2, kCord1, kGrdset, kRefs };

// One data field of a card read strictly, with where it is written.
struct FieldRef {
  std::string_view text;  // trimmed
  int64_t line_begin = 0;
  int64_t line_number = 0;
  int32_t column = 0;  // fixed: first column; free: token index
  int16_t width = 0;   // fixed: 8 or 16; free: 0
  bool free = false;
  bool right_justified = false;
};

struct PendingShell {
  std::array<int64_t, 8> grids{0, 0, 0, 0, 0, 0, 0, 0};
};

struct Cord2Record {
  int64_t cid = 0, rid = 0;
  SystemType type = SystemType::kRectangular;
  std::array<Vec3, 3> points;
  std::string where;
};

struct Cord1Record {
  int64_t cid = 0;
  SystemType type = SystemType::kRectangular;
  std::array<int64_t, 3> grids{0, 0, 0};
  std::string where;
};

SystemType SystemTypeOf(char letter) {
  return letter == 'C'   ? SystemType::kCylindrical
         : letter == 'S' ? SystemType::kSpherical
                         : SystemType::kRectangular;
}

class NastranParser {
 public:
  explicit NastranParser(const FileResolver* resolver) : resolver_(resolver) {
    // Fields view into these buffers until their card ends: never reallocated.
    scratch_.resize(kMaxStrictLines + 1);
  }

  absl::StatusOr<Deck> Parse(std::string content, std::string name) {
    deck_.format = DeckFormat::kNastran;
    DeckFile main;
    main.name = std::move(name);
    main.content = std::move(content);
    deck_.files.push_back(std::move(main));
    section_ = HasControlSection(deck_.files[0].content) ? Section::kControl : Section::kBulk;
    RETURN_IF_ERROR(ParseFile(0, 0));
    RETURN_IF_ERROR(Finish());
    return std::move(deck_);
  }

 private:
  enum class Section { kControl, kBulk, kAfterEnddata };

  // A BEGIN BULK or CEND line (outside comments) in the main file.
  static bool HasControlSection(std::string_view content) {
    LineScanner scanner(content);
    LineView line;
    while (scanner.Next(line)) {
      std::string_view text = line.text.substr(0, line.text.find('$'));
      text = Trim(text);
      if (EqualsIgnoreCase(text, "CEND") || IsBeginBulk(text)) return true;
    }
    return false;
  }

  static bool IsBeginBulk(std::string_view text) {
    if (!StartsWithIgnoreCase(text, "BEGIN")) return false;
    std::string_view rest = Trim(text.substr(5));
    return StartsWithIgnoreCase(rest, "BULK") || StartsWithIgnoreCase(rest, "SUPER") ||
           StartsWithIgnoreCase(rest, "AUXMODEL") || StartsWithIgnoreCase(rest, "MODULE");
  }

  std::string Where(int64_t line) const { return deck_.Where(file_, line); }

  absl::Status Error(int64_t line, std::string_view what) const {
    return absl::InvalidArgumentError(Cat(Where(line), ": ", what));
  }

  std::string CardLabel() const {
    std::string label = Cat(card_name_, card_large_ ? "*" : "");
    if (!fields_.empty() && !fields_[0].text.empty()) {
      label += Cat(" ", fields_[0].text.substr(0, 20));
    }
    return label;
  }

  absl::Status ParseFile(int32_t file, int depth) {
    const int32_t saved_file = file_;
    file_ = file;
    LineScanner scanner(deck_.files[file].content);
    LineView line;
    while (scanner.Next(line)) {
      std::string_view data = line.text.substr(0, line.text.find('$'));
      std::string_view trimmed = Trim(data);
      if (section_ == Section::kAfterEnddata) continue;
      if (trimmed.empty()) continue;  // comment or blank line
      if (IsInclude(trimmed)) {
        RETURN_IF_ERROR(FinishCard());
        RETURN_IF_ERROR(Include(file, line, scanner, depth));
        file_ = file;
        scanner.Rebind(deck_.files[file].content);
        continue;
      }
      if (section_ == Section::kControl) {
        if (IsBeginBulk(trimmed)) section_ = Section::kBulk;
        continue;
      }
      RETURN_IF_ERROR(BulkLine(line, data));
    }
    RETURN_IF_ERROR(FinishCard());
    file_ = saved_file;
    return absl::OkStatus();
  }

  static bool IsInclude(std::string_view trimmed) {
    if (!StartsWithIgnoreCase(trimmed, "INCLUDE")) return false;
    return trimmed.size() == 7 || IsBlank(trimmed[7]) || trimmed[7] == '\'' || trimmed[7] == '"';
  }

  absl::Status Include(int32_t file, const LineView& first, LineScanner& scanner, int depth) {
    // The name: between quotes (possibly over several lines), else the rest of the line.
    std::string_view rest = Trim(Trim(first.text).substr(7));
    std::string include_name;
    if (!rest.empty() && (rest[0] == '\'' || rest[0] == '"')) {
      const char quote = rest[0];
      rest.remove_prefix(1);
      size_t close = rest.find(quote);
      include_name.append(Trim(rest.substr(0, close)));
      LineView more;
      while (close == std::string_view::npos) {
        if (!scanner.Next(more)) {
          return Error(first.number, "INCLUDE: the quoted file name is not closed");
        }
        std::string_view piece = Trim(more.text);
        close = piece.find(quote);
        include_name.append(Trim(piece.substr(0, close)));
      }
    } else {
      include_name.assign(rest.substr(0, rest.find_first_of(" \t")));
    }
    if (include_name.empty()) return Error(first.number, "INCLUDE without a file name");
    return IncludeFile(file, first.number, include_name, depth);
  }

  absl::Status IncludeFile(int32_t file, int64_t line, const std::string& include_name, int depth) {
    if (resolver_ == nullptr || !*resolver_) {
      return Error(line, Cat("INCLUDE ", Quote(include_name),
                             ": included files are not available for this deck "
                             "(supply them with it)"));
    }
    if (depth + 1 > kMaxIncludeDepth) {
      return Error(line, Cat("INCLUDE ", Quote(include_name),
                             ": includes nest deeper "
                             "than ",
                             kMaxIncludeDepth, " levels"));
    }
    absl::StatusOr<ResolvedFile> resolved = (*resolver_)(include_name, deck_.files[file].name);
    if (!resolved.ok()) {
      return Error(line, Cat("INCLUDE ", Quote(include_name), ": ", resolved.status().message()));
    }
    for (int32_t f = file; f >= 0; f = deck_.files[f].parent) {
      if (deck_.files[f].name == resolved->name) {
        return Error(line, Cat("INCLUDE ", Quote(include_name), ": the file includes itself (",
                               resolved->name, ")"));
      }
    }
    DeckFile included;
    included.name = std::move(resolved->name);
    included.content = std::move(resolved->content);
    included.include_name = include_name;
    included.parent = file;
    included.include_line = line;
    deck_.files.push_back(std::move(included));
    return ParseFile(static_cast<int32_t>(deck_.files.size() - 1), depth + 1);
  }

  // One non-blank bulk data line (comment removed).
  absl::Status BulkLine(const LineView& line, std::string_view data) {
    const bool free = data.find(',') != std::string_view::npos;
    const bool tabs = !free && data.find('\t') != std::string_view::npos;
    std::string_view first;
    if (free) {
      SplitCommas(data, tokens_);
      first = tokens_[0];
    } else if (tabs) {
      ExpandTabs(data, 8, first_field_);
      first = Trim(first_field_);
    } else {
      first = Trim(Columns(data.substr(0, std::min(data.size(), kFixedColumns)), 0, 8));
    }
    const bool continuation = first.empty() || first[0] == '+' || first[0] == '*';
    if (continuation && !in_card_) {
      return Error(line.number,
                   Cat("continuation line ", Quote(first), " without a card before it"));
    }
    std::string name;
    if (!continuation) {
      ToUpper(first, name);  // `first` may view first_field_, which stays as it is
      RETURN_IF_ERROR(FinishCard());
    }
    // The fixed-format text of the line; a tab-expanded copy lives in the buffer of its line
    // within the card (fields view into it until the card ends).
    std::string_view fixed;
    if (tabs) {
      std::string& buffer =
          scratch_[continuation ? std::min<size_t>(card_lines_, kMaxStrictLines) : 0];
      ExpandTabs(data, kFixedColumns, buffer);
      fixed = buffer;
    } else if (!free) {
      fixed = data.substr(0, std::min(data.size(), kFixedColumns));
    }
    if (continuation) {
      const bool large = first.empty() ? card_large_ : first[0] == '*';
      return CardLine(line, free, large, fixed);
    }
    const bool large = !name.empty() && name.back() == '*';
    if (large) name.pop_back();
    if (name == "ENDDATA") {
      section_ = Section::kAfterEnddata;
      return absl::OkStatus();
    }
    ++deck_.card_counts[name];
    StartCard(name, large, line);
    if (!ValidName(name)) {
      deck_.Warn(Cat(Where(line.number), ": ", Quote(first),
                     " is not a bulk data card name; the line is kept as it is"));
    }
    return CardLine(line, free, large, fixed);
  }

  static bool ValidName(std::string_view name) {
    if (name.empty() || !(name[0] >= 'A' && name[0] <= 'Z')) return false;
    return std::all_of(name.begin(), name.end(), [](char c) {
      return (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_';
    });
  }

  void StartCard(const std::string& name, bool large, const LineView& line) {
    in_card_ = true;
    card_name_ = name;
    card_large_ = large;
    card_line_ = line.number;
    card_lines_ = 0;
    data_index_ = 0;
    fields_.clear();
    kind_ = CardKind::kOther;
    shell_kind_ = ShellKind::kQuad4;
    if (name == "GRID") {
      kind_ = CardKind::kGrid;
    } else if (name == "CTRIA3" || name == "CTRIAR") {
      kind_ = CardKind::kShell;
      shell_kind_ = ShellKind::kTria3;
    } else if (name == "CQUAD4" || name == "CQUADR") {
      kind_ = CardKind::kShell;
      shell_kind_ = ShellKind::kQuad4;
    } else if (name == "CTRIA6") {
      kind_ = CardKind::kShell;
      shell_kind_ = ShellKind::kTria6;
    } else if (name == "CQUAD8") {
      kind_ = CardKind::kShell;
      shell_kind_ = ShellKind::kQuad8;
    } else if (name == "CORD2R" || name == "CORD2C" || name == "CORD2S") {
      kind_ = CardKind::kCord2;
    } else if (name == "CORD1R" || name == "CORD1C" || name == "CORD1S") {
      kind_ = CardKind::kCord1;
    } else if (name == "GRDSET") {
      kind_ = CardKind::kGrdset;
    } else if (auto it = Rules().find(name); it != Rules().end()) {
      kind_ = CardKind::kRefs;
      set1_ = name == "SET1";
      collector_.Start(&it->second, deck_.NameIndex(name));
    }
  }

  bool Strict() const { return kind_ == CardKind::kGrid || kind_ == CardKind::kShell; }
  bool StoresFields() const { return kind_ != CardKind::kOther && kind_ != CardKind::kRefs; }

  // Adds the data fields of one physical line of the current card.
  absl::Status CardLine(const LineView& line, bool free, bool large, std::string_view fixed) {
    ++card_lines_;
    card_end_ = line.end;
    if (kind_ == CardKind::kOther) return absl::OkStatus();
    if (StoresFields() && card_lines_ > kMaxStrictLines) {
      if (Strict()) {
        return Error(line.number, Cat(CardLabel(), ": more than ", kMaxStrictLines,
                                      " lines (unexpected continuation lines)"));
      }
      return absl::OkStatus();  // a coordinate system card this long is ignored later
    }
    const int per_line = large ? 4 : 8;
    if (free) {
      const size_t n = tokens_.size();
      if (n > static_cast<size_t>(per_line) + 2 && Strict()) {
        return Error(line.number, absl::StrFormat("%s: free-field line has %d fields, more than %d "
                                                  "(field 1, %d data fields, field 10)",
                                                  CardLabel(), n, per_line + 2, per_line));
      }
      for (int i = 0; i < per_line; ++i) {
        const size_t token = static_cast<size_t>(i) + 1;
        AddField(line, token < n ? tokens_[token] : std::string_view(), true,
                 static_cast<int32_t>(token), 0, false);
      }
      // Tokens past field 10 of a lenient card: further data fields.
      for (size_t token = static_cast<size_t>(per_line) + 2; token < n; ++token) {
        AddField(line, tokens_[token], true, static_cast<int32_t>(token), 0, false);
      }
      return absl::OkStatus();
    }
    const int width = large ? 16 : 8;
    for (int i = 0; i < per_line; ++i) {
      const int column = 8 + i * width;
      std::string_view raw = Columns(fixed, column, width);
      const bool right = static_cast<int>(raw.size()) == width && !IsBlank(raw.back());
      AddField(line, Trim(raw), false, column, static_cast<int16_t>(width), right);
    }
    return absl::OkStatus();
  }

  void AddField(const LineView& line, std::string_view text, bool free, int32_t column,
                int16_t width, bool right) {
    const int index = data_index_++;
    if (kind_ == CardKind::kRefs) {
      if (set1_ && index == 0) {
        // SET1 SID G1 G2 ... (THRU): a node set named by its SID; repeated SIDs merge.
        const int64_t sid = ParseInteger(text).value_or(0);
        if (sid > 0) collector_.CollectInto(&set1_sets_[sid]);
      }
      collector_.Field(index, text, refs_);
      return;
    }
    FieldRef field;
    field.text = text;
    field.line_begin = line.begin;
    field.line_number = line.number;
    field.column = column;
    field.width = width;
    field.free = free;
    field.right_justified = right;
    fields_.push_back(field);
  }

  const FieldRef* FieldAt(size_t index) const {
    return index < fields_.size() ? &fields_[index] : nullptr;
  }
  std::string_view Text(size_t index) const {
    const FieldRef* f = FieldAt(index);
    return f == nullptr ? std::string_view() : f->text;
  }
  int64_t LineOf(size_t index) const {
    const FieldRef* f = FieldAt(index);
    return f == nullptr ? card_line_ : f->line_number;
  }

  absl::Status FieldError(size_t index, std::string_view field_name,
                          std::string_view problem) const {
    return Error(LineOf(index),
                 Cat(CardLabel(), ": field ", field_name, " ", Quote(Text(index)), " ", problem));
  }

  // Integer field; `fallback` when blank (nullopt: required).
  absl::StatusOr<int64_t> Integer(size_t index, std::string_view field_name,
                                  std::optional<int64_t> fallback, int64_t minimum) const {
    std::string_view text = Text(index);
    if (text.empty()) {
      if (fallback.has_value()) return *fallback;
      return FieldError(index, field_name, "is blank but required");
    }
    std::optional<int64_t> value = ParseInteger(text);
    if (!value.has_value()) {
      return FieldError(index, field_name,
                        ParseReal(text, true).has_value()
                            ? "is a real number where an integer is expected"
                            : "is not an integer");
    }
    if (*value < minimum) {
      return FieldError(index, field_name, Cat("must be an integer >= ", minimum));
    }
    return *value;
  }

  absl::StatusOr<double> Real(size_t index, std::string_view field_name) const {
    std::string_view text = Text(index);
    if (text.empty()) return 0.0;
    std::optional<double> value = ParseReal(text, true);
    if (!value.has_value()) {
      return FieldError(index, field_name,
                        "is not a finite real number (or is outside the double range)");
    }
    return *value;
  }

  absl::Status FinishCard() {
    if (!in_card_) return absl::OkStatus();
    in_card_ = false;
    switch (kind_) {
      case CardKind::kGrid:
        return FinishGrid();
      case CardKind::kShell:
        return FinishShell();
      case CardKind::kCord2:
        FinishCord2();
        break;
      case CardKind::kCord1:
        FinishCord1();
        break;
      case CardKind::kGrdset: {
        std::optional<int64_t> cp = ParseInteger(Text(1));
        if (cp.has_value()) grdset_cp_ = *cp;
        break;
      }
      case CardKind::kOther:
      case CardKind::kRefs:
        break;
    }
    return absl::OkStatus();
  }

  absl::Status FinishGrid() {
    static constexpr std::array<std::string_view, 8> kNames = {"ID", "CP", "X1", "X2",
                                                               "X3", "CD", "PS", "SEID"};
    DeckNode node;
    node.file = file_;
    node.line = card_line_;
    node.card_end = card_end_;
    node.style = RealStyle::kNastran;
    ASSIGN_OR_RETURN(node.id, Integer(0, kNames[0], std::nullopt, 1));
    ASSIGN_OR_RETURN(const int64_t cp, Integer(1, kNames[1], -1, 0));
    ASSIGN_OR_RETURN(const int64_t cd, Integer(5, kNames[5], 0, -1));
    (void)cd;
    for (int k = 0; k < 3; ++k) {
      ASSIGN_OR_RETURN(node.written[k], Real(2 + k, kNames[2 + k]));
      const FieldRef* f = FieldAt(2 + k);
      CoordinateField& field = node.fields[k];
      if (f == nullptr) {
        field.line_begin = -1;  // large field without its continuation line
        field.free = !fields_.empty() && fields_[0].free;
        field.width = field.free ? 0 : 16;
        field.column = field.free ? 1 : 8;
        field.right_justified = true;
        continue;
      }
      field.line_begin = f->line_begin;
      field.column = f->column;
      field.width = f->width;
      field.free = f->free;
      field.right_justified = f->right_justified;
    }
    if (cp > std::numeric_limits<int32_t>::max()) return FieldError(1, "CP", "is too large");
    node.system_id = static_cast<int32_t>(cp);  // -1: blank, GRDSET's default applies
    const int32_t index = static_cast<int32_t>(deck_.nodes.size());
    auto [it, inserted] = deck_.node_index.try_emplace({0, node.id}, index);
    if (!inserted) {
      const DeckNode& first = deck_.nodes[it->second];
      return Error(card_line_,
                   absl::StrFormat("%s: duplicate GRID id %d (first defined at %s)", CardLabel(),
                                   node.id, deck_.Where(first.file, first.line)));
    }
    if (!Text(6).empty()) refs_.AddNode(index, deck_.NameIndex("GRID PS"));
    deck_.nodes.push_back(node);
    return absl::OkStatus();
  }

  absl::Status FinishShell() {
    static constexpr std::array<std::string_view, 10> kNames = {"EID", "PID", "G1", "G2", "G3",
                                                                "G4",  "G5",  "G6", "G7", "G8"};
    DeckShell shell;
    shell.kind = shell_kind_;
    shell.file = file_;
    shell.line = card_line_;
    shell.name = deck_.NameIndex(card_name_);
    ASSIGN_OR_RETURN(shell.id, Integer(0, kNames[0], std::nullopt, 1));
    ASSIGN_OR_RETURN(const int64_t pid, Integer(1, kNames[1], shell.id, 1));
    if (pid > std::numeric_limits<int32_t>::max()) {
      return FieldError(1, kNames[1], "does not fit a 32-bit integer");
    }
    shell.part = static_cast<int32_t>(pid);
    const int corners = CornerCount(shell.kind);
    const int total = IsSecondOrder(shell.kind) ? 2 * corners : corners;
    PendingShell pending;
    for (int k = 0; k < total; ++k) {
      const bool corner = k < corners;
      ASSIGN_OR_RETURN(pending.grids[k],
                       Integer(2 + k, kNames[2 + k],
                               corner ? std::nullopt : std::optional<int64_t>(0), corner ? 1 : 0));
      for (int j = 0; j < k; ++j) {
        if (pending.grids[k] != 0 && pending.grids[j] == pending.grids[k]) {
          return Error(
              LineOf(2 + k),
              absl::StrFormat("%s %d has a repeated node: GRID %d is both %s and %s", card_name_,
                              shell.id, pending.grids[k], kNames[2 + j], kNames[2 + k]));
        }
      }
    }
    auto [it, inserted] = shell_index_.try_emplace(shell.id, deck_.shells.size());
    if (!inserted) {
      const DeckShell& first = deck_.shells[it->second];
      return Error(
          card_line_,
          absl::StrFormat("%s %d: duplicate element id (first used by %s at %s)", card_name_,
                          shell.id, deck_.names[first.name], deck_.Where(first.file, first.line)));
    }
    deck_.shells.push_back(shell);
    pending_shells_.push_back(pending);
    return absl::OkStatus();
  }

  void FinishCord2() {
    Cord2Record record;
    record.type = SystemTypeOf(card_name_.back());
    record.where = Cat(Where(card_line_), ": ", CardLabel());
    std::optional<int64_t> cid = ParseInteger(Text(0));
    std::optional<int64_t> rid = Text(1).empty() ? 0 : ParseInteger(Text(1));
    bool ok = cid.has_value() && rid.has_value() && card_lines_ <= kMaxStrictLines;
    for (int k = 0; k < 9 && ok; ++k) {
      std::optional<double> v = Text(2 + k).empty() ? 0.0 : ParseReal(Text(2 + k), true);
      ok = v.has_value();
      if (ok) record.points[k / 3][k % 3] = *v;
    }
    if (!ok) {
      deck_.Warn(Cat(record.where, ": malformed; coordinate system ignored"));
      return;
    }
    record.cid = *cid;
    record.rid = *rid;
    cord2_.push_back(std::move(record));
  }

  void FinishCord1() {
    const int16_t name = deck_.NameIndex(card_name_);
    for (int s = 0; s < 2; ++s) {
      std::optional<int64_t> cid = ParseInteger(Text(4 * s));
      if (!cid.has_value()) continue;
      Cord1Record record;
      record.cid = *cid;
      record.type = SystemTypeOf(card_name_.back());
      record.where = Cat(Where(card_line_), ": ", card_name_, " ", *cid);
      bool ok = true;
      for (int k = 0; k < 3; ++k) {
        std::optional<int64_t> g = ParseInteger(Text(4 * s + 1 + k));
        ok = ok && g.has_value();
        if (g.has_value()) {
          record.grids[k] = *g;
          refs_.Add(*g, 0, name);
        }
      }
      if (ok) {
        cord1_.push_back(std::move(record));
      } else {
        deck_.Warn(Cat(record.where, ": malformed; coordinate system ignored"));
      }
    }
  }

  // Coordinate systems, node positions, shell nodes, references.
  absl::Status Finish() {
    if (deck_.shells.empty()) {
      return absl::InvalidArgumentError(absl::StrFormat(
          "%s: no shell element (CTRIA3, CTRIAR, CQUAD4, CQUADR, CTRIA6, CQUAD8) in the deck "
          "(%d GRID cards)",
          deck_.files[0].name, deck_.nodes.size()));
    }
    for (DeckNode& node : deck_.nodes) {
      if (node.system_id < 0)
        node.system_id = static_cast<int32_t>(std::max<int64_t>(0, grdset_cp_));
    }
    ResolveSystems();
    absl::flat_hash_map<int64_t, int64_t> unresolved;  // CP -> nodes
    for (DeckNode& node : deck_.nodes) {
      if (node.system_id == 0) {
        node.xyz = node.written;
        continue;
      }
      auto it = deck_.systems.find(node.system_id);
      if (it == deck_.systems.end()) {
        node.resolved = false;
        node.xyz = node.written;
        ++unresolved[node.system_id];
      } else {
        node.xyz = it->second.ToBasic(node.written);
      }
    }
    for (const auto& [cp, count] : unresolved) {
      deck_.Warn(absl::StrFormat(
          "%s: coordinate system %d (CP of %d GRID(s)) is not defined or cannot be resolved; "
          "those nodes stay fixed",
          deck_.files[0].name, cp, count));
    }
    for (size_t s = 0; s < deck_.shells.size(); ++s) {
      DeckShell& shell = deck_.shells[s];
      const int corners = CornerCount(shell.kind);
      const int total = IsSecondOrder(shell.kind) ? 2 * corners : corners;
      for (int k = 0; k < total; ++k) {
        const int64_t grid = pending_shells_[s].grids[k];
        if (grid == 0) continue;
        const int32_t node = deck_.NodeIndex(grid);
        if (node < 0) {
          return absl::InvalidArgumentError(absl::StrFormat(
              "%s: %s %d references undefined GRID %d (field G%d)",
              deck_.Where(shell.file, shell.line), deck_.names[shell.name], shell.id, grid, k + 1));
        }
        shell.nodes[k] = node;
      }
    }
    pending_shells_.clear();
    pending_shells_.shrink_to_fit();
    refs_.Resolve(deck_);
    if (!set1_sets_.empty()) {
      const LabelTable nodes = NodeLabelTable(deck_, 0);
      SetStore store(deck_);
      std::vector<int32_t> members;
      for (const auto& [sid, labels] : set1_sets_) {
        members.clear();
        ResolveLabels(labels, nodes, members);
        store.Store(/*element_set=*/false, Cat(sid), members);
      }
      set1_sets_.clear();
    }
    return absl::OkStatus();
  }

  void ResolveSystems() {
    // Duplicate ids make a system ambiguous: none of them is used.
    absl::flat_hash_map<int64_t, int> count;
    for (const Cord2Record& r : cord2_) ++count[r.cid];
    for (const Cord1Record& r : cord1_) ++count[r.cid];
    for (const auto& [cid, n] : count) {
      if (n > 1) {
        deck_.Warn(absl::StrFormat("%s: coordinate system %d is defined %d times; it is not used",
                                   deck_.files[0].name, cid, n));
      }
    }
    auto basic_of = [&](int64_t grid, Vec3& out) {
      const int32_t node = deck_.NodeIndex(grid);
      if (node < 0) return false;
      const DeckNode& n = deck_.nodes[node];
      if (n.system_id == 0) {
        out = n.written;
        return true;
      }
      auto it = deck_.systems.find(n.system_id);
      if (it == deck_.systems.end()) return false;
      out = it->second.ToBasic(n.written);
      return true;
    };
    std::vector<bool> done2(cord2_.size(), false), done1(cord1_.size(), false);
    bool progress = true;
    while (progress) {
      progress = false;
      for (size_t i = 0; i < cord2_.size(); ++i) {
        const Cord2Record& r = cord2_[i];
        if (done2[i] || count[r.cid] > 1 || r.cid == 0) continue;
        const CoordinateSystem* reference = nullptr;
        if (r.rid != 0) {
          auto it = deck_.systems.find(r.rid);
          if (it == deck_.systems.end()) continue;
          reference = &it->second;
        }
        std::array<Vec3, 3> p = r.points;
        if (reference != nullptr) {
          for (Vec3& v : p) v = reference->ToBasic(v);
        }
        done2[i] = true;
        progress = true;
        absl::StatusOr<CoordinateSystem> system = SystemFromPoints(r.type, p[0], p[1], p[2]);
        if (!system.ok()) {
          deck_.Warn(Cat(r.where, ": ", system.status().message()));
          continue;
        }
        deck_.systems[r.cid] = *system;
      }
      for (size_t i = 0; i < cord1_.size(); ++i) {
        const Cord1Record& r = cord1_[i];
        if (done1[i] || count[r.cid] > 1 || r.cid == 0) continue;
        std::array<Vec3, 3> p;
        bool ok = true;
        for (int k = 0; k < 3 && ok; ++k) ok = basic_of(r.grids[k], p[k]);
        if (!ok) continue;
        done1[i] = true;
        progress = true;
        absl::StatusOr<CoordinateSystem> system = SystemFromPoints(r.type, p[0], p[1], p[2]);
        if (!system.ok()) {
          deck_.Warn(Cat(r.where, ": ", system.status().message()));
          continue;
        }
        deck_.systems[r.cid] = *system;
      }
    }
    for (size_t i = 0; i < cord2_.size(); ++i) {
      if (!done2[i] && count[cord2_[i].cid] == 1) {
        deck_.Warn(
            Cat(cord2_[i].where, ": reference system RID ", cord2_[i].rid, " cannot be resolved"));
      }
    }
    for (size_t i = 0; i < cord1_.size(); ++i) {
      if (!done1[i] && count[cord1_[i].cid] == 1) {
        deck_.Warn(Cat(cord1_[i].where, ": its grids are missing or in unresolved systems"));
      }
    }
  }

  const FileResolver* resolver_;
  Deck deck_;
  PendingReferences refs_;
  Section section_ = Section::kBulk;
  int32_t file_ = 0;

  // The card being read.
  bool in_card_ = false;
  std::string card_name_;
  bool card_large_ = false;
  int64_t card_line_ = 0;
  int64_t card_end_ = 0;
  int card_lines_ = 0;
  int data_index_ = 0;
  CardKind kind_ = CardKind::kOther;
  ShellKind shell_kind_ = ShellKind::kQuad4;
  std::vector<FieldRef> fields_;
  std::vector<std::string> scratch_;
  std::string first_field_;
  std::vector<std::string_view> tokens_;
  ReferenceCollector collector_;
  // Reading a SET1 card; every SID's labels (std::map: stored in SID order).
  bool set1_ = false;
  std::map<int64_t, SetLabels> set1_sets_;

  int64_t grdset_cp_ = 0;
  std::vector<PendingShell> pending_shells_;
  absl::flat_hash_map<int64_t, size_t> shell_index_;
  std::vector<Cord2Record> cord2_;
  std::vector<Cord1Record> cord1_;
};

}  // namespace

absl::StatusOr<Deck> ReadNastranDeck(std::string content, std::string name,
                                     const FileResolver* resolver) {
  NastranParser parser(resolver);
  return parser.Parse(std::move(content), std::move(name));
}

}  // namespace shellsmooth::deck
