#include "core/deck/lsdyna_deck.h"

#include <algorithm>
#include <array>
#include <map>
#include <optional>
#include <set>
#include <utility>
#include <vector>

#include "absl/container/flat_hash_map.h"
#include "absl/container/flat_hash_set.h"
#include "absl/status/status.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "core/common/status_macros.h"
#include "core/deck/connection_nodes.h"
#include "core/deck/deck_sets.h"
#include "core/deck/deck_text.h"
#include "core/deck/number_format.h"

namespace shellsmooth::deck {
namespace {

constexpr int kMaxIncludeDepth = 32;

enum class Width : uint8_t { kStandard, kI10, kLong };

// What a *SET_... card lists: node ids, shell ids, part ids, or (the _ADD forms) the SIDs of sets
// of the same kind.
enum class SetKind : uint8_t { kNode, kShell, kPart, kNodeAdd, kShellAdd, kPartAdd };
constexpr int kSetKinds = 6;

enum class Block : uint8_t {
  kNone,
  kNode,
  kShell,
  kInclude,
  kSetList,      // ids of a node or shell set (after the header line)
  kSetGenerate,  // ranges of a node or shell set
  kFirstField,   // node in field 1 of every data line (*BOUNDARY_..._NODE, *LOAD_NODE)
  kFields,       // nodes at fixed field positions of the element's node line
  kSolid,
  kLinear,  // *CONSTRAINED_LINEAR_*: NID of every line after the first
  kInterpolation,
  kEnd,
};

struct PendingShell {
  std::array<int64_t, 8> nodes{0, 0, 0, 0, 0, 0, 0, 0};
};

class LsDynaParser {
 public:
  explicit LsDynaParser(const FileResolver* resolver) : resolver_(resolver) {}

  absl::StatusOr<Deck> Parse(std::string content, std::string name) {
    deck_.format = DeckFormat::kLsDyna;
    DeckFile main;
    main.name = std::move(name);
    main.content = std::move(content);
    deck_.files.push_back(std::move(main));
    RETURN_IF_ERROR(ParseFile(0, 0));
    return Finish();
  }

 private:
  std::string Where(int64_t line) const { return deck_.Where(file_, line); }
  absl::Status Error(int64_t line, std::string_view what) const {
    return absl::InvalidArgumentError(Cat(Where(line), ": ", keyword_, ": ", what));
  }

  absl::Status ParseFile(int32_t file, int depth) {
    const int32_t saved = file_;
    file_ = file;
    LineScanner scanner(deck_.files[file].content);
    LineView line;
    while (scanner.Next(line)) {
      if (block_ == Block::kEnd) continue;
      if (!line.text.empty() && line.text[0] == '$') continue;
      if (!line.text.empty() && line.text[0] == '*') {
        RETURN_IF_ERROR(EndBlock(line.number));
        RETURN_IF_ERROR(StartKeyword(line));
        continue;
      }
      if (Trim(line.text).empty()) continue;
      if (block_ == Block::kInclude) {
        std::string_view text = Trim(line.text);
        if (EndsWith(text, " +")) {
          include_name_.append(Trim(text.substr(0, text.size() - 2)));
          continue;
        }
        include_name_.append(text);
        RETURN_IF_ERROR(Include(file, line.number, depth));
        file_ = file;
        scanner.Rebind(deck_.files[file].content);
        block_ = Block::kNone;
        continue;
      }
      RETURN_IF_ERROR(DataLine(line));
    }
    if (block_ == Block::kInclude) {
      return Error(include_line_, "no file name after the keyword");
    }
    RETURN_IF_ERROR(EndBlock(0));
    file_ = saved;
    return absl::OkStatus();
  }

  absl::Status Include(int32_t file, int64_t line, int depth) {
    const std::string include_name = std::move(include_name_);
    include_name_.clear();
    if (resolver_ == nullptr || !*resolver_) {
      return Error(line, Cat(Quote(include_name),
                             ": included files are not available for this deck "
                             "(supply them with it)"));
    }
    if (depth + 1 > kMaxIncludeDepth) {
      return Error(line, Cat(Quote(include_name), ": includes nest deeper than ", kMaxIncludeDepth,
                             " levels"));
    }
    absl::StatusOr<ResolvedFile> resolved = (*resolver_)(include_name, deck_.files[file].name);
    if (!resolved.ok()) {
      return Error(line, Cat(Quote(include_name), ": ", resolved.status().message()));
    }
    for (int32_t f = file; f >= 0; f = deck_.files[f].parent) {
      if (deck_.files[f].name == resolved->name) {
        return Error(line, Cat(Quote(include_name), ": the file includes itself"));
      }
    }
    DeckFile included;
    included.name = std::move(resolved->name);
    included.content = std::move(resolved->content);
    included.include_name = include_name;
    included.parent = file;
    included.include_line = line;
    deck_.files.push_back(std::move(included));
    const std::string saved_keyword = keyword_;
    RETURN_IF_ERROR(ParseFile(static_cast<int32_t>(deck_.files.size() - 1), depth + 1));
    keyword_ = saved_keyword;
    return absl::OkStatus();
  }

  absl::Status StartKeyword(const LineView& line) {
    // "*NAME[ suffix] [options]": suffix + (long), % (I10), - (standard).
    std::string_view text = Trim(line.text.substr(1));
    std::string_view head = text.substr(0, text.find_first_of(" \t,"));
    std::string_view rest = Trim(text.substr(head.size()));
    Width width = global_width_;
    while (!head.empty() && (head.back() == '+' || head.back() == '%' || head.back() == '-')) {
      width = head.back() == '+'   ? Width::kLong
              : head.back() == '%' ? Width::kI10
                                   : Width::kStandard;
      head.remove_suffix(1);
    }
    if (!rest.empty() && (rest[0] == '+' || rest[0] == '%' || rest[0] == '-') &&
        (rest.size() == 1 || IsBlank(rest[1]))) {
      width = rest[0] == '+' ? Width::kLong : rest[0] == '%' ? Width::kI10 : Width::kStandard;
    }
    std::string name;
    ToUpper(head, name);
    keyword_ = Cat("*", name);
    ++deck_.card_counts[keyword_];
    width_ = width;
    block_ = Block::kNone;
    block_line_ = 0;
    lines_per_entry_ = 1;
    node_line_ = 0;
    skip_first_ = 0;
    positions_.clear();
    title_ = false;
    set_kind_ = SetKind::kNode;
    set_ = nullptr;
    name_index_ = -1;  // named on its first reference (Reason())
    if (name == "KEYWORD") {
      std::string upper;
      ToUpper(rest, upper);
      if (Contains(upper, "LONG=Y")) global_width_ = Width::kLong;
      if (Contains(upper, "I10=Y")) global_width_ = Width::kI10;
      return absl::OkStatus();
    }
    if (name == "END") {
      block_ = Block::kEnd;
      return absl::OkStatus();
    }
    if (name == "NODE") {
      block_ = Block::kNode;
      return absl::OkStatus();
    }
    if (name == "INCLUDE") {
      block_ = Block::kInclude;
      include_line_ = line.number;
      include_name_.clear();
      return absl::OkStatus();
    }
    if (StartsWith(name, "INCLUDE_")) {
      if (name == "INCLUDE_PATH" || name == "INCLUDE_PATH_RELATIVE") return absl::OkStatus();
      return Error(line.number,
                   "this include variant renumbers or transforms what it includes, which is "
                   "not supported (use *INCLUDE)");
    }
    std::vector<std::string_view> options;
    for (size_t start = 0;;) {
      const size_t underscore = name.find('_', start);
      options.push_back(std::string_view(name).substr(start, underscore - start));
      if (underscore == std::string::npos) break;
      start = underscore + 1;
    }
    auto has = [&](std::string_view option) {
      return std::find(options.begin() + 1, options.end(), option) != options.end();
    };
    if (StartsWith(name, "ELEMENT_SHELL")) {
      if (has("COMPOSITE") || has("SHL4") || has("NURBS")) {
        return Error(line.number,
                     "this shell element variant is not supported (the smoother needs "
                     "*ELEMENT_SHELL with THICKNESS, BETA, MCID, OFFSET or DOF options only)");
      }
      block_ = Block::kShell;
      lines_per_entry_ = 1 + ((has("THICKNESS") || has("BETA") || has("MCID")) ? 1 : 0) +
                         (has("OFFSET") ? 1 : 0) + (has("DOF") ? 1 : 0);
      return absl::OkStatus();
    }
    title_ = has("TITLE");
    if (name == "SET_NODE_ADD" || name == "SET_NODE_ADD_TITLE" || name == "SET_SHELL_ADD" ||
        name == "SET_SHELL_ADD_TITLE" || name == "SET_PART_ADD" || name == "SET_PART_ADD_TITLE") {
      // SIDs of sets of the same kind (the _ADVANCED form, with a type per SID, is not read).
      block_ = Block::kSetList;
      set_kind_ = StartsWith(name, "SET_NODE")    ? SetKind::kNodeAdd
                  : StartsWith(name, "SET_SHELL") ? SetKind::kShellAdd
                                                  : SetKind::kPartAdd;
      skip_first_ = 1 + (title_ ? 1 : 0);
      return absl::OkStatus();
    }
    if (name == "SET_PART" || name == "SET_PART_TITLE" || name == "SET_PART_LIST" ||
        name == "SET_PART_LIST_TITLE" || name == "SET_PART_LIST_GENERATE" ||
        name == "SET_PART_LIST_GENERATE_TITLE") {
      // Part sets reference no node: read for their names only (Deck::element_sets).
      block_ = Contains(name, "GENERATE") ? Block::kSetGenerate : Block::kSetList;
      set_kind_ = SetKind::kPart;
      skip_first_ = 1 + (title_ ? 1 : 0);
      return absl::OkStatus();
    }
    if (StartsWith(name, "SET_NODE")) {
      if (name == "SET_NODE" || name == "SET_NODE_TITLE" || name == "SET_NODE_LIST" ||
          name == "SET_NODE_LIST_TITLE") {
        block_ = Block::kSetList;
      } else if (StartsWith(name, "SET_NODE_LIST_GENERATE")) {
        block_ = Block::kSetGenerate;
      } else {
        Unchecked(line.number);
      }
      skip_first_ = 1 + (title_ ? 1 : 0);
      return absl::OkStatus();
    }
    if (name == "SET_SHELL" || name == "SET_SHELL_TITLE" || name == "SET_SHELL_LIST" ||
        name == "SET_SHELL_LIST_TITLE" || name == "SET_SHELL_LIST_GENERATE" ||
        name == "SET_SHELL_LIST_GENERATE_TITLE") {
      // Shell sets reference no node: read for their names only (Deck::element_sets).
      block_ = Contains(name, "GENERATE") ? Block::kSetGenerate : Block::kSetList;
      set_kind_ = SetKind::kShell;
      skip_first_ = 1 + (title_ ? 1 : 0);
      return absl::OkStatus();
    }
    if (StartsWith(name, "BOUNDARY_") && Contains(name, "_NODE") && !Contains(name, "_SET")) {
      block_ = Block::kFirstField;
      lines_per_entry_ = has("ID") ? 2 : 1;
      node_line_ = has("ID") ? 1 : 0;
      return absl::OkStatus();
    }
    if (name == "LOAD_NODE" || name == "LOAD_NODE_POINT") {
      block_ = Block::kFirstField;
      return absl::OkStatus();
    }
    if (StartsWith(name, "ELEMENT_BEAM")) {
      Fields({2, 3, 4},
             1 + (has("THICKNESS") || has("SCALAR") || has("SCALR") || has("SECTION") ? 1 : 0) +
                 (has("PID") ? 1 : 0) + (has("OFFSET") ? 1 : 0) + (has("ORIENTATION") ? 1 : 0) +
                 (has("WARPAGE") ? 1 : 0) + (has("ELBOW") ? 1 : 0));
      return absl::OkStatus();
    }
    if (StartsWith(name, "ELEMENT_DISCRETE")) {
      Fields({2, 3}, has("LCO") ? 2 : 1);
      return absl::OkStatus();
    }
    if (name == "ELEMENT_MASS") {
      Fields({1}, 1);
      return absl::OkStatus();
    }
    if (StartsWith(name, "ELEMENT_INERTIA")) {
      Fields({1}, has("OFFSET") ? 4 : 3);
      return absl::OkStatus();
    }
    if (name == "ELEMENT_PLOTEL") {
      Fields({1, 2}, 1);
      return absl::OkStatus();
    }
    if (StartsWith(name, "ELEMENT_SOLID") || StartsWith(name, "ELEMENT_TSHELL")) {
      block_ = Block::kSolid;
      return absl::OkStatus();
    }
    if (StartsWith(name, "CONSTRAINED_")) {
      const int id_line = has("ID") ? 1 : 0;
      if (name == "CONSTRAINED_EXTRA_NODES_NODE") {
        Fields({1}, 1);
      } else if (StartsWith(name, "CONSTRAINED_SPOTWELD") ||
                 StartsWith(name, "CONSTRAINED_RIVET")) {
        Fields({0, 1}, 1 + id_line, id_line);
      } else if (StartsWith(name, "CONSTRAINED_JOINT_")) {
        Fields({0, 1, 2, 3, 4, 5}, 1 + id_line + (has("LOCAL") ? 1 : 0) + (has("FAILURE") ? 1 : 0),
               id_line);
      } else if (StartsWith(name, "CONSTRAINED_LINEAR_GLOBAL") ||
                 StartsWith(name, "CONSTRAINED_LINEAR_LOCAL")) {
        block_ = Block::kLinear;
      } else if (StartsWith(name, "CONSTRAINED_INTERPOLATION")) {
        block_ = Block::kInterpolation;
      } else if (Contains(name, "_SET") || Contains(name, "RIGID_BODIES") ||
                 Contains(name, "NODAL_RIGID_BODY") || Contains(name, "GENERALIZED_WELD")) {
        // Node sets or parts: their nodes are reached through *SET_NODE.
      } else {
        Unchecked(line.number);
      }
      return absl::OkStatus();
    }
    return absl::OkStatus();
  }

  void Fields(std::vector<int> positions, int lines_per_entry, int node_line = 0) {
    block_ = Block::kFields;
    positions_ = std::move(positions);
    lines_per_entry_ = std::max(1, lines_per_entry);
    node_line_ = node_line;
  }

  void Unchecked(int64_t line) {
    if (unchecked_.insert(keyword_).second) {
      deck_.Warn(
          Cat(Where(line), ": ", keyword_, " is kept but not inspected for connection nodes"));
    }
  }

  absl::Status EndBlock(int64_t) { return absl::OkStatus(); }

  // Splits a data line into fields of `widths` (the last width repeats) or comma tokens.
  void SplitFields(const LineView& line, std::initializer_list<int> widths) {
    fields_.clear();
    starts_.clear();
    free_ = line.text.find(',') != std::string_view::npos;
    if (free_) {
      SplitCommas(line.text, fields_);
      for (size_t i = 0; i < fields_.size(); ++i) starts_.push_back(static_cast<int>(i));
      return;
    }
    std::string_view text = line.text;
    if (text.find('\t') != std::string_view::npos) {
      ExpandTabs(text, std::string::npos, expanded_);
      text = expanded_;
    }
    current_line_ = text;
    int column = 0;
    auto it = widths.begin();
    int width = *it;
    while (column < static_cast<int>(text.size())) {
      fields_.push_back(Trim(Columns(text, column, width)));
      starts_.push_back(column);
      widths_.resize(fields_.size());
      widths_.back() = width;
      column += width;
      if (it + 1 != widths.end()) width = *++it;
    }
  }

  // The keyword's index in Deck::names, added on first use: keywords that reference nothing take
  // no name.
  int16_t Reason() {
    if (name_index_ < 0) name_index_ = deck_.NameIndex(keyword_);
    return name_index_;
  }

  int IdWidth() const { return width_ == Width::kLong ? 20 : width_ == Width::kI10 ? 10 : 8; }
  // Width of the fields of non-element keywords (sets, boundaries, loads): 10, long 20.
  int CardWidth() const { return width_ == Width::kLong ? 20 : 10; }

  std::string_view FieldText(size_t i) const {
    return i < fields_.size() ? fields_[i] : std::string_view();
  }

  void RefAt(size_t i) {
    std::optional<int64_t> id = ParseInteger(FieldText(i));
    if (id.has_value() && *id > 0) refs_.Add(*id, 0, Reason());
  }

  absl::Status DataLine(const LineView& line) {
    const int index = block_line_++;
    switch (block_) {
      case Block::kNone:
      case Block::kEnd:
      case Block::kInclude:
        return absl::OkStatus();
      case Block::kNode:
        return NodeLine(line);
      case Block::kShell:
        if (index % lines_per_entry_ != 0) return absl::OkStatus();
        return ShellLine(line);
      case Block::kSetList: {
        if (index < skip_first_ - 1) return absl::OkStatus();  // the title
        const int w = CardWidth();
        SplitFields(line, {w});
        if (index == skip_first_ - 1) return SetHeader();
        for (size_t i = 0; i < fields_.size(); ++i) {
          if (set_kind_ == SetKind::kNode) RefAt(i);
          std::optional<int64_t> id = ParseInteger(FieldText(i));
          if (set_ != nullptr && id.has_value() && *id > 0) set_->Add(*id);
        }
        return absl::OkStatus();
      }
      case Block::kSetGenerate: {
        if (index < skip_first_ - 1) return absl::OkStatus();
        const int w = CardWidth();
        SplitFields(line, {w});
        if (index == skip_first_ - 1) return SetHeader();
        for (size_t i = 0; i + 1 < fields_.size(); i += 2) {
          std::optional<int64_t> lo = ParseInteger(fields_[i]), hi = ParseInteger(fields_[i + 1]);
          if (lo.has_value() && hi.has_value() && *lo > 0) {
            if (set_kind_ == SetKind::kNode) refs_.AddRange(*lo, *hi, 0, Reason());
            if (set_ != nullptr) set_->AddRange(*lo, *hi);
          }
        }
        return absl::OkStatus();
      }
      case Block::kFirstField: {
        if (index % lines_per_entry_ != node_line_) return absl::OkStatus();
        const int w = CardWidth();
        SplitFields(line, {w});
        RefAt(0);
        return absl::OkStatus();
      }
      case Block::kFields: {
        if (index % lines_per_entry_ != node_line_) return absl::OkStatus();
        const bool element = StartsWith(keyword_, "*ELEMENT");
        const int w = element ? IdWidth() : CardWidth();
        if (keyword_ == "*ELEMENT_MASS" && width_ != Width::kLong) {
          SplitFields(line, {w, w, 16, w});
        } else {
          SplitFields(line, {w});
        }
        for (int p : positions_) RefAt(static_cast<size_t>(p));
        return absl::OkStatus();
      }
      case Block::kSolid: {
        const int w = IdWidth();
        SplitFields(line, {w});
        size_t nonblank = 0;
        for (std::string_view f : fields_) nonblank += f.empty() ? 0 : 1;
        if (solid_nodes_next_) {
          for (size_t i = 0; i < fields_.size(); ++i) RefAt(i);
          solid_nodes_next_ = false;
          return absl::OkStatus();
        }
        if (nonblank <= 2) {
          solid_nodes_next_ = true;  // EID PID line of the two-line format
          return absl::OkStatus();
        }
        for (size_t i = 2; i < fields_.size(); ++i) RefAt(i);
        return absl::OkStatus();
      }
      case Block::kLinear: {
        if (index == 0) return absl::OkStatus();
        SplitFields(line, {CardWidth()});
        RefAt(0);
        return absl::OkStatus();
      }
      case Block::kInterpolation: {
        SplitFields(line, {CardWidth()});
        if (index == 0) {
          RefAt(1);
          std::optional<int64_t> ityp = ParseInteger(FieldText(4));
          interpolation_nodes_ = ityp.has_value() && *ityp == 1;
        } else if (interpolation_nodes_) {
          RefAt(0);
        }
        return absl::OkStatus();
      }
    }
    return absl::OkStatus();
  }

  // The first card of a set (SID DA1 ... in fields_): the set its data lines go to. A blank or
  // non-positive SID names no set (the lines are still read for connection nodes).
  absl::Status SetHeader() {
    std::optional<int64_t> sid = ParseInteger(FieldText(0));
    set_ = sid.has_value() && *sid > 0 ? &sets_[static_cast<int>(set_kind_)][*sid] : nullptr;
    return absl::OkStatus();
  }

  absl::Status NodeLine(const LineView& line) {
    const int id_width = IdWidth();
    const int real_width = width_ == Width::kLong ? 20 : 16;
    SplitFields(line, {id_width, real_width, real_width, real_width, id_width});
    DeckNode node;
    node.file = file_;
    node.line = line.number;
    node.card_end = line.end;
    node.style = RealStyle::kFortran;
    std::optional<int64_t> id = ParseInteger(FieldText(0));
    if (!id.has_value() || *id < 1) {
      return Error(line.number, Cat("NID ", Quote(FieldText(0)), " is not an integer >= 1"));
    }
    node.id = *id;
    for (int k = 0; k < 3; ++k) {
      std::string_view text = FieldText(1 + k);
      if (!text.empty()) {
        std::optional<double> v = ParseReal(text, false);
        if (!v.has_value()) {
          return Error(line.number, absl::StrFormat("node %d: %c %s is not a finite real number",
                                                    node.id, "XYZ"[k], Quote(text)));
        }
        node.written[k] = *v;
      }
      CoordinateField& field = node.fields[k];
      field.line_begin = line.begin;
      field.free = free_;
      if (free_) {
        field.column = 1 + k;
      } else {
        field.column = id_width + k * real_width;
        field.width = static_cast<int16_t>(real_width);
        std::string_view raw = Columns(current_line_, field.column, real_width);
        field.right_justified =
            static_cast<int>(raw.size()) == real_width ? !IsBlank(raw.back()) : raw.empty();
        if (raw.empty() || Trim(raw).empty()) field.right_justified = true;
      }
    }
    node.xyz = node.written;
    const int32_t index = static_cast<int32_t>(deck_.nodes.size());
    auto [it, inserted] = deck_.node_index.try_emplace({0, node.id}, index);
    if (!inserted) {
      const DeckNode& first = deck_.nodes[it->second];
      return Error(line.number, absl::StrFormat("duplicate node id %d (first defined at %s)",
                                                node.id, deck_.Where(first.file, first.line)));
    }
    deck_.nodes.push_back(node);
    return absl::OkStatus();
  }

  absl::Status ShellLine(const LineView& line) {
    const int w = IdWidth();
    SplitFields(line, {w});
    DeckShell shell;
    shell.file = file_;
    shell.line = line.number;
    shell.name = Reason();
    static constexpr std::array<std::string_view, 10> kNames = {"EID", "PID", "N1", "N2", "N3",
                                                                "N4",  "N5",  "N6", "N7", "N8"};
    std::array<int64_t, 10> values{};
    for (int i = 0; i < 10; ++i) {
      std::string_view text = FieldText(i);
      if (text.empty()) continue;
      std::optional<int64_t> v = ParseInteger(text);
      if (!v.has_value() || *v < 0) {
        return Error(line.number, Cat(kNames[i], " ", Quote(text), " is not an integer >= 0"));
      }
      values[i] = *v;
    }
    if (values[0] < 1) return Error(line.number, "EID must be an integer >= 1");
    for (int i = 2; i < 5; ++i) {
      if (values[i] < 1) {
        return Error(line.number,
                     absl::StrFormat("element %d: %s is blank or 0", values[0], kNames[i]));
      }
    }
    if (values[1] > std::numeric_limits<int32_t>::max()) {
      return Error(line.number, "PID does not fit a 32-bit integer");
    }
    shell.id = values[0];
    shell.part = static_cast<int32_t>(values[1]);
    const bool triangle = values[5] == 0 || values[5] == values[4];
    const bool second = values[6] != 0 || values[7] != 0 || values[8] != 0 || values[9] != 0;
    PendingShell pending;
    if (triangle) {
      shell.kind = second ? ShellKind::kTria6 : ShellKind::kTria3;
      pending.nodes = {values[2], values[3], values[4], 0, 0, 0, 0, 0};
      if (second) {
        pending.nodes[3] = values[6];
        pending.nodes[4] = values[7];
        pending.nodes[5] = values[8];
      }
    } else {
      shell.kind = second ? ShellKind::kQuad8 : ShellKind::kQuad4;
      pending.nodes = {values[2], values[3], values[4], values[5],
                       values[6], values[7], values[8], values[9]};
      if (!second) std::fill(pending.nodes.begin() + 4, pending.nodes.end(), 0);
    }
    const int corners = CornerCount(shell.kind);
    for (int k = 0; k < corners; ++k) {
      for (int j = 0; j < k; ++j) {
        if (pending.nodes[j] == pending.nodes[k]) {
          return Error(line.number,
                       absl::StrFormat("element %d repeats node %d", shell.id, pending.nodes[k]));
        }
      }
    }
    auto [it, inserted] = shell_index_.try_emplace(shell.id, deck_.shells.size());
    if (!inserted) {
      const DeckShell& first = deck_.shells[it->second];
      return Error(line.number, absl::StrFormat("duplicate element id %d (first at %s)", shell.id,
                                                deck_.Where(first.file, first.line)));
    }
    deck_.shells.push_back(shell);
    pending_.push_back(pending);
    return absl::OkStatus();
  }

  absl::StatusOr<Deck> Finish() {
    if (deck_.shells.empty()) {
      return absl::InvalidArgumentError(
          absl::StrFormat("%s: no *ELEMENT_SHELL element in the deck (%d nodes)",
                          deck_.files[0].name, deck_.nodes.size()));
    }
    for (size_t s = 0; s < deck_.shells.size(); ++s) {
      DeckShell& shell = deck_.shells[s];
      for (int k = 0; k < 8; ++k) {
        const int64_t id = pending_[s].nodes[k];
        if (id == 0) continue;
        const int32_t node = deck_.NodeIndex(id);
        if (node < 0) {
          return absl::InvalidArgumentError(absl::StrFormat(
              "%s: %s: element %d references undefined node %d",
              deck_.Where(shell.file, shell.line), deck_.names[shell.name], shell.id, id));
        }
        shell.nodes[k] = node;
      }
    }
    pending_.clear();
    refs_.Resolve(deck_);
    StoreSets();
    return std::move(deck_);
  }

  // The sets read, resolved into Deck::node_sets (node sets) and element_sets (shell and part
  // sets: a part set holds the shells of its parts), each named by its SID. An _ADD set holds
  // the members of the sets of its kind it lists (_ADD sets included, to any depth; a cycle or
  // an unknown SID adds nothing). A part set whose SID a shell set also has is not kept (warned).
  void StoreSets() {
    SetStore store(deck_);
    std::array<std::map<int64_t, std::vector<int32_t>>, 3> resolved;  // node, shell, part
    const auto base = [&](SetKind kind, const LabelTable& table) {
      for (const auto& [sid, labels] : Sets(kind)) {
        std::vector<int32_t>& members = resolved[static_cast<int>(kind)][sid];
        ResolveLabels(labels, table, members);
      }
    };
    if (!Sets(SetKind::kNode).empty()) base(SetKind::kNode, NodeLabelTable(deck_, 0));
    if (!Sets(SetKind::kShell).empty()) base(SetKind::kShell, ShellLabelTable(deck_));
    if (!Sets(SetKind::kPart).empty()) base(SetKind::kPart, PartLabelTable(deck_));
    for (int k = 0; k < 3; ++k) {
      const SetKind add = static_cast<SetKind>(k + 3);
      for (const auto& [sid, labels] : Sets(add)) {
        std::vector<int32_t>& members = resolved[k][sid];
        std::set<int64_t> visiting{sid};
        AddListedSets(add, labels, resolved[k], visiting, members);
      }
    }
    for (auto& [sid, members] : resolved[0]) store.Store(false, Cat(sid), std::move(members));
    for (auto& [sid, members] : resolved[1]) store.Store(true, Cat(sid), std::move(members));
    for (auto& [sid, members] : resolved[2]) {
      if (resolved[1].count(sid) != 0) {
        deck_.Warn(Cat(deck_.files[0].name, ": *SET_PART ", sid,
                       " has the SID of a *SET_SHELL; set ", sid, " is the shell set"));
        continue;
      }
      store.Store(true, Cat(sid), std::move(members));
    }
  }

  // Appends to `members` the members of the sets `labels` lists (SIDs of sets of kind `add`'s
  // base kind, or of `add` sets themselves, expanded through `visiting`).
  void AddListedSets(SetKind add, const SetLabels& labels,
                     const std::map<int64_t, std::vector<int32_t>>& base_sets,
                     std::set<int64_t>& visiting, std::vector<int32_t>& members) {
    std::vector<int64_t> sids = labels.ids;
    for (const auto& [lo, hi] : labels.ranges) {
      for (auto it = base_sets.lower_bound(lo); it != base_sets.end() && it->first <= hi; ++it) {
        sids.push_back(it->first);
      }
    }
    for (int64_t sid : sids) {
      if (auto it = base_sets.find(sid); it != base_sets.end() && !Sets(add).count(sid)) {
        members.insert(members.end(), it->second.begin(), it->second.end());
      }
      if (auto it = Sets(add).find(sid); it != Sets(add).end() && visiting.insert(sid).second) {
        AddListedSets(add, it->second, base_sets, visiting, members);
      }
    }
  }

  std::map<int64_t, SetLabels>& Sets(SetKind kind) { return sets_[static_cast<int>(kind)]; }

  const FileResolver* resolver_;
  Deck deck_;
  PendingReferences refs_;
  int32_t file_ = 0;
  Width global_width_ = Width::kStandard;
  Width width_ = Width::kStandard;
  Block block_ = Block::kNone;
  std::string keyword_;
  int16_t name_index_ = 0;
  int block_line_ = 0;
  int lines_per_entry_ = 1;
  int node_line_ = 0;
  int skip_first_ = 0;
  bool title_ = false;
  bool solid_nodes_next_ = false;
  bool interpolation_nodes_ = false;
  std::vector<int> positions_;
  std::string include_name_;
  int64_t include_line_ = 0;
  absl::flat_hash_set<std::string> unchecked_;

  std::vector<std::string_view> fields_;
  std::vector<int> starts_;
  std::vector<int> widths_;
  bool free_ = false;
  std::string expanded_;
  std::string_view current_line_;

  std::vector<PendingShell> pending_;
  absl::flat_hash_map<int64_t, size_t> shell_index_;

  // *SET_NODE* / *SET_SHELL* / *SET_PART* and their _ADD forms by kind and SID (std::map: stored
  // in SID order); set_ is the one being read.
  SetKind set_kind_ = SetKind::kNode;
  SetLabels* set_ = nullptr;
  std::array<std::map<int64_t, SetLabels>, kSetKinds> sets_;
};

}  // namespace

absl::StatusOr<Deck> ReadLsDynaDeck(std::string content, std::string name,
                                    const FileResolver* resolver) {
  LsDynaParser parser(resolver);
  return parser.Parse(std::move(content), std::move(name));
}

}  // namespace shellsmooth::deck
