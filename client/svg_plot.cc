#include "client/svg_plot.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "core/common/xml_escape.h"

namespace shellsmooth::cli::svg {

std::string Escape(absl::string_view text) {
  return XmlEscape(std::string_view(text.data(), text.size()));
}

std::string UrlPathSegment(absl::string_view text) {
  std::string out;
  for (unsigned char c : text) {
    if (std::isalnum(c) != 0 || c == '-' || c == '.' || c == '_' || c == '~') {
      out += static_cast<char>(c);
    } else {
      out += absl::StrFormat("%%%02X", c);
    }
  }
  return out;
}

std::string ExactNumber(double v) {
  if (std::isnan(v)) return "NaN";
  if (std::isinf(v)) return v > 0 ? "Infinity" : "-Infinity";
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

std::string ShortNumber(double v, int digits) {
  if (std::isnan(v)) return "NaN";
  if (std::isinf(v)) return v > 0 ? "∞" : "−∞";
  if (v == 0.0) return "0";  // also -0
  return absl::StrFormat("%.*g", digits, v);
}

std::vector<double> NiceTicks(double lo, double hi, int count, bool integer) {
  if (!std::isfinite(lo) || !std::isfinite(hi) || !(hi > lo) || count < 1) return {lo};
  const double raw = (hi - lo) / count;
  const double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
  double step = magnitude;
  for (double m : {1.0, 2.0, 5.0, 10.0}) {
    step = m * magnitude;
    if (step >= raw) break;
  }
  if (integer) step = std::max(step, 1.0);
  std::vector<double> ticks;
  const double first = std::ceil(lo / step - 1e-9) * step;
  for (double t = first; t <= hi + step * 1e-9 && ticks.size() < 100; t += step) {
    ticks.push_back(std::abs(t) < step * 1e-9 ? 0.0 : t);
  }
  return ticks;
}

std::string TickText(double v) {
  if (std::isfinite(v) && std::abs(v) < 1e9 && v == std::round(v)) {
    return absl::StrFormat("%.0f", v == 0.0 ? 0.0 : v);
  }
  return ShortNumber(v, 3);
}

std::string Px(double v) {
  if (!std::isfinite(v)) v = 0.0;
  std::string s = absl::StrFormat("%.2f", v);
  while (s.back() == '0') s.pop_back();
  if (s.back() == '.') s.pop_back();
  return s == "-0" ? "0" : s;
}

namespace {

// A non-empty, finite data range around [lo, hi].
void Widen(double& lo, double& hi) {
  if (!std::isfinite(lo) || !std::isfinite(hi)) {
    lo = 0.0;
    hi = 1.0;
    return;
  }
  if (hi < lo) std::swap(lo, hi);
  if (hi == lo) {
    const double pad = lo == 0.0 ? 1.0 : std::abs(lo) * 0.5;
    lo -= pad;
    hi += pad;
  }
}

}  // namespace

PlotArea::PlotArea(double left, double top, double width, double height, double x_lo, double x_hi,
                   double y_lo, double y_hi, bool log_y)
    : left_(left), top_(top), width_(width), height_(height), log_y_(log_y) {
  Widen(x_lo, x_hi);
  if (log_y_) {
    if (!(y_lo > 0.0)) y_lo = 1.0;
    if (!(y_hi > y_lo)) y_hi = y_lo * 10.0;
  } else {
    Widen(y_lo, y_hi);
  }
  x_lo_ = x_lo;
  x_hi_ = x_hi;
  y_lo_ = y_lo;
  y_hi_ = y_hi;
}

double PlotArea::X(double x) const { return left_ + (x - x_lo_) / (x_hi_ - x_lo_) * width_; }

double PlotArea::Y(double y) const {
  double f;
  if (log_y_) {
    if (!(y > 0.0)) return bottom() + 4.0;
    f = (std::log10(y) - std::log10(y_lo_)) / (std::log10(y_hi_) - std::log10(y_lo_));
  } else {
    f = (y - y_lo_) / (y_hi_ - y_lo_);
  }
  return bottom() - f * height_;
}

std::string PlotArea::Axes(const std::vector<double>& x_ticks, const std::vector<double>& y_ticks,
                           absl::string_view x_title, absl::string_view y_title,
                           const std::vector<std::string>& x_labels) const {
  std::string s;
  for (size_t i = 0; i < y_ticks.size(); ++i) {
    const double y = Y(y_ticks[i]);
    if (y < top_ - 0.5 || y > bottom() + 0.5) continue;
    absl::StrAppend(&s, "<line class=\"grid\" x1=\"", Px(left_), "\" x2=\"", Px(right()),
                    "\" y1=\"", Px(y), "\" y2=\"", Px(y), "\"/>", "<text class=\"tick\" x=\"",
                    Px(left_ - 4), "\" y=\"", Px(y + 3.5), "\" text-anchor=\"end\">",
                    Escape(TickText(y_ticks[i])), "</text>");
  }
  for (size_t i = 0; i < x_ticks.size(); ++i) {
    const double x = X(x_ticks[i]);
    if (x < left_ - 0.5 || x > right() + 0.5) continue;
    const std::string label = i < x_labels.size() ? x_labels[i] : TickText(x_ticks[i]);
    absl::StrAppend(&s, "<line class=\"tickmark\" x1=\"", Px(x), "\" x2=\"", Px(x), "\" y1=\"",
                    Px(bottom()), "\" y2=\"", Px(bottom() + 4), "\"/>", "<text class=\"tick\" x=\"",
                    Px(x), "\" y=\"", Px(bottom() + 15), "\" text-anchor=\"middle\">",
                    Escape(label), "</text>");
  }
  absl::StrAppend(&s, "<rect class=\"frame\" x=\"", Px(left_), "\" y=\"", Px(top_), "\" width=\"",
                  Px(width_), "\" height=\"", Px(height_), "\"/>");
  if (!x_title.empty()) {
    absl::StrAppend(&s, "<text class=\"axis-title\" x=\"", Px(left_ + width_ / 2), "\" y=\"",
                    Px(bottom() + 30), "\" text-anchor=\"middle\">", Escape(x_title), "</text>");
  }
  if (!y_title.empty()) {
    const double x = 12.0, y = top_ + height_ / 2;
    absl::StrAppend(&s, "<text class=\"axis-title\" x=\"", Px(x), "\" y=\"", Px(y),
                    "\" text-anchor=\"middle\" transform=\"rotate(-90 ", Px(x), " ", Px(y), ")\">",
                    Escape(y_title), "</text>");
  }
  return s;
}

}  // namespace shellsmooth::cli::svg
