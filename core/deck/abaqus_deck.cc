#include "core/deck/abaqus_deck.h"

#include <algorithm>
#include <array>
#include <optional>
#include <tuple>
#include <utility>
#include <vector>

#include "absl/container/flat_hash_map.h"
#include "absl/container/flat_hash_set.h"
#include "absl/status/status.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "core/common/status_macros.h"
#include "core/deck/connection_nodes.h"
#include "core/deck/deck_sets.h"
#include "core/deck/deck_text.h"
#include "core/deck/number_format.h"

namespace shellsmooth::deck {
namespace {

constexpr int kMaxIncludeDepth = 32;
constexpr int32_t kCylindricalSystem = -1000;  // SYSTEM=C: cylindrical about the global z
constexpr int32_t kUnresolvedSystem = -2000;   // SYSTEM=S, or after a non-blank *SYSTEM

enum class Block : uint8_t {
  kNone,
  kNode,
  kElement,
  kNset,
  kElset,
  kFirstField,  // *BOUNDARY, *CLOAD, *KINEMATIC COUPLING
  kMpc,
  kEquation,
  kSurface,
  kSystem,
  kInstance,
};

// The smoothed shell types: corner count and whether they have midside nodes.
std::optional<ShellKind> ShellType(std::string_view type) {
  static const auto* types = new absl::flat_hash_map<std::string, ShellKind>{
      {"S3", ShellKind::kTria3},    {"S3R", ShellKind::kTria3},  {"S3RS", ShellKind::kTria3},
      {"STRI3", ShellKind::kTria3}, {"S4", ShellKind::kQuad4},   {"S4R", ShellKind::kQuad4},
      {"S4RS", ShellKind::kQuad4},  {"S4R5", ShellKind::kQuad4}, {"S4RSW", ShellKind::kQuad4},
      {"S8R", ShellKind::kQuad8},   {"S8R5", ShellKind::kQuad8}, {"STRI65", ShellKind::kTria6},
  };
  auto it = types->find(std::string(type));
  if (it == types->end()) return std::nullopt;
  return it->second;
}

// Nodes per element of common non-shell types (0: unknown, the data line decides).
int NodesPerElement(std::string_view type) {
  struct Prefix {
    const char* prefix;
    int nodes;
  };
  static constexpr Prefix kPrefixes[] = {
      {"C3D27", 27},  {"C3D20", 20},   {"C3D15", 15},   {"C3D10", 10},   {"C3D8", 8},
      {"C3D6", 6},    {"C3D4", 4},     {"SC8", 8},      {"SC6", 6},      {"B31", 2},
      {"B32", 3},     {"B33", 2},      {"B21", 2},      {"B22", 3},      {"B23", 2},
      {"T3D2", 2},    {"T3D3", 3},     {"T2D2", 2},     {"SPRING1", 1},  {"SPRING2", 2},
      {"SPRINGA", 2}, {"DASHPOT1", 1}, {"DASHPOT2", 2}, {"DASHPOTA", 2}, {"MASS", 1},
      {"ROTARYI", 1}, {"M3D3", 3},     {"M3D4", 4},     {"M3D8", 8},     {"M3D6", 6},
      {"S9R5", 9},    {"GAPUNI", 2},   {"JOINTC", 2},
  };
  for (const Prefix& p : kPrefixes) {
    if (StartsWith(type, p.prefix)) return p.nodes;
  }
  return 0;
}

struct Parameter {
  std::string name;   // upper case, blanks removed
  std::string value;  // as written (trimmed, quotes removed)
};

// A set reference waiting for the whole deck: a node label or a set name in `scope`.
struct SetItem {
  int32_t scope = 0;
  int64_t id = 0;    // node / element label, or 0 when `name` is used
  std::string name;  // upper-case set name
};

struct NamedSet {
  // Adds a label; repeated labels are dropped now and then, so that memory follows the distinct
  // labels rather than the input.
  void Add(int64_t id) {
    ids.push_back(id);
    if (ids.size() >= compact_at) {
      std::sort(ids.begin(), ids.end());
      ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
      compact_at = std::max(compact_at, 2 * ids.size());
    }
  }
  size_t compact_at = size_t{1} << 16;
  std::vector<int64_t> ids;
  std::vector<std::pair<int64_t, int64_t>> ranges;
  std::vector<SetItem> sets;        // nested set names
  std::vector<std::string> elsets;  // *NSET, ELSET=: nodes of these element sets (same scope)
};

struct PendingShell {
  std::array<int64_t, 8> nodes{0, 0, 0, 0, 0, 0, 0, 0};
};

struct SetReference {
  SetItem item;
  int16_t reason = 0;
  bool element_set = false;  // an ELSET: the nodes of its shells
  bool surface = false;      // a *SURFACE name
};

struct Surface {
  bool nodes = false;  // TYPE=NODE
  std::vector<SetItem> items;
};

class AbaqusParser {
 public:
  explicit AbaqusParser(const FileResolver* resolver) : resolver_(resolver) {}

  absl::StatusOr<Deck> Parse(std::string content, std::string name) {
    deck_.format = DeckFormat::kAbaqus;
    DeckFile main;
    main.name = std::move(name);
    main.content = std::move(content);
    deck_.files.push_back(std::move(main));
    RETURN_IF_ERROR(ParseFile(0, 0));
    RETURN_IF_ERROR(FinishElement());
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
    bytes_read_ += static_cast<int64_t>(deck_.files[file].content.size());
    LineScanner scanner(deck_.files[file].content);
    LineView line;
    std::string keyword_text;
    int64_t keyword_line = 0;
    bool continued = false;
    while (scanner.Next(line)) {
      std::string_view text = line.text;
      if (continued) {
        keyword_text.append(text);
        continued = !Trim(text).empty() && Trim(text).back() == ',';
        if (!continued) RETURN_IF_ERROR(Keyword(keyword_text, keyword_line, file, scanner, depth));
        continue;
      }
      if (StartsWith(text, "**")) continue;
      if (!Trim(text).empty() && Trim(text)[0] == '*') {
        RETURN_IF_ERROR(FinishElement());
        keyword_text.assign(Trim(text));
        keyword_line = line.number;
        continued = keyword_text.back() == ',';
        if (!continued) RETURN_IF_ERROR(Keyword(keyword_text, keyword_line, file, scanner, depth));
        continue;
      }
      if (Trim(text).empty()) continue;
      RETURN_IF_ERROR(DataLine(line));
    }
    if (continued) RETURN_IF_ERROR(Keyword(keyword_text, keyword_line, file, scanner, depth));
    RETURN_IF_ERROR(FinishElement());
    file_ = saved;
    return absl::OkStatus();
  }

  static std::string Unquote(std::string_view s) {
    s = Trim(s);
    if (s.size() >= 2 && s.front() == '"' && s.back() == '"') s = s.substr(1, s.size() - 2);
    return std::string(s);
  }

  static std::string Normalised(std::string_view s) {
    std::string out;
    for (char c : s) {
      if (IsBlank(c)) {
        if (!out.empty() && out.back() != ' ') out.push_back(' ');
      } else {
        out.push_back(Upper(c));
      }
    }
    while (!out.empty() && out.back() == ' ') out.pop_back();
    return out;
  }

  const Parameter* Param(std::string_view name) const {
    for (const Parameter& p : params_) {
      if (p.name == name) return &p;
    }
    return nullptr;
  }
  std::string ParamUpper(std::string_view name) const {
    const Parameter* p = Param(name);
    if (p == nullptr) return "";
    std::string out;
    ToUpper(p->value, out);
    return out;
  }

  absl::Status Keyword(std::string_view text, int64_t line, int32_t file, LineScanner& scanner,
                       int depth) {
    std::vector<std::string_view> tokens;
    SplitCommas(text.substr(1), tokens);
    keyword_ = "*" + Normalised(tokens[0]);
    params_.clear();
    for (size_t i = 1; i < tokens.size(); ++i) {
      if (tokens[i].empty()) continue;
      Parameter p;
      const size_t eq = tokens[i].find('=');
      std::string raw_name(tokens[i].substr(0, eq));
      for (char c : raw_name) {
        if (!IsBlank(c)) p.name.push_back(Upper(c));
      }
      if (eq != std::string_view::npos) p.value = Unquote(tokens[i].substr(eq + 1));
      params_.push_back(std::move(p));
    }
    ++deck_.card_counts[keyword_];
    block_ = Block::kNone;
    block_line_ = 0;
    reason_ = -1;  // named on its first reference (Reason())
    const std::string& k = keyword_;
    if (k == "*INCLUDE") {
      const Parameter* input = Param("INPUT");
      if (input == nullptr || input->value.empty()) return Error(line, "INPUT= is missing");
      return Include(file, line, input->value, scanner, depth);
    }
    if (k == "*PART") {
      scope_ = static_cast<int32_t>(deck_.scopes.size());
      deck_.scopes.push_back(Param("NAME") != nullptr ? Param("NAME")->value : "");
      part_scope_[UpperText(deck_.scopes.back())] = scope_;
    } else if (k == "*END PART" || k == "*END INSTANCE" || k == "*ASSEMBLY" ||
               k == "*END ASSEMBLY") {
      scope_ = 0;
    } else if (k == "*INSTANCE") {
      const std::string part = ParamUpper("PART");
      std::string instance = ParamUpper("NAME");
      auto it = part_scope_.find(part);
      instance_scope_[instance] = it != part_scope_.end() ? it->second : 0;
      block_ = Block::kInstance;
      instance_name_ = Param("NAME") != nullptr ? Param("NAME")->value : "";
    } else if (k == "*NODE") {
      block_ = Block::kNode;
      const std::string system = ParamUpper("SYSTEM");
      node_system_ = system_active_ ? kUnresolvedSystem : 0;
      if (system == "C") node_system_ = system_active_ ? kUnresolvedSystem : kCylindricalSystem;
      if (system == "S") node_system_ = kUnresolvedSystem;
      node_nset_ = Param("NSET") != nullptr ? UpperText(Param("NSET")->value) : "";
    } else if (k == "*SYSTEM") {
      block_ = Block::kSystem;
      system_active_ = false;
    } else if (k == "*ELEMENT") {
      block_ = Block::kElement;
      type_ = ParamUpper("TYPE");
      shell_type_ = ShellType(type_);
      element_elset_ = Param("ELSET") != nullptr ? UpperText(Param("ELSET")->value) : "";
      element_reason_ = deck_.NameIndex(Cat("*ELEMENT TYPE=", type_));
      expected_nodes_ = shell_type_.has_value()
                            ? (IsSecondOrder(*shell_type_) ? 2 : 1) * CornerCount(*shell_type_)
                            : NodesPerElement(type_);
      if (type_.empty()) return Error(line, "TYPE= is missing");
    } else if (k == "*NSET" || k == "*ELSET") {
      block_ = k == "*NSET" ? Block::kNset : Block::kElset;
      set_name_ = UpperText(Param(k == "*NSET" ? "NSET" : "ELSET") != nullptr
                                ? Param(k == "*NSET" ? "NSET" : "ELSET")->value
                                : "");
      generate_ = Param("GENERATE") != nullptr;
      set_scope_ = ScopeParam();
      // An assembly set of an instance's labels is named by its own name (SetKeys).
      if (scope_ == 0 && set_scope_ != 0)
        assembly_named_.insert({k == "*ELSET", set_scope_, set_name_});
      if (k == "*NSET" && Param("ELSET") != nullptr) {
        NodeSet(set_scope_, set_name_).elsets.push_back(UpperText(Param("ELSET")->value));
      }
    } else if (k == "*BOUNDARY" || k == "*CLOAD" || k == "*KINEMATIC COUPLING") {
      block_ = Block::kFirstField;
      if (k == "*KINEMATIC COUPLING") RefParam("REFNODE", false);
    } else if (k == "*COUPLING") {
      RefParam("REFNODE", false);
      if (const Parameter* s = Param("SURFACE"); s != nullptr) {
        SetReference r;
        r.item = Item(s->value);
        r.reason = Reason();
        r.surface = true;
        AddSetReference(std::move(r));
      }
    } else if (k == "*RIGID BODY") {
      RefParam("REFNODE", false);
      RefParam("PINNSET", false);
      RefParam("TIENSET", false);
      RefParam("ELSET", true);
    } else if (k == "*SHELL SECTION" || k == "*SHELL GENERAL SECTION") {
      if (const Parameter* e = Param("ELSET"); e != nullptr && !e->value.empty()) {
        section_sets_.push_back(PartKey(scope_, UpperText(e->value)));
      }
    } else if (k == "*MPC") {
      block_ = Block::kMpc;
    } else if (k == "*EQUATION") {
      block_ = Block::kEquation;
      equation_terms_ = 0;
    } else if (k == "*SURFACE") {
      block_ = Block::kSurface;
      surface_name_ = UpperText(Param("NAME") != nullptr ? Param("NAME")->value : "");
      surfaces_[{scope_, surface_name_}].nodes = ParamUpper("TYPE") == "NODE";
    }
    // INPUT= on a data keyword: its data lines come from that file.
    if (const Parameter* input = Param("INPUT"); input != nullptr && !input->value.empty()) {
      return Include(file, line, input->value, scanner, depth);
    }
    return absl::OkStatus();
  }

  // The keyword's index in Deck::names, added on first use.
  int16_t Reason() {
    if (reason_ < 0) reason_ = deck_.NameIndex(keyword_);
    return reason_;
  }

  static std::string UpperText(std::string_view s) {
    std::string out;
    ToUpper(Trim(s), out);
    return out;
  }

  // The scope of a set definition: INSTANCE= in the assembly, else the current part.
  int32_t ScopeParam() const {
    if (const Parameter* p = Param("INSTANCE"); p != nullptr) {
      auto it = instance_scope_.find(UpperText(p->value));
      if (it != instance_scope_.end()) return it->second;
    }
    return scope_;
  }

  // A node label or set name as written in a data line or parameter: "17", "Set-1",
  // "Part-1-1.17", "Part-1-1.Set-1".
  SetItem Item(std::string_view text) const {
    SetItem item;
    item.scope = scope_;
    std::string name = Unquote(text);
    if (scope_ == 0) {
      const size_t dot = name.find('.');
      if (dot != std::string::npos) {
        auto it = instance_scope_.find(UpperText(std::string_view(name).substr(0, dot)));
        if (it != instance_scope_.end()) {
          item.scope = it->second;
          name = name.substr(dot + 1);
        }
      }
    }
    std::optional<int64_t> id = ParseInteger(name);
    if (id.has_value()) {
      item.id = *id;
    } else {
      item.name = UpperText(name);
    }
    return item;
  }

  void RefParam(std::string_view param, bool element_set) {
    const Parameter* p = Param(param);
    if (p == nullptr || p->value.empty()) return;
    Reference(p->value, element_set);
  }

  void Reference(std::string_view text, bool element_set = false) {
    SetItem item = Item(text);
    if (item.name.empty() && !element_set) {
      if (item.id > 0) refs_.Add(item.id, item.scope, Reason());
      return;
    }
    SetReference r;
    r.item = std::move(item);
    r.reason = Reason();
    r.element_set = element_set;
    AddSetReference(std::move(r));
  }

  // The set `name` of `scope`, created on first use; one created inside a part is that part's
  // (SetKeys).
  NamedSet& NodeSet(int32_t scope, const std::string& name) {
    if (scope_ != 0) part_named_.insert({false, scope, name});
    return nsets_[{scope, name}];
  }
  NamedSet& ElementSet(int32_t scope, const std::string& name) {
    if (scope_ != 0) part_named_.insert({true, scope, name});
    return elsets_[{scope, name}];
  }

  // Keeps one of each distinct set reference (a set named by a million *BOUNDARY lines costs
  // one entry).
  void AddSetReference(SetReference r) {
    const std::string key = Cat(r.item.scope, "|", r.item.name, "|", r.reason, "|",
                                r.element_set ? "e" : "", r.surface ? "s" : "");
    if (set_ref_keys_.insert(key).second) set_refs_.push_back(std::move(r));
  }

  absl::Status Include(int32_t file, int64_t line, const std::string& include_name,
                       LineScanner& scanner, int depth) {
    if (resolver_ == nullptr || !*resolver_) {
      return Error(line, Cat("INPUT=", Quote(include_name),
                             ": included files are not available for this deck "
                             "(supply them with it)"));
    }
    if (depth + 1 > kMaxIncludeDepth) {
      return Error(line, Cat("INPUT=", Quote(include_name), ": includes nest deeper than ",
                             kMaxIncludeDepth, " levels"));
    }
    absl::StatusOr<ResolvedFile> resolved = (*resolver_)(include_name, deck_.files[file].name);
    if (!resolved.ok()) {
      return Error(line, Cat("INPUT=", Quote(include_name), ": ", resolved.status().message()));
    }
    for (int32_t f = file; f >= 0; f = deck_.files[f].parent) {
      if (deck_.files[f].name == resolved->name) {
        return Error(line, Cat("INPUT=", Quote(include_name), ": the file includes itself"));
      }
    }
    DeckFile included;
    included.name = std::move(resolved->name);
    included.content = std::move(resolved->content);
    included.include_name = include_name;
    included.parent = file;
    included.include_line = line;
    deck_.files.push_back(std::move(included));
    RETURN_IF_ERROR(ParseFile(static_cast<int32_t>(deck_.files.size() - 1), depth + 1));
    file_ = file;
    scanner.Rebind(deck_.files[file].content);
    return absl::OkStatus();
  }

  absl::Status DataLine(const LineView& line) {
    const int index = block_line_++;
    switch (block_) {
      case Block::kNone:
        return absl::OkStatus();
      case Block::kNode:
        return NodeLine(line);
      case Block::kElement:
        return ElementLine(line);
      case Block::kSystem:
        system_active_ = !Trim(line.text).empty();
        return absl::OkStatus();
      case Block::kInstance:
        if (index < 2 && !Trim(line.text).empty() &&
            instance_warned_.insert(instance_name_).second) {
          deck_.Warn(Cat(Where(line.number), ": instance ", instance_name_,
                         " is placed by a transform; its part's nodes are read and "
                         "written in part coordinates"));
        }
        return absl::OkStatus();
      case Block::kNset:
      case Block::kElset: {
        SplitCommas(line.text, tokens_);
        NamedSet& set = block_ == Block::kNset ? NodeSet(set_scope_, set_name_)
                                               : ElementSet(set_scope_, set_name_);
        if (generate_) {
          std::optional<int64_t> a = ParseInteger(At(0)), b = ParseInteger(At(1));
          std::optional<int64_t> step = At(2).empty() ? 1 : ParseInteger(At(2));
          if (!a.has_value() || !b.has_value() || !step.has_value() || *step < 1) {
            return Error(line.number, "GENERATE expects first, last[, increment]");
          }
          if (*step == 1) {
            set.ranges.emplace_back(*a, *b);
          } else {
            // Stepped ranges are expanded; their total is bounded by the bytes read, so memory
            // stays a small multiple of the input.
            const int64_t count = *b >= *a ? (*b - *a) / *step + 1 : 0;
            generated_ += count;
            if (generated_ > bytes_read_ + (int64_t{1} << 20)) {
              return Error(line.number, Cat("GENERATE ", *a, ", ", *b, ", ", *step,
                                            ": stepped ranges expand to more labels than the "
                                            "deck has bytes"));
            }
            for (int64_t id = *a; id <= *b; id += *step) set.Add(id);
          }
          return absl::OkStatus();
        }
        for (std::string_view t : tokens_) {
          if (t.empty()) continue;
          std::optional<int64_t> id = ParseInteger(t);
          if (id.has_value()) {
            set.Add(*id);
          } else {
            set.sets.push_back(Item(t));
          }
        }
        return absl::OkStatus();
      }
      case Block::kFirstField:
        SplitCommas(line.text, tokens_);
        if (!At(0).empty()) Reference(At(0));
        return absl::OkStatus();
      case Block::kMpc:
        SplitCommas(line.text, tokens_);
        for (size_t i = 1; i < tokens_.size(); ++i) {
          if (!tokens_[i].empty() && tokens_[i] != "0") Reference(tokens_[i]);
        }
        return absl::OkStatus();
      case Block::kEquation: {
        SplitCommas(line.text, tokens_);
        size_t i = 0;
        if (equation_terms_ == 0) {
          std::optional<int64_t> n = ParseInteger(At(0));
          if (!n.has_value() || *n < 1) {
            return Error(line.number,
                         Cat("number of terms ", Quote(At(0)), " is not an integer >= 1"));
          }
          equation_terms_ = *n;
          return absl::OkStatus();
        }
        for (; i + 2 < tokens_.size() + 2 && i < tokens_.size() && equation_terms_ > 0; i += 3) {
          if (!tokens_[i].empty()) Reference(tokens_[i]);
          --equation_terms_;
        }
        return absl::OkStatus();
      }
      case Block::kSurface: {
        SplitCommas(line.text, tokens_);
        if (!At(0).empty()) surfaces_[{scope_, surface_name_}].items.push_back(Item(At(0)));
        return absl::OkStatus();
      }
    }
    return absl::OkStatus();
  }

  std::string_view At(size_t i) const {
    return i < tokens_.size() ? tokens_[i] : std::string_view();
  }

  absl::Status NodeLine(const LineView& line) {
    SplitCommas(line.text, tokens_);
    DeckNode node;
    node.file = file_;
    node.line = line.number;
    node.card_end = line.end;
    node.scope = scope_;
    node.style = RealStyle::kFortran;
    std::optional<int64_t> id = ParseInteger(At(0));
    if (!id.has_value() || *id < 1) {
      return Error(line.number, Cat("node label ", Quote(At(0)), " is not an integer >= 1"));
    }
    node.id = *id;
    for (int k = 0; k < 3; ++k) {
      std::string_view text = At(1 + k);
      if (!text.empty()) {
        std::optional<double> v = ParseReal(text, false);
        if (!v.has_value()) {
          return Error(line.number, absl::StrFormat("node %d: coordinate %d %s is not a finite "
                                                    "real number",
                                                    node.id, k + 1, Quote(text)));
        }
        node.written[k] = *v;
      }
      node.fields[k].line_begin = line.begin;
      node.fields[k].free = true;
      node.fields[k].column = 1 + k;
    }
    node.system_id = node_system_;
    if (node_system_ == kCylindricalSystem) {
      CoordinateSystem cylindrical;
      cylindrical.type = SystemType::kCylindrical;
      deck_.systems[kCylindricalSystem] = cylindrical;
      node.xyz = cylindrical.ToBasic(node.written);
    } else if (node_system_ == kUnresolvedSystem) {
      node.resolved = false;
      node.xyz = node.written;
      ++unresolved_nodes_;
    } else {
      node.xyz = node.written;
    }
    const int32_t index = static_cast<int32_t>(deck_.nodes.size());
    auto [it, inserted] = deck_.node_index.try_emplace({scope_, node.id}, index);
    if (!inserted) {
      const DeckNode& first = deck_.nodes[it->second];
      return Error(line.number, absl::StrFormat("duplicate node label %s (first defined at %s)",
                                                deck_.NodeLabel(it->second),
                                                deck_.Where(first.file, first.line)));
    }
    deck_.nodes.push_back(node);
    if (!node_nset_.empty()) NodeSet(scope_, node_nset_).Add(node.id);
    return absl::OkStatus();
  }

  absl::Status ElementLine(const LineView& line) {
    SplitCommas(line.text, tokens_);
    const bool ends_with_comma = !Trim(line.text).empty() && Trim(line.text).back() == ',';
    if (!element_open_) {
      element_open_ = true;
      element_line_ = line.number;
      element_values_.clear();
    }
    for (size_t i = 0; i < tokens_.size(); ++i) {
      if (tokens_[i].empty() && i + 1 == tokens_.size() && ends_with_comma) break;
      std::optional<int64_t> v = ParseInteger(tokens_[i]);
      if (!v.has_value() && !shell_type_.has_value() && !element_values_.empty()) {
        // A connector, spring, ... of the assembly names its nodes as instance.label.
        const SetItem item = Item(tokens_[i]);
        if (item.name.empty()) {
          if (item.id > 0) refs_.Add(item.id, item.scope, element_reason_);
          element_values_.push_back(-1);  // counted, already referenced
          continue;
        }
      }
      if (!v.has_value()) {
        return Error(line.number, Cat("TYPE=", type_, ": ", Quote(tokens_[i]),
                                      " is not an element or node label"));
      }
      element_values_.push_back(*v);
    }
    const bool complete =
        expected_nodes_ > 0 && static_cast<int>(element_values_.size()) >= expected_nodes_ + 1;
    if (complete || !ends_with_comma) return FinishElement();
    return absl::OkStatus();
  }

  absl::Status FinishElement() {
    if (!element_open_) return absl::OkStatus();
    element_open_ = false;
    const std::vector<int64_t>& v = element_values_;
    if (v.empty() || v[0] < 1) {
      return Error(element_line_, "element label is missing or not >= 1");
    }
    if (!element_elset_.empty()) ElementSet(scope_, element_elset_).Add(v[0]);
    if (!shell_type_.has_value()) {
      for (size_t i = 1; i < v.size(); ++i) {
        if (v[i] > 0) refs_.Add(v[i], scope_, element_reason_);
      }
      return absl::OkStatus();
    }
    const int corners = CornerCount(*shell_type_);
    const int total = IsSecondOrder(*shell_type_) ? 2 * corners : corners;
    if (static_cast<int>(v.size()) != total + 1) {
      return Error(element_line_, absl::StrFormat("TYPE=%s element %d has %d nodes, %d expected",
                                                  type_, v[0], v.size() - 1, total));
    }
    DeckShell shell;
    shell.id = v[0];
    shell.kind = *shell_type_;
    shell.file = file_;
    shell.line = element_line_;
    shell.name = deck_.NameIndex(Cat("*ELEMENT TYPE=", type_));
    shell.part = ElsetIndex(element_elset_);
    PendingShell pending;
    for (int k = 0; k < total; ++k) {
      if (v[1 + k] < 1) {
        return Error(element_line_, absl::StrFormat("TYPE=%s element %d: node %d is %d", type_,
                                                    v[0], k + 1, v[1 + k]));
      }
      pending.nodes[k] = v[1 + k];
      for (int j = 0; j < k; ++j) {
        if (pending.nodes[j] == pending.nodes[k]) {
          return Error(element_line_, absl::StrFormat("TYPE=%s element %d repeats node %d", type_,
                                                      v[0], v[1 + k]));
        }
      }
    }
    auto [it, inserted] = shell_index_.try_emplace({scope_, shell.id}, deck_.shells.size());
    if (!inserted) {
      return Error(element_line_, absl::StrFormat("duplicate element label %d", shell.id));
    }
    shell_scope_.push_back(scope_);
    deck_.shells.push_back(shell);
    pending_.push_back(pending);
    return absl::OkStatus();
  }

  // 1-based index of the ELSET name of shells (their "part"), 0 without one.
  int32_t ElsetIndex(const std::string& name) {
    if (name.empty()) return 0;
    auto [it, inserted] =
        elset_index_.try_emplace(name, static_cast<int32_t>(elset_index_.size() + 1));
    return it->second;
  }

  // Node indices of a node set (nested sets and ELSET= expanded), into `out`.
  void ExpandNodeSet(int32_t scope, const std::string& name, std::vector<int32_t>& out,
                     absl::flat_hash_set<std::pair<int32_t, std::string>>& visiting,
                     int16_t reason) {
    if (!visiting.insert({scope, name}).second) return;
    auto it = nsets_.find({scope, name});
    if (it == nsets_.end()) {
      if (!named_mode_) {
        missing_sets_.insert(
            Cat(deck_.scopes[scope].empty() ? "" : deck_.scopes[scope] + ".", name));
      }
      return;
    }
    const NamedSet& set = it->second;
    if (named_mode_) named_work_ += 1 + static_cast<int64_t>(set.ids.size() + set.sets.size());
    for (int64_t id : set.ids) {
      const int32_t n = deck_.NodeIndex(id, scope);
      if (n >= 0) out.push_back(n);
    }
    for (const auto& [lo, hi] : set.ranges) {
      if (named_mode_) {
        named_ranges_.emplace_back(scope, lo, hi);
      } else {
        refs_.AddRange(lo, hi, scope, reason);
      }
    }
    for (const SetItem& item : set.sets) {
      if (item.name.empty()) {
        const int32_t n = deck_.NodeIndex(item.id, item.scope);
        if (n >= 0) out.push_back(n);
      } else {
        ExpandNodeSet(item.scope, item.name, out, visiting, reason);
      }
    }
    for (const std::string& elset : set.elsets)
      ExpandElementSet(scope, elset, out, visiting, reason);
  }

  // Nodes of the shells of an element set (other elements' nodes are connection nodes anyway).
  void ExpandElementSet(int32_t scope, const std::string& name, std::vector<int32_t>& out,
                        absl::flat_hash_set<std::pair<int32_t, std::string>>& visiting,
                        int16_t reason) {
    if (!visiting.insert({scope, "\x01" + name}).second) return;
    auto it = elsets_.find({scope, name});
    if (it == elsets_.end()) {
      if (!named_mode_) missing_sets_.insert(name);
      return;
    }
    // The shell's nodes, or with elements_out_ the shell itself (Deck::element_sets).
    const bool shells = elements_out_;
    elements_out_ = false;  // nested *NSET, ELSET= expansions want nodes
    auto add_element = [&](int64_t id) {
      auto s = shell_index_.find({scope, id});
      if (s == shell_index_.end()) return;
      if (shells) {
        out.push_back(static_cast<int32_t>(s->second));
        return;
      }
      for (int32_t n : deck_.shells[s->second].nodes) {
        if (n >= 0) out.push_back(n);
      }
    };
    const NamedSet& set = it->second;
    if (named_mode_) named_work_ += 1 + static_cast<int64_t>(set.ids.size() + set.sets.size());
    for (int64_t id : set.ids) add_element(id);
    // Overlapping ranges merged: each shell is visited at most once.
    std::vector<std::pair<int64_t, int64_t>> ranges = set.ranges;
    std::sort(ranges.begin(), ranges.end());
    std::vector<std::pair<int64_t, int64_t>> merged;
    for (const auto& r : ranges) {
      if (!merged.empty() && r.first <= merged.back().second + 1) {
        merged.back().second = std::max(merged.back().second, r.second);
      } else {
        merged.push_back(r);
      }
    }
    for (const auto& [lo, hi] : merged) {
      if (named_mode_) {
        named_work_ += std::min<int64_t>(hi - lo, static_cast<int64_t>(deck_.shells.size()));
      }
      if (hi - lo <= static_cast<int64_t>(deck_.shells.size())) {
        for (int64_t id = lo; id <= hi; ++id) add_element(id);
      } else {
        for (const auto& [key, index] : shell_index_) {
          if (key.first == scope && key.second >= lo && key.second <= hi) add_element(key.second);
        }
      }
    }
    for (const SetItem& item : set.sets) {
      if (item.name.empty()) {
        add_element(item.id);
      } else {
        elements_out_ = shells;
        ExpandElementSet(item.scope, item.name, out, visiting, reason);
      }
    }
    elements_out_ = false;
    (void)reason;
  }

  // The keys of a set in Deck::node_sets / element_sets (upper case): "NAME" at the top level
  // and for an assembly set (defined with INSTANCE=); "PART.NAME" and "INSTANCE.NAME" for every
  // instance of the part, for a set defined inside a part (both when a name is used both ways:
  // the two definitions are one set to the deck's own references).
  std::vector<std::string> SetKeys(bool element, int32_t scope, const std::string& name) const {
    if (scope == 0) return {name};
    std::vector<std::string> keys;
    if (assembly_named_.contains({element, scope, name})) keys.push_back(name);
    if (part_named_.contains({element, scope, name})) {
      keys.push_back(PartKey(scope, name));
      for (const auto& [instance, instance_scope] : instance_scope_) {
        if (instance_scope == scope) keys.push_back(Cat(instance, ".", name));
      }
    }
    // instance_scope_ is a hash map: sorted so that what the caps keep is deterministic.
    std::sort(keys.begin(), keys.end());
    return keys;
  }
  std::string PartKey(int32_t scope, const std::string& name) const {
    return scope == 0 ? name : Cat(UpperText(deck_.scopes[scope]), ".", name);
  }

  // Every *NSET and *ELSET (nested sets, GENERATE ranges, *NSET ELSET= expanded) into
  // Deck::node_sets / element_sets, through the expansions the connection nodes use.
  void StoreNamedSets() {
    if (nsets_.empty() && elsets_.empty()) return;
    named_mode_ = true;
    SetStore store(deck_);
    const int64_t work_cap =
        SetStore::kMinMembers +
        SetStore::kMembersPerItem * static_cast<int64_t>(deck_.nodes.size() + deck_.shells.size());
    absl::flat_hash_map<int32_t, LabelTable> tables;  // node labels per scope, built on demand
    absl::flat_hash_set<std::pair<int32_t, std::string>> visiting;
    std::vector<int32_t> members;
    // In name order, so that what the caps keep does not depend on hashing.
    std::vector<std::pair<int32_t, std::string>> names;
    for (bool element : {false, true}) {
      names.clear();
      for (const auto& [key, set] : element ? elsets_ : nsets_) names.push_back(key);
      std::sort(names.begin(), names.end());
      for (const auto& [scope, name] : names) {
        if (named_work_ > work_cap) {
          deck_.Warn(Cat(deck_.files[0].name, ": expanding the named sets takes more than ",
                         SetStore::kMembersPerItem, " steps per node and shell; ",
                         element ? "*ELSET " : "*NSET ", name, " and later ones are not kept"));
          named_mode_ = false;
          return;
        }
        members.clear();
        named_ranges_.clear();
        visiting.clear();
        if (element) {
          elements_out_ = true;
          ExpandElementSet(scope, name, members, visiting, 0);
        } else {
          ExpandNodeSet(scope, name, members, visiting, 0);
        }
        for (const auto& [range_scope, lo, hi] : named_ranges_) {
          auto [table, fresh] = tables.try_emplace(range_scope);
          if (fresh) table->second = NodeLabelTable(deck_, range_scope);
          SetLabels labels;
          labels.AddRange(lo, hi);
          ResolveLabels(labels, table->second, members);
        }
        named_work_ += static_cast<int64_t>(members.size());
        for (const std::string& key : SetKeys(element, scope, name)) {
          store.Store(element, key, members);
        }
      }
    }
    named_mode_ = false;
    std::sort(section_sets_.begin(), section_sets_.end());
    section_sets_.erase(std::unique(section_sets_.begin(), section_sets_.end()),
                        section_sets_.end());
    deck_.section_sets = section_sets_;
  }

  absl::StatusOr<Deck> Finish() {
    if (deck_.shells.empty()) {
      return absl::InvalidArgumentError(absl::StrFormat(
          "%s: no shell element (*ELEMENT, TYPE=S3, S3R, S4, S4R, S8R, STRI65, ...) in the deck "
          "(%d nodes)",
          deck_.files[0].name, deck_.nodes.size()));
    }
    for (size_t s = 0; s < deck_.shells.size(); ++s) {
      DeckShell& shell = deck_.shells[s];
      for (int k = 0; k < 8; ++k) {
        const int64_t id = pending_[s].nodes[k];
        if (id == 0) continue;
        const int32_t node = deck_.NodeIndex(id, shell_scope_[s]);
        if (node < 0) {
          return absl::InvalidArgumentError(absl::StrFormat(
              "%s: %s: element %d references undefined node %d",
              deck_.Where(shell.file, shell.line), deck_.names[shell.name], shell.id, id));
        }
        shell.nodes[k] = node;
      }
    }
    pending_.clear();
    if (unresolved_nodes_ > 0) {
      deck_.Warn(
          absl::StrFormat("%s: %d node(s) are written in a *SYSTEM or SYSTEM=S "
                          "coordinate system, which is not converted; they stay fixed",
                          deck_.files[0].name, unresolved_nodes_));
    }
    std::vector<int32_t> nodes;
    // References grouped by reason; within a reason every set and surface is expanded once (its
    // nodes are that reason's already), so the work is bounded by the sets' sizes, not by how
    // often they are referenced.
    std::stable_sort(
        set_refs_.begin(), set_refs_.end(),
        [](const SetReference& a, const SetReference& b) { return a.reason < b.reason; });
    absl::flat_hash_set<std::pair<int32_t, std::string>> visiting;
    int16_t visiting_reason = -1;
    for (const SetReference& r : set_refs_) {
      nodes.clear();
      if (r.reason != visiting_reason) {
        visiting.clear();
        visiting_reason = r.reason;
      }
      if (r.surface) {
        if (!visiting.insert({r.item.scope, "\x02" + r.item.name}).second) continue;
        auto it = surfaces_.find({r.item.scope, r.item.name});
        if (it == surfaces_.end()) {
          missing_sets_.insert("surface " + r.item.name);
          continue;
        }
        for (const SetItem& item : it->second.items) {
          if (item.name.empty()) {
            if (it->second.nodes) {
              const int32_t n = deck_.NodeIndex(item.id, item.scope);
              if (n >= 0) nodes.push_back(n);
            } else {
              auto s = shell_index_.find({item.scope, item.id});
              if (s != shell_index_.end()) {
                for (int32_t n : deck_.shells[s->second].nodes) {
                  if (n >= 0) nodes.push_back(n);
                }
              }
            }
          } else if (it->second.nodes) {
            ExpandNodeSet(item.scope, item.name, nodes, visiting, r.reason);
          } else {
            ExpandElementSet(item.scope, item.name, nodes, visiting, r.reason);
          }
        }
      } else if (r.element_set) {
        if (!r.item.name.empty()) {
          ExpandElementSet(r.item.scope, r.item.name, nodes, visiting, r.reason);
        }
      } else {
        ExpandNodeSet(r.item.scope, r.item.name, nodes, visiting, r.reason);
      }
      std::sort(nodes.begin(), nodes.end());
      nodes.erase(std::unique(nodes.begin(), nodes.end()), nodes.end());
      for (int32_t n : nodes) refs_.AddNode(n, r.reason);
    }
    if (!missing_sets_.empty()) {
      std::vector<std::string> names(missing_sets_.begin(), missing_sets_.end());
      std::sort(names.begin(), names.end());
      if (names.size() > 5) names.resize(5);
      deck_.Warn(Cat(deck_.files[0].name, ": ", missing_sets_.size(),
                     " referenced set(s) are not defined, e.g. ", absl::StrJoin(names, ", ")));
    }
    refs_.Resolve(deck_);
    StoreNamedSets();
    return std::move(deck_);
  }

  const FileResolver* resolver_;
  Deck deck_;
  PendingReferences refs_;
  int32_t file_ = 0;
  int32_t scope_ = 0;
  std::string keyword_;
  std::vector<Parameter> params_;
  Block block_ = Block::kNone;
  int block_line_ = 0;
  int16_t reason_ = 0;
  std::vector<std::string_view> tokens_;

  int32_t node_system_ = 0;
  bool system_active_ = false;
  std::string node_nset_;
  int64_t unresolved_nodes_ = 0;

  std::string type_;
  std::optional<ShellKind> shell_type_;
  std::string element_elset_;
  int16_t element_reason_ = 0;
  int expected_nodes_ = 0;
  bool element_open_ = false;
  int64_t element_line_ = 0;
  std::vector<int64_t> element_values_;

  std::string set_name_;
  int32_t set_scope_ = 0;
  bool generate_ = false;
  int64_t equation_terms_ = 0;
  int64_t generated_ = 0;   // labels expanded from stepped GENERATE ranges
  int64_t bytes_read_ = 0;  // bytes of the files read so far
  std::string surface_name_;
  std::string instance_name_;
  absl::flat_hash_set<std::string> instance_warned_;

  absl::flat_hash_map<std::string, int32_t> part_scope_, instance_scope_;
  // (element set, scope, name) of the sets defined in the assembly with INSTANCE= / in a part.
  absl::flat_hash_set<std::tuple<bool, int32_t, std::string>> assembly_named_, part_named_;
  absl::flat_hash_map<std::pair<int32_t, std::string>, NamedSet> nsets_, elsets_;
  absl::flat_hash_map<std::pair<int32_t, std::string>, Surface> surfaces_;
  absl::flat_hash_map<std::string, int32_t> elset_index_;
  std::vector<SetReference> set_refs_;
  absl::flat_hash_set<std::string> set_ref_keys_;
  absl::flat_hash_set<std::string> missing_sets_;
  // StoreNamedSets: the expansions fill Deck::node_sets / element_sets (no connection
  // references, no missing-set warnings); node ranges are collected, not referenced.
  bool named_mode_ = false;
  bool elements_out_ = false;  // ExpandElementSet: shell indices instead of their nodes
  int64_t named_work_ = 0;
  std::vector<std::tuple<int32_t, int64_t, int64_t>> named_ranges_;  // scope, lo, hi
  std::vector<std::string> section_sets_;                            // *SHELL SECTION ELSET= keys

  std::vector<PendingShell> pending_;
  std::vector<int32_t> shell_scope_;
  absl::flat_hash_map<std::pair<int32_t, int64_t>, size_t> shell_index_;
};

}  // namespace

absl::StatusOr<Deck> ReadAbaqusDeck(std::string content, std::string name,
                                    const FileResolver* resolver) {
  AbaqusParser parser(resolver);
  return parser.Parse(std::move(content), std::move(name));
}

}  // namespace shellsmooth::deck
