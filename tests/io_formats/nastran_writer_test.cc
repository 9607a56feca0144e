#include "core/io/nastran_writer.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <charconv>
#include <chrono>
#include <functional>
#include <cmath>
#include <limits>
#include <random>
#include <sstream>

#include "core/io/nastran_reader.h"
#include "tests/common/test_data.h"
#include "tests/io_formats/test_meshes.h"

namespace shellsmooth {
namespace {

using ::testing::HasSubstr;

TEST(FormatNastranRealTest, ShortestForms) {
  EXPECT_EQ(FormatNastranReal(1.5, 16), "1.5");
  EXPECT_EQ(FormatNastranReal(0.1, 16), ".1");
  EXPECT_EQ(FormatNastranReal(-1.0, 16), "-1.");
  EXPECT_EQ(FormatNastranReal(100.0, 16), "100.");
  EXPECT_EQ(FormatNastranReal(0.0, 16), "0.");
  EXPECT_EQ(FormatNastranReal(-0.0, 16), "-0.");
  EXPECT_EQ(FormatNastranReal(1.5e-7, 16), "1.5-7");
  EXPECT_EQ(FormatNastranReal(1e20, 16), "1.+20");
  EXPECT_EQ(FormatNastranReal(-2.5e-300, 16), "-2.5-300");
  EXPECT_EQ(FormatNastranReal(123.456, 8), "123.456");
  EXPECT_EQ(FormatNastranReal(0.001, 8), ".001");
  // Does not fit: best precision that fits, correctly rounded.
  EXPECT_EQ(FormatNastranReal(123456789.0, 8), "1.2346+8");
  EXPECT_EQ(FormatNastranReal(1.0 / 3.0, 8), ".3333333");
  EXPECT_EQ(FormatNastranReal(-1.0 / 3.0, 16), "-.33333333333333");
  EXPECT_EQ(FormatNastranReal(1.0 / 3.0, 0), ".3333333333333333");
  // Rounding near DBL_MAX must not carry past it.
  const double max = std::numeric_limits<double>::max();
  for (int width : {8, 16}) {
    std::optional<double> back = ParseNastranReal(FormatNastranReal(-max, width));
    ASSERT_TRUE(back.has_value()) << FormatNastranReal(-max, width);
    EXPECT_LE(std::abs(*back), max);
  }
}

// Independent bounds (see nastran_writer.h): digits kept in `width` columns, worst case.
double RelativeBound(double x, int width) {
  const double a = std::abs(x);
  if (a > 1.7e308) return width == 16 ? 1e-9 : 1e-1;  // truncated toward zero near DBL_MAX
  if (width == 16) return (a >= 0.1 && a < 1e14) ? 5e-14 : (a >= 1e-9 && a < 0.1) ? 5e-12 : 5e-10;
  return (a >= 0.1 && a < 1e6) ? 5e-6 : 5e-2;
}

TEST(FormatNastranRealTest, FitsReadsBackAndMeetsPrecisionBounds) {
  std::mt19937_64 random(12345);
  std::uniform_real_distribution<double> mantissa(1.0, 10.0);
  std::uniform_int_distribution<int> exponent(-320, 307);
  std::uniform_int_distribution<int64_t> thousandths(-999999999999, 999999999999);
  int exact_in_large = 0;
  for (int i = 0; i < 20000; ++i) {
    double x = mantissa(random) * std::pow(10.0, exponent(random));
    if (i % 2 == 1) x = -x;
    // Every 4th: a decimal with 3 places and up to 12 digits, as CAD coordinates often are.
    if (i % 4 == 0) x = static_cast<double>(thousandths(random)) / 1000.0;
    if (!std::isfinite(x)) continue;
    for (int width : {0, 8, 16}) {
      const std::string text = FormatNastranReal(x, width);
      if (width > 0) {
        ASSERT_LE(text.size(), static_cast<size_t>(width)) << x;
      }
      ASSERT_NE(text.find('.'), std::string::npos) << text;
      std::optional<double> back = ParseNastranReal(text);
      ASSERT_TRUE(back.has_value()) << text << " from " << x;
      if (width == 0) {
        ASSERT_EQ(*back, x) << text;
      } else {
        ASSERT_LE(std::abs(*back - x), RelativeBound(x, width) * std::abs(x))
            << x << " -> " << text << " width " << width;
      }
      if (width == 16 && *back == x) ++exact_in_large;
      if (width > 0 && std::abs(x) < 1.7e308) {
        // Correctly rounded: equal to rounding the binary value to the digits kept.
        int digits = 0;
        bool leading = true;
        for (size_t c = text[0] == '-' ? 1 : 0; c < text.size(); ++c) {
          if (text[c] == '+' || (text[c] == '-' && c > 0)) break;
          if (text[c] < '0' || text[c] > '9') continue;
          if (text[c] != '0') leading = false;
          if (!leading) ++digits;
        }
        if (digits > 0) {
          char reference[64];
          auto end = std::to_chars(reference, reference + sizeof(reference), x,
                                   std::chars_format::scientific, digits - 1);
          double rounded = 0.0;
          std::from_chars(reference, end.ptr, rounded);
          ASSERT_EQ(*back, rounded) << x << " -> " << text << " (" << digits << " digits)";
        }
      }
    }
  }
  // The short decimals (every 4th value, "-999999999.999" fits) round-trip exactly in 16
  // columns; the other values only by chance.
  EXPECT_GE(exact_in_large, 5000);
  EXPECT_LT(exact_in_large, 6000);
}

void ExpectSameTopology(const ShellMesh& a, const ShellMesh& b) {
  EXPECT_EQ(a.node_tags, b.node_tags);
  EXPECT_EQ(a.element_tags, b.element_tags);
  EXPECT_EQ(a.element_nodes, b.element_nodes);
}

class WriterRoundTripTest : public ::testing::TestWithParam<NastranFormat> {};

TEST_P(WriterRoundTripTest, ZooMeshReadsBack) {
  const NastranFormat format = GetParam();
  const ShellMesh mesh = testing::ZooMesh();
  std::ostringstream out;
  ASSERT_TRUE(WriteNastran(mesh, out, format).ok());
  const std::string deck = out.str();
  EXPECT_THAT(deck, HasSubstr("$ shellsmooth Nastran bulk data"));
  EXPECT_THAT(deck, HasSubstr("\nBEGIN BULK\n"));
  EXPECT_THAT(deck, HasSubstr("\nENDDATA\n"));
  NastranReadStats stats;
  absl::StatusOr<ShellMesh> back = ReadNastran(deck, "written", &stats);
  ASSERT_TRUE(back.ok()) << back.status() << "\n" << deck;
  EXPECT_TRUE(stats.skipped_cards.empty());
  ExpectSameTopology(mesh, *back);
  // Faces 3, 0, 3, -2: 3 kept, 0 -> 4, -2 -> 6.
  EXPECT_EQ(back->element_face, (std::vector<int>{3, 4, 3, 6}));
  const int width = format == NastranFormat::kSmallField   ? 8
                    : format == NastranFormat::kLargeField ? 16
                                                           : 0;
  for (int i = 0; i < mesh.NumNodes(); ++i) {
    for (int k = 0; k < 3; ++k) {
      const double x = mesh.xyz[i][k];
      const double y = back->xyz[i][k];
      // Exactly what the formatter promises, and within the documented bound.
      EXPECT_EQ(y, *ParseNastranReal(FormatNastranReal(x, width)));
      if (width == 0) {
        EXPECT_EQ(std::signbit(x), std::signbit(y));
        EXPECT_EQ(x, y);
      } else {
        EXPECT_LE(std::abs(y - x), RelativeBound(x, width) * std::abs(x)) << i << " " << k;
      }
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Formats, WriterRoundTripTest,
                         ::testing::Values(NastranFormat::kSmallField,
                                           NastranFormat::kLargeField,
                                           NastranFormat::kFreeField));

TEST(NastranWriterTest, ReadDeckWritesBackIdentically) {
  // Reader -> writer -> reader on the hand-written decks: identical mesh in every format
  // (their coordinates are short decimals, exact in every field width).
  absl::StatusOr<ShellMesh> mesh =
      ReadNastranFile(testing::IoFormatsDir() / "decks" / "same_mesh_large.bdf");
  ASSERT_TRUE(mesh.ok()) << mesh.status();
  for (NastranFormat format :
       {NastranFormat::kSmallField, NastranFormat::kLargeField, NastranFormat::kFreeField}) {
    std::ostringstream out;
    ASSERT_TRUE(WriteNastran(*mesh, out, format).ok());
    absl::StatusOr<ShellMesh> back = ReadNastran(out.str(), "written");
    ASSERT_TRUE(back.ok()) << back.status();
    ExpectSameTopology(*mesh, *back);
    EXPECT_EQ(back->xyz, mesh->xyz);
    EXPECT_EQ(back->element_face, mesh->element_face);
  }
}

TEST(NastranWriterTest, LargeFieldLayout) {
  ShellMesh mesh;
  mesh.node_tags = {1, 2, 3};
  mesh.xyz = {Vec3(0, 0, 0), Vec3(1.5, 0, 0), Vec3(0, -2.25, 1e-7)};
  mesh.classification.assign(3, EntityRef{});
  mesh.element_tags = {9};
  mesh.element_nodes = {{0, 1, 2, -1}};
  mesh.element_face = {4};
  std::ostringstream out;
  ASSERT_TRUE(WriteNastran(mesh, out).ok());  // default = large field
  // Field 1 is 8 columns, then 16-column right-justified fields, blank continuation markers.
  const std::string pad16(16, ' ');
  EXPECT_THAT(out.str(), HasSubstr("GRID*   " + std::string(15, ' ') + "3" + pad16 +
                                   std::string(14, ' ') + "0." + std::string(11, ' ') +
                                   "-2.25\n*       " + std::string(12, ' ') + "1.-7\n"));
  EXPECT_THAT(out.str(), HasSubstr("CTRIA3* " + std::string(15, ' ') + "9" +
                                   std::string(15, ' ') + "4" + std::string(15, ' ') + "1" +
                                   std::string(15, ' ') + "2\n*       " +
                                   std::string(15, ' ') + "3\n"));
}

TEST(NastranWriterTest, RejectsMeshesNastranCannotHold) {
  struct Case {
    std::string what;
    std::function<void(ShellMesh&)> spoil;
    std::string needle;
  };
  const std::vector<Case> cases = {
      {"tag 0", [](ShellMesh& m) { m.node_tags[1] = 0; }, "node 0 (index 1): GRID id"},
      {"tag too large", [](ShellMesh& m) { m.node_tags[0] = 100000000; }, "[1, 99999999]"},
      {"duplicate node", [](ShellMesh& m) { m.node_tags[1] = 5; }, "duplicate node tag 5"},
      {"nan", [](ShellMesh& m) { m.xyz[2].y() = std::nan(""); },
       "node 4 has a non-finite coordinate"},
      {"element id", [](ShellMesh& m) { m.element_tags[2] = -1; }, "element -1 (index 2)"},
      {"duplicate element", [](ShellMesh& m) { m.element_tags[1] = 11; },
       "duplicate element tag 11"},
      {"bad index", [](ShellMesh& m) { m.element_nodes[0][2] = 70; },
       "element 11 corner 3 references node index 70"},
      {"repeated node", [](ShellMesh& m) { m.element_nodes[2][3] = 2; },
       "element 12345 repeats node 4 (corners 1 and 4)"},
      {"sizes", [](ShellMesh& m) { m.element_face.pop_back(); }, "4 elements but 4 element tags"},
      {"pid overflow", [](ShellMesh& m) { m.element_face[0] = 99999999; }, "gives PID"},
  };
  for (const Case& c : cases) {
    ShellMesh mesh = testing::ZooMesh();
    c.spoil(mesh);
    std::ostringstream out;
    absl::Status status = WriteNastran(mesh, out, NastranFormat::kLargeField);
    EXPECT_EQ(status.code(), absl::StatusCode::kInvalidArgument) << c.what;
    EXPECT_THAT(status.message(), HasSubstr(c.needle)) << c.what;
    EXPECT_TRUE(out.str().empty()) << c.what << ": wrote before checking";
  }
}

TEST(NastranWriterTest, FileWriteIsAtomic) {
  const std::filesystem::path dir =
      std::filesystem::path(SHELLSMOOTH_BINARY_DIR) / "io_formats_test_tmp" / "atomic";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::filesystem::path path = dir / "zoo.bdf";
  ShellMesh mesh = testing::ZooMesh();
  ASSERT_TRUE(WriteNastranFile(mesh, path).ok());
  absl::StatusOr<ShellMesh> back = ReadNastranFile(path);
  ASSERT_TRUE(back.ok()) << back.status();
  ExpectSameTopology(mesh, *back);
  // A failing write leaves the old file untouched and no temporary behind.
  const std::string before = testing::ReadFileContent(path);
  mesh.node_tags[0] = -5;
  EXPECT_FALSE(WriteNastranFile(mesh, path, NastranFormat::kFreeField).ok());
  EXPECT_EQ(testing::ReadFileContent(path), before);
  int files = 0;
  for ([[maybe_unused]] const auto& entry : std::filesystem::directory_iterator(dir)) ++files;
  EXPECT_EQ(files, 1);
  // Unwritable destination: an error, not a crash.
  absl::Status status = WriteNastranFile(testing::ZooMesh(), dir / "missing" / "x.bdf");
  EXPECT_EQ(status.code(), absl::StatusCode::kPermissionDenied);
  EXPECT_THAT(status.message(), HasSubstr("x.bdf"));
}

// Real cases: the shell mesh of every bundled case (loaded by the test-only MSH loader) written
// in each format and read back. Reports the coordinate error and the timings.
TEST(NastranWriterRealCaseTest, EveryCaseRoundTrips) {
  const std::vector<std::string> cases = testing::AllCases();
  ASSERT_FALSE(cases.empty()) << "no cases under " << testing::BundledDataDir();
  for (const std::string& name : cases) {
    const ShellMesh mesh = testing::ShellMeshFromMsh(testing::CaseMesh(testing::CaseDir(name)));
    ASSERT_GT(mesh.NumElements(), 0) << name;
    double bbox = 0.0;
    for (const Vec3& p : mesh.xyz) bbox = std::max(bbox, p.cwiseAbs().maxCoeff());
    for (NastranFormat format :
         {NastranFormat::kLargeField, NastranFormat::kFreeField, NastranFormat::kSmallField}) {
      const auto t0 = std::chrono::steady_clock::now();
      std::ostringstream out;
      ASSERT_TRUE(WriteNastran(mesh, out, format).ok()) << name;
      const std::string deck = out.str();
      const auto t1 = std::chrono::steady_clock::now();
      absl::StatusOr<ShellMesh> back = ReadNastran(deck, name);
      const auto t2 = std::chrono::steady_clock::now();
      ASSERT_TRUE(back.ok()) << name << ": " << back.status();
      ExpectSameTopology(mesh, *back);
      EXPECT_EQ(back->element_face, mesh.element_face) << name;  // gmsh surface tags are >= 1
      double max_abs = 0.0, max_rel = 0.0;
      int64_t inexact = 0, beyond_bound = 0;
      const int width = format == NastranFormat::kLargeField ? 16
                        : format == NastranFormat::kSmallField ? 8
                                                               : 0;
      for (int i = 0; i < mesh.NumNodes(); ++i) {
        for (int k = 0; k < 3; ++k) {
          const double x = mesh.xyz[i][k], y = back->xyz[i][k];
          max_abs = std::max(max_abs, std::abs(y - x));
          if (x != 0.0) max_rel = std::max(max_rel, std::abs(y - x) / std::abs(x));
          inexact += y != x;
          if (width > 0) beyond_bound += std::abs(y - x) > RelativeBound(x, width) * std::abs(x);
        }
      }
      EXPECT_EQ(beyond_bound, 0) << name << " width " << width;
      const char* label = format == NastranFormat::kLargeField ? "large"
                          : format == NastranFormat::kFreeField ? "free"
                                                                : "small";
      std::printf("[ nastran ] %-20s %-5s nodes %6d elems %6d  %8.2f MB  write %7.1f ms  read "
                  "%7.1f ms  max|dx| %.3g (rel %.3g, %lld of %d coords inexact, max|x| %.3g)\n",
                  name.c_str(), label, mesh.NumNodes(), mesh.NumElements(),
                  static_cast<double>(deck.size()) / 1e6,
                  std::chrono::duration<double, std::milli>(t1 - t0).count(),
                  std::chrono::duration<double, std::milli>(t2 - t1).count(), max_abs, max_rel,
                  static_cast<long long>(inexact), 3 * mesh.NumNodes(), bbox);
      if (format == NastranFormat::kFreeField) {
        EXPECT_EQ(max_abs, 0.0) << name;
      } else if (format == NastranFormat::kLargeField) {
        // Model coordinates (|x| <= bbox, mm): 14+ digits where |x| >= 0.1, 12+ below.
        EXPECT_LE(max_abs, 5e-14 * std::max(bbox, 10.0)) << name;
      }
    }
  }
}

}  // namespace
}  // namespace shellsmooth
