#include "core/deck/deck_writer.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <utility>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "core/common/atomic_file.h"
#include "core/common/status_macros.h"
#include "core/deck/deck_text.h"

namespace shellsmooth::deck {
namespace {

struct Edit {
  int64_t line_begin = 0;  // -1: a new line after `append_at`
  int64_t append_at = 0;
  CoordinateField field;
  std::string value;
};

bool EditBefore(const Edit& a, const Edit& b) {
  const int64_t ka = a.line_begin >= 0 ? a.line_begin : a.append_at;
  const int64_t kb = b.line_begin >= 0 ? b.line_begin : b.append_at;
  if (ka != kb) return ka < kb;
  return a.field.column < b.field.column;
}

std::string Justify(const std::string& value, int width, bool right) {
  if (static_cast<int>(value.size()) >= width) return value;
  const std::string pad(width - value.size(), ' ');
  return right ? pad + value : value + pad;
}

// `line` (no line end) with the edits (all on this line) applied.
std::string RewriteLine(std::string_view line, const std::vector<const Edit*>& edits,
                        DeckFormat format) {
  std::string text;
  const bool fixed =
      std::any_of(edits.begin(), edits.end(), [](const Edit* e) { return !e->field.free; });
  if (fixed) {
    if (line.find('\t') != std::string_view::npos) {
      ExpandTabs(line, std::string::npos, text);
    } else {
      text.assign(line);
    }
    for (const Edit* e : edits) {
      const size_t end = static_cast<size_t>(e->field.column + e->field.width);
      if (text.size() < end) text.resize(end, ' ');
      text.replace(e->field.column, e->field.width,
                   Justify(e->value, e->field.width, e->field.right_justified));
    }
    return text;
  }
  // Free format: comma-separated tokens of the data part (a Nastran `$` comment is kept after).
  std::string_view data = line;
  std::string_view comment;
  if (format == DeckFormat::kNastran) {
    const size_t dollar = line.find('$');
    if (dollar != std::string_view::npos) {
      data = line.substr(0, dollar);
      comment = line.substr(dollar);
    }
  }
  std::vector<std::pair<size_t, size_t>> tokens;  // [begin, end) in data
  size_t start = 0;
  while (true) {
    const size_t comma = data.find(',', start);
    tokens.emplace_back(start, comma == std::string_view::npos ? data.size() : comma);
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  std::vector<std::string> pieces;
  pieces.reserve(tokens.size());
  for (const auto& [b, e] : tokens) pieces.emplace_back(data.substr(b, e - b));
  for (const Edit* edit : edits) {
    const size_t index = static_cast<size_t>(edit->field.column);
    while (pieces.size() <= index) pieces.emplace_back();
    std::string& piece = pieces[index];
    size_t b = 0, e = piece.size();
    while (b < e && IsBlank(piece[b])) ++b;
    while (e > b && IsBlank(piece[e - 1])) --e;
    if (b == e) {
      // A blank token: keep its blanks after the value (trailing blanks before a newline).
      piece = edit->value + piece.substr(std::min(b, piece.size()));
    } else {
      piece = piece.substr(0, b) + edit->value + piece.substr(e);
    }
  }
  for (size_t i = 0; i < pieces.size(); ++i) {
    if (i > 0) text.push_back(',');
    text += pieces[i];
  }
  text += comment;
  return text;
}

absl::StatusOr<std::vector<Edit>> CollectEdits(const Deck& deck, int32_t file) {
  std::vector<Edit> edits;
  for (int32_t i = 0; i < static_cast<int32_t>(deck.nodes.size()); ++i) {
    const DeckNode& node = deck.nodes[i];
    if (node.file != file || !node.moved) continue;
    if (!node.new_xyz.allFinite()) {
      return absl::InvalidArgumentError(Cat(deck.Where(node.file, node.line), ": node ",
                                            deck.NodeLabel(i),
                                            " was moved to a non-finite position"));
    }
    Vec3 values = node.new_xyz;
    if (node.system_id != 0) {
      auto it = deck.systems.find(node.system_id);
      if (!node.resolved || it == deck.systems.end()) {
        return absl::InvalidArgumentError(
            Cat(deck.Where(node.file, node.line), ": node ", deck.NodeLabel(i),
                " was moved but its coordinate system ", node.system_id,
                " is unresolved: it cannot be written back"));
      }
      values = it->second.FromBasic(node.new_xyz, node.written);
    }
    for (int k = 0; k < 3; ++k) {
      if (values[k] == node.written[k] &&
          std::signbit(values[k]) == std::signbit(node.written[k])) {
        continue;
      }
      Edit edit;
      edit.field = node.fields[k];
      edit.line_begin = edit.field.line_begin;
      edit.append_at = node.card_end;
      edit.value = FormatReal(values[k], edit.field.free ? 0 : edit.field.width, node.style);
      edits.push_back(std::move(edit));
    }
  }
  std::sort(edits.begin(), edits.end(), EditBefore);
  return edits;
}

}  // namespace

absl::StatusOr<std::string> RenderDeckFile(const Deck& deck, int32_t file) {
  if (file < 0 || file >= static_cast<int32_t>(deck.files.size())) {
    return absl::InvalidArgumentError(Cat("deck has no file ", file));
  }
  ASSIGN_OR_RETURN(std::vector<Edit> edits, CollectEdits(deck, file));
  const std::string& content = deck.files[file].content;
  if (edits.empty()) return content;
  std::string out;
  out.reserve(content.size() + edits.size() * 8);
  size_t pos = 0;
  size_t i = 0;
  while (i < edits.size()) {
    if (edits[i].line_begin < 0) {
      // New continuation lines after a card (large-field GRID without its second line).
      const size_t at = static_cast<size_t>(edits[i].append_at);
      out.append(content, pos, at - pos);
      pos = at;
      const std::string_view eol =
          at >= 2 && content[at - 1] == '\n' && content[at - 2] == '\r' ? "\r\n" : "\n";
      if (at == 0 || content[at - 1] != '\n') out.append(eol);
      std::vector<const Edit*> group;
      while (i < edits.size() && edits[i].line_begin < 0 &&
             edits[i].append_at == static_cast<int64_t>(at)) {
        group.push_back(&edits[i++]);
      }
      const bool free = group.front()->field.free;
      out += RewriteLine(free ? "*" : "*       ", group, deck.format);
      out.append(eol);
      continue;
    }
    const size_t begin = static_cast<size_t>(edits[i].line_begin);
    size_t end = content.find('\n', begin);
    if (end == std::string::npos) end = content.size();
    size_t text_end = end;
    if (text_end > begin && content[text_end - 1] == '\r') --text_end;
    out.append(content, pos, begin - pos);
    std::vector<const Edit*> group;
    while (i < edits.size() && edits[i].line_begin == static_cast<int64_t>(begin)) {
      group.push_back(&edits[i++]);
    }
    out +=
        RewriteLine(std::string_view(content).substr(begin, text_end - begin), group, deck.format);
    pos = text_end;
  }
  out.append(content, pos, std::string::npos);
  return out;
}

absl::Status WriteDeckFile(const Deck& deck, int32_t file, std::ostream& out) {
  ASSIGN_OR_RETURN(std::string text, RenderDeckFile(deck, file));
  out.write(text.data(), static_cast<std::streamsize>(text.size()));
  if (!out) return absl::DataLossError("writing the deck failed");
  return absl::OkStatus();
}

absl::StatusOr<std::vector<std::filesystem::path>> DeckOutputPaths(
    const Deck& deck, const std::filesystem::path& main_path) {
  std::vector<std::filesystem::path> paths(deck.files.size());
  std::vector<bool> moved(deck.files.size(), false);
  for (const DeckNode& node : deck.nodes) {
    if (node.moved) moved[node.file] = true;
  }
  paths[0] = main_path;
  std::error_code ec;
  for (size_t f = 1; f < deck.files.size(); ++f) {
    const DeckFile& file = deck.files[f];
    const std::filesystem::path& parent = paths[file.parent];
    std::filesystem::path include(file.include_name);
    std::filesystem::path out;
    if (!include.is_absolute() && !parent.empty()) {
      out = (parent.parent_path() / include).lexically_normal();
    }
    const bool same =
        !out.empty() && std::filesystem::equivalent(out, std::filesystem::path(file.name), ec);
    if (out.empty() || same) {
      if (moved[f]) {
        return absl::InvalidArgumentError(
            Cat(deck.Where(file.parent, file.include_line), ": included file ", file.name,
                " holds moved nodes but ",
                out.empty() ? "is named by an absolute path (or its includer is not written)"
                            : "would be written over itself",
                "; write the deck to another folder or merge the include"));
      }
      continue;  // the include still names the unchanged original
    }
    paths[f] = out;
  }
  return paths;
}

absl::Status WriteDeck(const Deck& deck, const std::filesystem::path& main_path) {
  ASSIGN_OR_RETURN(std::vector<std::filesystem::path> paths, DeckOutputPaths(deck, main_path));
  std::vector<std::string> texts(deck.files.size());
  for (size_t f = 0; f < deck.files.size(); ++f) {
    if (paths[f].empty()) continue;
    ASSIGN_OR_RETURN(texts[f], RenderDeckFile(deck, static_cast<int32_t>(f)));
  }
  for (size_t f = 0; f < deck.files.size(); ++f) {
    if (paths[f].empty()) continue;
    std::error_code ec;
    if (paths[f].has_parent_path()) std::filesystem::create_directories(paths[f].parent_path(), ec);
    RETURN_IF_ERROR(WriteFileAtomically(paths[f], [&](std::ostream& out) {
      out.write(texts[f].data(), static_cast<std::streamsize>(texts[f].size()));
      return out ? absl::OkStatus() : absl::DataLossError("write failed");
    }));
  }
  return absl::OkStatus();
}

}  // namespace shellsmooth::deck
