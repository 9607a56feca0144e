#include "core/deck/number_format.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <limits>
#include <system_error>

namespace shellsmooth::deck {
namespace {

bool IsDigit(char c) { return c >= '0' && c <= '9'; }

// Reads back a text written by FormatReal (both styles).
double ReadBack(const std::string& text) {
  std::optional<double> v = ParseReal(text, /*nastran_exponent=*/true);
  return v.has_value() ? *v : std::numeric_limits<double>::quiet_NaN();
}

// "1.2340000e-05" (printf %e) -> mantissa without trailing zeros ("1.234") and exponent (-5).
void SplitExponential(const char* text, std::string& mantissa, int& exponent) {
  std::string_view s(text);
  const size_t e = s.find('e');
  std::string_view m = s.substr(0, e);
  exponent = std::atoi(std::string(s.substr(e + 1)).c_str());
  mantissa.assign(m);
  if (mantissa.find('.') == std::string::npos) mantissa.push_back('.');
  while (mantissa.back() == '0') mantissa.pop_back();
}

// Fixed notation "%.*f" with trailing zeros removed (keeping the point).
std::string Fixed(double value, int precision) {
  char buffer[400];
  std::snprintf(buffer, sizeof(buffer), "%.*f", precision, value);
  std::string text(buffer);
  if (text.find('.') == std::string::npos) text.push_back('.');
  while (text.back() == '0') text.pop_back();
  // "-0." stays as written: it reads back as -0.0, as the value was.
  return text;
}

std::string Exponential(double value, int precision, RealStyle style) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%.*e", precision, value);
  std::string mantissa;
  int exponent = 0;
  SplitExponential(buffer, mantissa, exponent);
  std::string text = mantissa;
  if (style == RealStyle::kNastran) {
    text += exponent < 0 ? "-" : "+";
  } else {
    text += exponent < 0 ? "e-" : "e+";
  }
  text += std::to_string(std::abs(exponent));
  return text;
}

// Like Exponential, with the mantissa cut to `precision` digits instead of rounded: the only
// text in range for values next to the largest double.
std::string TruncatedExponential(double value, int precision, RealStyle style) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%.20e", value);
  std::string_view s(buffer);
  const size_t e = s.find('e');
  const size_t point = s.find('.');
  std::string mantissa(s.substr(0, point + 1 + precision));
  while (mantissa.back() == '0') mantissa.pop_back();
  const int exponent = std::atoi(buffer + e + 1);
  std::string text = mantissa;
  text += style == RealStyle::kNastran ? (exponent < 0 ? "-" : "+") : (exponent < 0 ? "e-" : "e+");
  text += std::to_string(std::abs(exponent));
  return text;
}

// Leading zero of "0.5" / "-0.5" dropped (".5"), which Nastran and Fortran read.
std::string DropLeadingZero(const std::string& text) {
  const std::string_view view(text);
  if (view.size() > 2 && view.substr(0, 2) == "0.") return std::string(view.substr(1));
  if (view.size() > 3 && view.substr(0, 3) == "-0.") {
    std::string out(view.substr(1));
    out[0] = '-';
    return out;
  }
  return text;
}

}  // namespace

std::optional<int64_t> ParseInteger(std::string_view text) {
  bool negative = false;
  if (!text.empty() && (text[0] == '+' || text[0] == '-')) {
    negative = text[0] == '-';
    text.remove_prefix(1);
  }
  if (text.empty() || text.size() > 19) return std::nullopt;
  for (char c : text) {
    if (!IsDigit(c)) return std::nullopt;
  }
  int64_t value = 0;
  auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec != std::errc() || ptr != text.data() + text.size()) return std::nullopt;
  return negative ? -value : value;
}

std::optional<double> ParseReal(std::string_view text, bool nastran_exponent) {
  // [sign] mantissa [ ([E|D] [sign] | sign) digits ], rewritten as "<sign><mantissa>e<exp>" for
  // std::from_chars.
  char stack[80];
  if (text.size() + 2 > sizeof(stack)) return std::nullopt;  // no real number is that long
  size_t n = 0, i = 0;
  if (i < text.size() && (text[i] == '+' || text[i] == '-')) {
    if (text[i] == '-') stack[n++] = '-';
    ++i;
  }
  int digits = 0;
  bool point = false;
  for (; i < text.size(); ++i) {
    const char c = text[i];
    if (IsDigit(c)) {
      ++digits;
      stack[n++] = c;
    } else if (c == '.' && !point) {
      point = true;
      stack[n++] = c;
    } else {
      break;
    }
  }
  if (digits == 0) return std::nullopt;
  if (i < text.size()) {
    bool marker = false;
    const char c = text[i];
    if (c == 'E' || c == 'e' || c == 'D' || c == 'd') {
      marker = true;
      ++i;
    }
    stack[n++] = 'e';
    bool sign = false;
    if (i < text.size() && (text[i] == '+' || text[i] == '-')) {
      sign = true;
      if (text[i] == '-') stack[n++] = '-';
      ++i;
    }
    if (!marker && !(sign && nastran_exponent)) return std::nullopt;
    int exponent_digits = 0;
    for (; i < text.size(); ++i) {
      if (!IsDigit(text[i])) return std::nullopt;
      ++exponent_digits;
      stack[n++] = text[i];
    }
    if (exponent_digits == 0) return std::nullopt;
  }
  double value = 0.0;
  auto [ptr, ec] = std::from_chars(stack, stack + n, value);
  if (ec != std::errc() || ptr != stack + n || !std::isfinite(value)) return std::nullopt;
  return value;
}

std::string FormatReal(double value, int width, RealStyle style) {
  if (value == 0.0) return std::signbit(value) ? "-0." : "0.";
  if (width <= 0) {
    // Shortest round trip (std::to_chars), with a decimal point in the mantissa.
    char buffer[64];
    auto [ptr, ec] = std::to_chars(buffer, buffer + sizeof(buffer), value);
    std::string text(buffer, ptr);
    const size_t e = text.find('e');
    std::string mantissa = text.substr(0, e);
    std::string exponent = e == std::string::npos ? "" : text.substr(e + 1);
    if (mantissa.find('.') == std::string::npos) mantissa += ".";
    if (exponent.empty()) return mantissa;
    const bool negative = exponent[0] == '-';
    size_t start = exponent[0] == '+' || exponent[0] == '-' ? 1 : 0;
    while (start + 1 < exponent.size() && exponent[start] == '0') ++start;
    return mantissa + (style == RealStyle::kNastran ? "E" : "e") + (negative ? "-" : "+") +
           exponent.substr(start);
  }
  std::string best;
  double best_error = std::numeric_limits<double>::infinity();
  auto consider = [&](const std::string& candidate) {
    const std::string text = DropLeadingZero(candidate);
    if (static_cast<int>(text.size()) > width) return;
    const double back = ReadBack(text);
    if (!std::isfinite(back)) return;
    const double error = std::abs(back - value);
    if (error < best_error || (error == best_error && text.size() < best.size())) {
      best_error = error;
      best = text;
    }
  };
  // The precisions that can just fit: fixed notation with as many decimals as the integer part
  // leaves room for, exponential with as many mantissa digits as the exponent leaves room for;
  // one less of each for a rounding carry (9.99 -> 10.0). The full range only if none fits.
  const double magnitude = std::abs(value);
  const int sign = std::signbit(value) ? 1 : 0;
  const int exponent = static_cast<int>(std::floor(std::log10(magnitude)));
  const int integer_digits = magnitude >= 1.0 ? exponent + 1 : 0;
  const int decimals = width - sign - integer_digits - 1;
  const int exponent_digits =
      exponent == 0 ? 1 : static_cast<int>(std::to_string(std::abs(exponent)).size());
  const int mantissa = width - sign - 3 - exponent_digits - (style == RealStyle::kNastran ? 0 : 1);
  auto try_range = [&](int lo, int hi) {
    if (magnitude < std::pow(10.0, width - 1)) {
      for (int p = std::max(0, lo < 0 ? decimals - 1 : lo);
           p <= std::min(width, hi < 0 ? decimals : hi); ++p) {
        consider(Fixed(value, p));
      }
    }
    for (int q = std::max(0, lo < 0 ? mantissa - 1 : lo);
         q <= std::min(width, hi < 0 ? mantissa : hi); ++q) {
      consider(Exponential(value, q, style));
      consider(TruncatedExponential(value, q, style));
    }
  };
  try_range(-1, -1);
  if (best.empty()) try_range(0, width);
  return best;
}

}  // namespace shellsmooth::deck
