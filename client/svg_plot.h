// Building blocks of the HTML reports' inline SVG plots: text escaping, number text, round tick
// positions and a plot area that maps data coordinates to pixels. Pure functions of their
// arguments (no I/O); the plots themselves are composed in client/html_report.cc.
#pragma once

#include <string>
#include <vector>

#include "absl/strings/string_view.h"

namespace shellsmooth::cli::svg {

// `text` with & < > " ' replaced by character references: safe as HTML / SVG element content and
// as a quoted attribute value.
std::string Escape(absl::string_view text);

// `text` percent-encoded for one path segment of a relative URL (everything but A-Z a-z 0-9
// - . _ ~ as %XX of its UTF-8 bytes); escape the result with Escape() inside an attribute.
std::string UrlPathSegment(absl::string_view text);

// The shortest decimal text that reads back as exactly `v` (std::to_chars); "NaN", "Infinity",
// "-Infinity" for the non-finite values, as protobuf JSON prints them.
std::string ExactNumber(double v);

// `v` for display with at most `digits` significant digits (printf %g style, no trailing zeros).
std::string ShortNumber(double v, int digits = 4);

// A tick label: whole numbers in full ("15000", not "1.5e+04"), others as ShortNumber(v, 3).
std::string TickText(double v);

// Round tick positions (steps of 1, 2 or 5 × 10^k) inside [lo, hi], about `count` of them;
// {lo} when lo == hi or either is not finite. `integer`: steps of at least 1 (for counts).
std::vector<double> NiceTicks(double lo, double hi, int count, bool integer = false);

// A rectangle of data space drawn into a rectangle of pixels (origin top left, y down).
// x is linear; y is linear or log10 (log10 requires lo > 0; values <= 0 map below the area).
class PlotArea {
 public:
  // Pixel box [left, left + width] × [top, top + height]; data box [x_lo, x_hi] × [y_lo, y_hi].
  // An empty data range (lo == hi) is widened so that the mapping stays finite.
  PlotArea(double left, double top, double width, double height, double x_lo, double x_hi,
           double y_lo, double y_hi, bool log_y = false);

  double X(double x) const;
  double Y(double y) const;
  double left() const { return left_; }
  double top() const { return top_; }
  double right() const { return left_ + width_; }
  double bottom() const { return top_ + height_; }
  double x_lo() const { return x_lo_; }
  double x_hi() const { return x_hi_; }
  double y_lo() const { return y_lo_; }
  double y_hi() const { return y_hi_; }
  bool log_y() const { return log_y_; }

  // The frame, grid lines and tick labels for `x_ticks` / `y_ticks` (data values; labels by
  // ShortNumber unless `x_labels` gives one text per x tick), and the axis titles.
  std::string Axes(const std::vector<double>& x_ticks, const std::vector<double>& y_ticks,
                   absl::string_view x_title, absl::string_view y_title,
                   const std::vector<std::string>& x_labels = {}) const;

 private:
  double left_, top_, width_, height_;
  double x_lo_, x_hi_, y_lo_, y_hi_;
  bool log_y_;
};

// Pixel coordinate text for SVG attributes (two decimals at most).
std::string Px(double v);

}  // namespace shellsmooth::cli::svg
