// Line and field scanning shared by the deck parsers (no allocation per line).
#pragma once

#include <algorithm>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/string_view.h"

namespace shellsmooth::deck {

// absl::StrCat that also takes std::string_view (this Abseil's string_view is its own type).
inline absl::string_view CatArg(std::string_view s) {
  return absl::string_view(s.data(), s.size());
}
template <typename T>
const T& CatArg(const T& v) {
  return v;
}
template <typename... Args>
std::string Cat(const Args&... args) {
  return absl::StrCat(CatArg(args)...);
}

inline bool StartsWith(std::string_view s, std::string_view prefix) {
  return s.starts_with(prefix);
}
inline bool EndsWith(std::string_view s, std::string_view suffix) { return s.ends_with(suffix); }
inline bool Contains(std::string_view s, std::string_view part) {
  return s.find(part) != std::string_view::npos;
}

struct LineView {
  std::string_view text;  // without the line end ("\n" or "\r\n")
  int64_t begin = 0;      // byte offset of the line in its file
  int64_t number = 0;     // 1-based
  int64_t end = 0;        // byte offset just past the line end (the next line's begin)
};

// Walks the lines of a file. The content may be re-bound (same bytes, new address) when the
// owning string moved, keeping the position.
class LineScanner {
 public:
  explicit LineScanner(std::string_view content) : content_(content) {}
  void Rebind(std::string_view content) { content_ = content; }
  bool Next(LineView& line) {
    if (offset_ >= content_.size()) return false;
    size_t end = content_.find('\n', offset_);
    if (end == std::string_view::npos) end = content_.size();
    line.text = content_.substr(offset_, end - offset_);
    if (!line.text.empty() && line.text.back() == '\r') line.text.remove_suffix(1);
    line.begin = static_cast<int64_t>(offset_);
    line.number = ++number_;
    offset_ = end + 1;
    line.end = static_cast<int64_t>(std::min(offset_, content_.size()));
    return true;
  }
  // Offset just past the last line returned.
  int64_t offset() const { return static_cast<int64_t>(std::min(offset_, content_.size())); }

 private:
  std::string_view content_;
  size_t offset_ = 0;
  int64_t number_ = 0;
};

inline bool IsBlank(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v'; }

inline std::string_view Trim(std::string_view s) {
  while (!s.empty() && IsBlank(s.front())) s.remove_prefix(1);
  while (!s.empty() && IsBlank(s.back())) s.remove_suffix(1);
  return s;
}

inline char Upper(char c) { return c >= 'a' && c <= 'z' ? static_cast<char>(c - 'a' + 'A') : c; }

inline bool EqualsIgnoreCase(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i) {
    if (Upper(a[i]) != Upper(b[i])) return false;
  }
  return true;
}

inline bool StartsWithIgnoreCase(std::string_view s, std::string_view prefix) {
  return s.size() >= prefix.size() && EqualsIgnoreCase(s.substr(0, prefix.size()), prefix);
}

inline void ToUpper(std::string_view s, std::string& out) {
  out.assign(s);
  for (char& c : out) c = Upper(c);
}

// `line` with tabs expanded to 8-column stops, at most `max_columns` columns, into `out`.
inline void ExpandTabs(std::string_view line, size_t max_columns, std::string& out) {
  out.clear();
  for (char c : line) {
    if (out.size() >= max_columns) break;
    if (c == '\t') {
      do {
        out.push_back(' ');
      } while (out.size() % 8 != 0 && out.size() < max_columns);
    } else {
      out.push_back(c);
    }
  }
}

// Columns [begin, begin + width) of `line` (shorter when the line is), untrimmed.
inline std::string_view Columns(std::string_view line, size_t begin, size_t width) {
  if (begin >= line.size()) return {};
  return line.substr(begin, width);
}

// Comma-separated tokens of `line`, trimmed, into `tokens` (cleared first).
inline void SplitCommas(std::string_view line, std::vector<std::string_view>& tokens) {
  tokens.clear();
  size_t start = 0;
  while (true) {
    const size_t comma = line.find(',', start);
    if (comma == std::string_view::npos) {
      tokens.push_back(Trim(line.substr(start)));
      return;
    }
    tokens.push_back(Trim(line.substr(start, comma - start)));
    start = comma + 1;
  }
}

// Printable excerpt of a field for messages: 'text' (at most 32 characters).
std::string Quote(std::string_view text);

}  // namespace shellsmooth::deck
