#include "core/common/atomic_file.h"
#include "core/io/nastran_writer.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <string_view>
#include <system_error>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "core/common/status_macros.h"
#include "core/io/mesh_write_check.h"

namespace shellsmooth {
namespace {

// value = (negative ? -1 : 1) * d0.d1d2... * 10^exponent, digits without trailing zeros.
struct Decimal {
  bool negative = false;
  std::string digits;
  int exponent = 0;
};

// Decimal of `value` with `precision` significant digits (0 = shortest round-trip).
Decimal ToDecimal(double value, int precision) {
  char buffer[64];
  std::to_chars_result result =
      precision == 0
          ? std::to_chars(buffer, buffer + sizeof(buffer), value, std::chars_format::scientific)
          : std::to_chars(buffer, buffer + sizeof(buffer), value, std::chars_format::scientific,
                          precision - 1);
  std::string_view text(buffer, static_cast<size_t>(result.ptr - buffer));
  Decimal d;
  size_t i = 0;
  if (i < text.size() && text[i] == '-') {
    d.negative = true;
    ++i;
  }
  for (; i < text.size() && text[i] != 'e'; ++i) {
    if (text[i] != '.') d.digits.push_back(text[i]);
  }
  if (i < text.size()) {
    int exponent = 0;
    std::string_view e = text.substr(i + 1);
    if (!e.empty() && e[0] == '+') e.remove_prefix(1);
    std::from_chars(e.data(), e.data() + e.size(), exponent);
    d.exponent = exponent;
  }
  while (d.digits.size() > 1 && d.digits.back() == '0') d.digits.pop_back();
  if (d.digits.empty()) d.digits.push_back('0');
  return d;
}

// `shortest` (the shortest round-trip digits of `value`) rounded to `precision` < its digit
// count, equal to correctly rounding `value` itself: a decimal midpoint between `value` and
// `shortest` would be a shorter round-trip representation, so the two roundings can differ
// only when `shortest` is that midpoint (exactly precision + 1 digits ending in 5); that tie
// is resolved by std::to_chars on the binary value. Much faster than to_chars with a
// precision, which dominated large-field writing.
Decimal RoundShortest(const Decimal& shortest, int precision, double value) {
  const size_t p = static_cast<size_t>(precision);
  if (shortest.digits.size() == p + 1 && shortest.digits.back() == '5') {
    return ToDecimal(value, precision);
  }
  Decimal d = shortest;
  const bool up = d.digits[p] >= '5';
  d.digits.resize(p);
  if (up) {
    size_t i = p;
    while (i > 0 && d.digits[i - 1] == '9') d.digits[--i] = '0';
    if (i == 0) {
      d.digits.insert(d.digits.begin(), '1');
      d.digits.pop_back();
      ++d.exponent;
    } else {
      ++d.digits[i - 1];
    }
  }
  while (d.digits.size() > 1 && d.digits.back() == '0') d.digits.pop_back();
  return d;
}

// Whether `d` reads back as a finite double (rounding can carry past DBL_MAX).
bool FitsDouble(const Decimal& d) {
  std::string text = d.digits.substr(0, 1);
  text.push_back('.');
  text.append(d.digits, 1, std::string::npos);
  text.push_back('e');
  text.append(std::to_string(d.exponent));
  double value = 0.0;
  const auto result = std::from_chars(text.data(), text.data() + text.size(), value);
  return result.ec == std::errc() && std::isfinite(value);
}

// Shortest Nastran text of `d`: fixed point ("12.5", ".001") or mantissa + signed exponent
// without E ("1.25-7").
std::string Render(const Decimal& d) {
  const int n = static_cast<int>(d.digits.size());
  // Built with append(): GCC 12 warns falsely (-Wrestrict) on chains of operator+.
  std::string exponent_form;
  if (d.negative) exponent_form.push_back('-');
  exponent_form.push_back(d.digits[0]);
  exponent_form.push_back('.');
  exponent_form.append(d.digits, 1, std::string::npos);
  exponent_form.push_back(d.exponent < 0 ? '-' : '+');
  exponent_form.append(std::to_string(std::abs(d.exponent)));
  constexpr int kMaxFixedDigits = 24;  // beyond this the exponent form is always shorter
  std::string fixed_form;
  if (d.negative) fixed_form.push_back('-');
  if (d.digits == "0") {
    fixed_form.append("0.");
  } else if (d.exponent >= 0 && d.exponent < kMaxFixedDigits) {
    const int int_digits = d.exponent + 1;
    fixed_form.append(d.digits, 0, static_cast<size_t>(std::min(n, int_digits)));
    fixed_form.append(static_cast<size_t>(std::max(0, int_digits - n)), '0');
    fixed_form.push_back('.');
    if (n > int_digits) fixed_form.append(d.digits, static_cast<size_t>(int_digits));
  } else if (d.exponent < 0 && -d.exponent < kMaxFixedDigits) {
    fixed_form.push_back('.');
    fixed_form.append(static_cast<size_t>(-d.exponent - 1), '0');
    fixed_form.append(d.digits);
  } else {
    return exponent_form;
  }
  return fixed_form.size() <= exponent_form.size() ? fixed_form : exponent_form;
}

// Length of Render() for `digits` significant digits (no trailing zeros) and `exponent`.
int RenderLength(bool negative, int digits, int exponent) {
  const int sign = negative ? 1 : 0;
  const int magnitude = std::abs(exponent);
  const int exponent_digits = magnitude >= 100 ? 3 : magnitude >= 10 ? 2 : 1;
  const int exponent_form = sign + digits + 2 + exponent_digits;
  const int fixed_form = exponent >= 0
                             ? sign + exponent + 2 + std::max(0, digits - exponent - 1)
                             : sign + 1 + (-exponent - 1) + digits;
  return std::min(exponent_form, fixed_form);
}

// Appends one card: `name` (without '*') and data fields, in `format`.
void AppendCard(std::string& out, std::string_view name, const std::vector<std::string>& fields,
                NastranFormat format) {
  switch (format) {
    case NastranFormat::kFreeField: {
      out.append(name);
      for (const std::string& f : fields) {
        out.push_back(',');
        out.append(f);
      }
      out.push_back('\n');
      return;
    }
    case NastranFormat::kSmallField:
    case NastranFormat::kLargeField: {
      // Field 1 left-justified in 8 columns, data fields right-justified, no trailing blanks,
      // continuation lines with a blank marker ("*" large, "+" small).
      const bool large = format == NastranFormat::kLargeField;
      const size_t width = large ? 16 : 8;
      const size_t per_line = large ? 4 : 8;
      for (size_t start = 0;; start += per_line) {
        const size_t line_begin = out.size();
        if (start == 0) {
          out.append(name);
          if (large) out.push_back('*');
        } else {
          out.push_back(large ? '*' : '+');
        }
        if (out.size() < line_begin + 8) out.append(line_begin + 8 - out.size(), ' ');
        for (size_t k = start; k < std::min(fields.size(), start + per_line); ++k) {
          if (fields[k].size() < width) out.append(width - fields[k].size(), ' ');
          out.append(fields[k]);
        }
        while (out.size() > line_begin && out.back() == ' ') out.pop_back();
        out.push_back('\n');
        if (start + per_line >= fields.size()) break;
      }
      return;
    }
  }
}

int RealWidth(NastranFormat format) {
  switch (format) {
    case NastranFormat::kSmallField:
      return 8;
    case NastranFormat::kLargeField:
      return 16;
    case NastranFormat::kFreeField:
      return 0;
  }
  return 16;
}

std::string_view FormatName(NastranFormat format) {
  switch (format) {
    case NastranFormat::kSmallField:
      return "small field";
    case NastranFormat::kLargeField:
      return "large field";
    case NastranFormat::kFreeField:
      return "free field";
  }
  return "?";
}

}  // namespace

std::string FormatNastranReal(double value, int width) {
  if (!std::isfinite(value)) return std::isnan(value) ? "nan" : (value > 0 ? "inf" : "-inf");
  Decimal shortest = ToDecimal(value, 0);
  std::string text = Render(shortest);
  if (width <= 0 || text.size() <= static_cast<size_t>(width)) return text;
  // Start at the most digits whose Render() length fits (a rounding carry may still bump the
  // exponent, hence the loop).
  int start = static_cast<int>(shortest.digits.size()) - 1;
  while (start > 1 && RenderLength(shortest.negative, start, shortest.exponent) > width) --start;
  for (int precision = start; precision >= 1; --precision) {
    Decimal rounded = RoundShortest(shortest, precision, value);
    if (!FitsDouble(rounded)) {
      // Rounding near DBL_MAX went past it: truncate toward zero instead.
      rounded = shortest;
      rounded.digits.resize(static_cast<size_t>(precision));
      while (rounded.digits.size() > 1 && rounded.digits.back() == '0') rounded.digits.pop_back();
    }
    text = Render(rounded);
    if (text.size() <= static_cast<size_t>(width)) return text;
  }
  return text;
}

absl::StatusOr<std::vector<int>> NastranPropertyIds(const ShellMesh& mesh) {
  int64_t max_positive = 0;
  for (int face : mesh.element_face) max_positive = std::max<int64_t>(max_positive, face);
  std::vector<int> pids;
  pids.reserve(mesh.element_face.size());
  for (size_t e = 0; e < mesh.element_face.size(); ++e) {
    const int64_t face = mesh.element_face[e];
    const int64_t pid = face >= 1 ? face : max_positive + 1 - face;
    if (pid > kMaxNastranId) {
      return absl::InvalidArgumentError(absl::StrFormat(
          "Nastran writer: element index %d: face %d gives PID %d > %d", e, face, pid,
          kMaxNastranId));
    }
    pids.push_back(static_cast<int>(pid));
  }
  return pids;
}

absl::Status WriteNastran(const ShellMesh& mesh, std::ostream& out, NastranFormat format) {
  RETURN_IF_ERROR(CheckMeshForWriting(
      mesh, {.writer = "Nastran", .node_id = "GRID id", .element_id = "element id",
             .max_id = kMaxNastranId}));
  ASSIGN_OR_RETURN(std::vector<int> pids, NastranPropertyIds(mesh));
  const int width = RealWidth(format);
  int64_t remapped = 0;
  for (size_t e = 0; e < pids.size(); ++e) remapped += pids[e] != mesh.element_face[e];

  std::string text;
  absl::StrAppendFormat(&text,
                        "$ shellsmooth Nastran bulk data (%s): %d GRID, %d CTRIA3/CQUAD4\n"
                        "$ GRID id = node tag, EID = element tag, PID = face tag",
                        FormatName(format), mesh.NumNodes(), mesh.NumElements());
  if (remapped > 0) {
    absl::StrAppendFormat(&text, " (%d elements on faces <= 0 got PID = max face + 1 - face)",
                          remapped);
  }
  text += "\nBEGIN BULK\n";
  std::vector<std::string> fields;
  for (size_t i = 0; i < mesh.xyz.size(); ++i) {
    fields.clear();
    fields.push_back(std::to_string(mesh.node_tags[i]));
    fields.emplace_back();  // CP
    for (int k = 0; k < 3; ++k) fields.push_back(FormatNastranReal(mesh.xyz[i][k], width));
    AppendCard(text, "GRID", fields, format);
    if (text.size() > (1u << 20)) {
      out.write(text.data(), static_cast<std::streamsize>(text.size()));
      text.clear();
    }
  }
  for (size_t e = 0; e < mesh.element_nodes.size(); ++e) {
    const std::array<int32_t, 4>& nodes = mesh.element_nodes[e];
    const bool quad = ShellMesh::IsQuad(nodes);
    fields.clear();
    fields.push_back(std::to_string(mesh.element_tags[e]));
    fields.push_back(std::to_string(pids[e]));
    for (int c = 0; c < (quad ? 4 : 3); ++c) {
      fields.push_back(std::to_string(mesh.node_tags[static_cast<size_t>(nodes[c])]));
    }
    AppendCard(text, quad ? "CQUAD4" : "CTRIA3", fields, format);
    if (text.size() > (1u << 20)) {
      out.write(text.data(), static_cast<std::streamsize>(text.size()));
      text.clear();
    }
  }
  text += "ENDDATA\n";
  out.write(text.data(), static_cast<std::streamsize>(text.size()));
  out.flush();
  if (!out) return absl::DataLossError("Nastran writer: the output stream failed");
  return absl::OkStatus();
}

absl::Status WriteNastranFile(const ShellMesh& mesh, const std::filesystem::path& path,
                              NastranFormat format) {
  return WriteFileAtomically(
      path, [&](std::ostream& out) { return WriteNastran(mesh, out, format); });
}

}  // namespace shellsmooth
