// Numbers in decks: parsing every spelling the solvers accept, and writing the most precise text
// that fits a field.
#include "core/deck/number_format.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

namespace shellsmooth::deck {
namespace {

TEST(NumberFormat, ParsesNastranAndFortranReals) {
  EXPECT_EQ(ParseReal("1.5", true), 1.5);
  EXPECT_EQ(ParseReal("-1.", true), -1.0);
  EXPECT_EQ(ParseReal(".5", true), 0.5);
  EXPECT_EQ(ParseReal("1.5E-3", true), 1.5e-3);
  EXPECT_EQ(ParseReal("1.5D-3", false), 1.5e-3);
  EXPECT_EQ(ParseReal("1.5-3", true), 1.5e-3);
  EXPECT_EQ(ParseReal("1.+2", true), 100.0);
  EXPECT_FALSE(ParseReal("1.5-3", false).has_value());  // Fortran needs the E
  EXPECT_EQ(ParseReal("7", true), 7.0);
  EXPECT_FALSE(ParseReal("1.0x", true).has_value());
  EXPECT_FALSE(ParseReal("1e999", true).has_value());
  EXPECT_FALSE(ParseReal("nan", true).has_value());
  EXPECT_EQ(ParseInteger("-12"), -12);
  EXPECT_FALSE(ParseInteger("1.0").has_value());
  EXPECT_FALSE(ParseInteger("99999999999999999999").has_value());
}

TEST(NumberFormat, FitsTheWidthAndReadsBackClosely) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> mantissa(-10.0, 10.0);
  std::uniform_int_distribution<int> exponent(-30, 30);
  for (int i = 0; i < 20000; ++i) {
    const double v = mantissa(rng) * std::pow(10.0, exponent(rng));
    for (RealStyle style : {RealStyle::kNastran, RealStyle::kFortran}) {
      for (int width : {8, 10, 16, 20}) {
        const std::string text = FormatReal(v, width, style);
        ASSERT_LE(static_cast<int>(text.size()), width) << v;
        ASSERT_NE(text.find('.'), std::string::npos) << text;
        std::optional<double> back = ParseReal(text, style == RealStyle::kNastran);
        ASSERT_TRUE(back.has_value()) << text;
        // A width-w field keeps at least w-6 significant digits.
        EXPECT_LE(std::abs(*back - v), std::abs(v) * std::pow(10.0, -(width - 6)) * 5) << text;
      }
      const std::string exact = FormatReal(v, 0, style);
      EXPECT_EQ(ParseReal(exact, style == RealStyle::kNastran), v) << exact;
    }
  }
}

TEST(NumberFormat, ExtremeValuesFitSmallField) {
  for (double v : {std::numeric_limits<double>::max(), -std::numeric_limits<double>::max(), 1e-300,
                   -1e-300, 0.0, -0.0, 1e22}) {
    const std::string text = FormatReal(v, 8, RealStyle::kNastran);
    EXPECT_LE(text.size(), 8u) << text;
    std::optional<double> back = ParseReal(text, true);
    ASSERT_TRUE(back.has_value()) << v << " -> " << text;
    EXPECT_LE(std::abs(*back - v), std::abs(v) * 0.06) << text;  // -1.7+308 for -1.797e308
  }
  EXPECT_EQ(FormatReal(0.25, 8, RealStyle::kNastran), ".25");
  EXPECT_EQ(FormatReal(-123456.789, 8, RealStyle::kNastran), "-123457.");
  EXPECT_EQ(FormatReal(1.234567e-7, 8, RealStyle::kNastran), "1.2346-7");
  EXPECT_EQ(FormatReal(1.234567e-7, 8, RealStyle::kFortran), "1.235e-7");
}

}  // namespace
}  // namespace shellsmooth::deck
