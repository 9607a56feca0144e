// Checks on the HTML pages of client/html_report.h, shared by the tests: markup balance and
// escaping, and every number's data-key / data-value against the report's JSON.
#pragma once

#include <cctype>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>
#include <string>
#include <vector>

#include "google/protobuf/struct.pb.h"
#include "google/protobuf/util/json_util.h"

namespace shellsmooth::testing {

inline std::string LineOf(const std::string& html, size_t at) {
  size_t line = 1;
  for (size_t i = 0; i < at && i < html.size(); ++i) line += html[i] == '\n';
  return "line " + std::to_string(line);
}

// The length of the character reference at html[at] ('&'), or 0 when it is not one the pages
// use (&amp; &lt; &gt; &quot; &#39; and numeric ones).
inline size_t ReferenceLength(const std::string& html, size_t at) {
  for (const char* ref : {"&amp;", "&lt;", "&gt;", "&quot;", "&#39;"}) {
    if (html.compare(at, std::char_traits<char>::length(ref), ref) == 0) {
      return std::char_traits<char>::length(ref);
    }
  }
  if (html.compare(at, 2, "&#") == 0) {
    size_t i = at + 2;
    while (i < html.size() && std::isdigit(static_cast<unsigned char>(html[i]))) ++i;
    if (i > at + 2 && i < html.size() && html[i] == ';') return i + 1 - at;
  }
  return 0;
}

// Empty when `html` is balanced (every element closed, in order; void elements need no end
// tag; self-closing tags only inside <svg>), has no <script>, no raw '<' or '>' in text or
// attribute values, and every '&' starts a character reference; else the first problem, with
// its line.
inline std::string CheckMarkup(const std::string& html) {
  static const std::set<std::string> kVoid = {"meta", "link", "br", "img", "hr", "input", "wbr"};
  std::vector<std::string> stack;
  auto in_svg = [&] {
    for (const std::string& t : stack) {
      if (t == "svg") return true;
    }
    return false;
  };
  size_t i = 0;
  const size_t n = html.size();
  while (i < n) {
    const char c = html[i];
    if (c == '&') {
      const size_t len = ReferenceLength(html, i);
      if (len == 0) return LineOf(html, i) + ": bare '&'";
      i += len;
      continue;
    }
    if (c == '>') return LineOf(html, i) + ": raw '>' in text";
    if (c != '<') {
      ++i;
      continue;
    }
    if (html.compare(i, 4, "<!--") == 0) {
      const size_t end = html.find("-->", i);
      if (end == std::string::npos) return LineOf(html, i) + ": unclosed comment";
      i = end + 3;
      continue;
    }
    if (html.compare(i, 2, "<!") == 0) {
      const size_t end = html.find('>', i);
      if (end == std::string::npos) return LineOf(html, i) + ": unclosed declaration";
      i = end + 1;
      continue;
    }
    const bool closing = i + 1 < n && html[i + 1] == '/';
    size_t j = i + (closing ? 2 : 1);
    const size_t name_start = j;
    while (j < n && (std::isalnum(static_cast<unsigned char>(html[j])) || html[j] == '-')) ++j;
    const std::string name = html.substr(name_start, j - name_start);
    if (name.empty()) return LineOf(html, i) + ": raw '<' in text";
    if (closing) {
      if (j >= n || html[j] != '>') return LineOf(html, i) + ": bad end tag </" + name;
      if (stack.empty() || stack.back() != name) {
        return LineOf(html, i) + ": </" + name + "> closes <" +
               (stack.empty() ? std::string("nothing") : stack.back()) + ">";
      }
      stack.pop_back();
      i = j + 1;
      continue;
    }
    if (name == "script") return LineOf(html, i) + ": <script>";
    // Attributes: NAME="VALUE" pairs (the pages always quote).
    bool self_closing = false;
    while (true) {
      while (j < n && std::isspace(static_cast<unsigned char>(html[j]))) ++j;
      if (j >= n) return LineOf(html, i) + ": unterminated <" + name;
      if (html[j] == '>') {
        ++j;
        break;
      }
      if (html.compare(j, 2, "/>") == 0) {
        self_closing = true;
        j += 2;
        break;
      }
      const size_t attr_start = j;
      while (j < n && (std::isalnum(static_cast<unsigned char>(html[j])) || html[j] == '-' ||
                       html[j] == ':')) {
        ++j;
      }
      if (j == attr_start) return LineOf(html, j) + ": bad attribute in <" + name;
      if (j < n && html[j] == '=') {
        if (j + 1 >= n || html[j + 1] != '"') {
          return LineOf(html, j) + ": unquoted attribute value in <" + name;
        }
        j += 2;
        while (j < n && html[j] != '"') {
          if (html[j] == '<' || html[j] == '>') {
            return LineOf(html, j) + ": raw '<' or '>' in an attribute of <" + name;
          }
          if (html[j] == '&') {
            const size_t len = ReferenceLength(html, j);
            if (len == 0) return LineOf(html, j) + ": bare '&' in an attribute of <" + name;
            j += len;
          } else {
            ++j;
          }
        }
        if (j >= n) return LineOf(html, i) + ": unterminated attribute in <" + name;
        ++j;
      }
    }
    i = j;
    if (kVoid.count(name) > 0) continue;
    if (self_closing) {
      if (!in_svg()) return LineOf(html, i) + ": self-closing <" + name + "/> outside <svg>";
      continue;
    }
    if (name == "style") {
      const size_t end = html.find("</style>", i);
      if (end == std::string::npos) return LineOf(html, i) + ": unclosed <style>";
      i = end + 8;
      continue;
    }
    stack.push_back(name);
  }
  if (!stack.empty()) return "end of page: <" + stack.back() + "> not closed";
  return "";
}

// An element that carries data-key: the key, its data-value (if any) and the text right after
// its start tag (up to the next tag).
struct KeyedElement {
  std::string key, value, text;
  bool has_value = false;
};

inline std::string Unescape(const std::string& s) {
  std::string out;
  for (size_t i = 0; i < s.size(); ++i) {
    if (s[i] != '&') {
      out += s[i];
      continue;
    }
    const size_t end = s.find(';', i);
    const std::string ref = s.substr(i, end - i + 1);
    if (ref == "&amp;")
      out += '&';
    else if (ref == "&lt;")
      out += '<';
    else if (ref == "&gt;")
      out += '>';
    else if (ref == "&quot;")
      out += '"';
    else if (ref == "&#39;")
      out += '\'';
    else
      out += ref;
    i = end;
  }
  return out;
}

inline std::string AttributeOf(const std::string& tag, const std::string& name) {
  const std::string needle = " " + name + "=\"";
  const size_t at = tag.find(needle);
  if (at == std::string::npos) return "";
  const size_t start = at + needle.size();
  return Unescape(tag.substr(start, tag.find('"', start) - start));
}

inline std::vector<KeyedElement> KeyedElements(const std::string& html) {
  std::vector<KeyedElement> out;
  for (size_t at = html.find(" data-key=\""); at != std::string::npos;
       at = html.find(" data-key=\"", at + 1)) {
    const size_t tag_start = html.rfind('<', at), tag_end = html.find('>', at);
    const std::string tag = html.substr(tag_start, tag_end - tag_start);
    KeyedElement e;
    e.key = AttributeOf(tag, "data-key");
    e.has_value = tag.find(" data-value=\"") != std::string::npos;
    e.value = AttributeOf(tag, "data-value");
    e.text = Unescape(html.substr(tag_end + 1, html.find('<', tag_end) - tag_end - 1));
    out.push_back(std::move(e));
  }
  return out;
}

// The JSON value at a dotted path ("after.metrics.taper.failing", "iterations.3.failing");
// null when there is none.
inline const google::protobuf::Value* ValueAt(const google::protobuf::Value& root,
                                              const std::string& path) {
  const google::protobuf::Value* v = &root;
  size_t start = 0;
  while (start <= path.size()) {
    const size_t dot = path.find('.', start);
    const std::string part = path.substr(start, dot == std::string::npos ? dot : dot - start);
    if (v->has_struct_value()) {
      const auto& fields = v->struct_value().fields();
      const auto it = fields.find(part);
      if (it == fields.end()) return nullptr;
      v = &it->second;
    } else if (v->has_list_value()) {
      char* end = nullptr;
      const long index = std::strtol(part.c_str(), &end, 10);
      if (part.empty() || *end != '\0' || index < 0 || index >= v->list_value().values_size()) {
        return nullptr;
      }
      v = &v->list_value().values(static_cast<int>(index));
    } else {
      return nullptr;
    }
    if (dot == std::string::npos) break;
    start = dot + 1;
  }
  return v;
}

inline bool ParseDouble(const std::string& text, double* out) {
  if (text == "Infinity" || text == "-Infinity" || text == "NaN") {
    *out = text == "NaN" ? NAN : (text[0] == '-' ? -INFINITY : INFINITY);
    return true;
  }
  char* end = nullptr;
  *out = std::strtod(text.c_str(), &end);
  return !text.empty() && *end == '\0';
}

// Empty when every data-key of `html` names a field of `json` (the report as protobuf JSON)
// whose value equals data-value (numbers exactly; strings, enums, bools and int64 as text) or,
// without data-value, the element's text; and a number's shown text, when it is a number,
// agrees with it to display precision (relative 1e-3). Else one line per mismatch.
// `*checked` = the number of keyed elements.
inline std::string CheckAgainstJson(const std::string& html, const std::string& json,
                                    int* checked) {
  google::protobuf::Value root;
  if (!google::protobuf::util::JsonStringToMessage(json, &root).ok()) return "bad JSON";
  std::string problems;
  const std::vector<KeyedElement> elements = KeyedElements(html);
  *checked = static_cast<int>(elements.size());
  for (const KeyedElement& e : elements) {
    const google::protobuf::Value* v = ValueAt(root, e.key);
    if (v == nullptr) {
      problems += e.key + ": not in the JSON\n";
      continue;
    }
    const std::string claimed = e.has_value ? e.value : e.text;
    if (v->has_number_value()) {
      double exact = 0.0, shown = 0.0;
      if (!ParseDouble(claimed, &exact) || exact != v->number_value()) {
        problems +=
            e.key + ": page " + claimed + ", JSON " + std::to_string(v->number_value()) + "\n";
      } else if (e.has_value && ParseDouble(e.text, &shown) &&
                 std::abs(shown - exact) > 1e-3 * std::abs(exact)) {
        problems += e.key + ": shows " + e.text + " for " + claimed + "\n";
      }
    } else if (v->has_string_value()) {
      if (claimed != v->string_value()) {
        problems += e.key + ": page '" + claimed + "', JSON '" + v->string_value() + "'\n";
      }
    } else if (v->has_bool_value()) {
      if (claimed != (v->bool_value() ? "true" : "false")) {
        problems += e.key + ": page " + claimed + ", JSON bool\n";
      }
    } else {
      problems += e.key + ": not a scalar in the JSON\n";
    }
  }
  return problems;
}

// Runs tests/client/html_check.py (Python's html.parser: balance, no script, nothing external)
// on `page`. Returns its output when it fails, "" when it passes, "skip: ..." without python3.
inline std::string PythonHtmlCheck(const std::filesystem::path& page) {
  if (!std::filesystem::exists("/usr/bin/python3")) return "skip: no /usr/bin/python3";
  const std::filesystem::path script =
      std::filesystem::path(SHELLSMOOTH_SOURCE_DIR) / "tests" / "client" / "html_check.py";
  const std::filesystem::path out = page.string() + ".check.txt";
  auto quote = [](const std::string& s) {
    std::string q = "'";
    for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return q + "'";
  };
  const std::string cmd = "/usr/bin/python3 " + quote(script.string()) + " " +
                          quote(page.string()) + " >" + quote(out.string()) + " 2>&1";
  const int rc = std::system(cmd.c_str());
  std::ifstream in(out);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::filesystem::remove(out);
  return rc == 0 ? "" : (text.empty() ? "html_check.py failed" : text);
}

}  // namespace shellsmooth::testing
