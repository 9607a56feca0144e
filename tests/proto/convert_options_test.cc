// SmoothOptions on the wire (proto/convert/smoothing_convert.h): max_move (field 19) maps to the
// core's SmoothOptions::max_move and back; unset or 0 is off and is not written; a value out of
// the core's range is INVALID_ARGUMENT naming the field. The report's max_move is written only
// when the job had a limit. size_field (field 24): unspecified is the core default (uniform),
// both values round-trip, an unknown value is INVALID_ARGUMENT.
#include <cmath>
#include <string>
#include <utility>

#include "gtest/gtest.h"
#include "proto/convert/smoothing_convert.h"

namespace shellsmooth {
namespace {

TEST(ConvertOptionsTest, MaxMoveRoundTrips) {
  v1::SmoothOptions in;
  in.set_max_move(0.2);
  auto options = FromProto(in);
  ASSERT_TRUE(options.ok()) << options.status();
  EXPECT_EQ(options->max_move, 0.2);
  v1::SmoothOptions written;
  ToProto(*options, &written);
  ASSERT_TRUE(written.has_max_move());
  EXPECT_EQ(written.max_move(), 0.2);
}

TEST(ConvertOptionsTest, SizeFieldRoundTrips) {
  for (const auto& [wire, core] : {std::pair{v1::SIZE_FIELD_UNSPECIFIED, SizeField::kUniform},
                                   std::pair{v1::SIZE_FIELD_UNIFORM, SizeField::kUniform},
                                   std::pair{v1::SIZE_FIELD_INPUT, SizeField::kInput}}) {
    v1::SmoothOptions in;
    in.set_size_field(wire);
    auto options = FromProto(in);
    ASSERT_TRUE(options.ok()) << options.status();
    EXPECT_EQ(options->global.size_field, core);
    v1::SmoothOptions written;
    ToProto(*options, &written);
    EXPECT_EQ(written.size_field(),
              core == SizeField::kInput ? v1::SIZE_FIELD_INPUT : v1::SIZE_FIELD_UNIFORM);
  }
  v1::SmoothOptions bad;
  bad.set_size_field(static_cast<v1::SizeField>(7));
  auto options = FromProto(bad);
  ASSERT_FALSE(options.ok());
  EXPECT_NE(options.status().message().find("size_field"), std::string::npos);
}

TEST(ConvertOptionsTest, MaxMoveUnsetOrZeroIsOffAndNotWritten) {
  for (bool set_zero : {false, true}) {
    v1::SmoothOptions in;
    if (set_zero) in.set_max_move(0.0);
    auto options = FromProto(in);
    ASSERT_TRUE(options.ok()) << options.status();
    EXPECT_EQ(options->max_move, 0.0);
    v1::SmoothOptions written;
    ToProto(*options, &written);
    EXPECT_FALSE(written.has_max_move());
  }
}

TEST(ConvertOptionsTest, MaxMoveOutOfRangeIsRefusedNamingTheField) {
  for (double bad : {-0.5, 1e9, std::nan(""), HUGE_VAL}) {
    v1::SmoothOptions in;
    in.set_max_move(bad);
    auto options = FromProto(in);
    ASSERT_FALSE(options.ok()) << bad;
    EXPECT_EQ(options.status().code(), absl::StatusCode::kInvalidArgument);
    EXPECT_NE(options.status().message().find("max_move"), std::string::npos) << options.status();
  }
}

TEST(ConvertOptionsTest, ReportCarriesTheMoveSummaryOnlyWithALimit) {
  SmoothResult result;
  result.mesh.node_tags = {10, 20, 30};
  SmoothOptions options;
  v1::SmoothingReport report;
  ToProto(result, options, &report);
  EXPECT_FALSE(report.has_max_move());
  options.max_move = 0.3;
  result.max_move = MoveSummary{0.3, 0.97, 2, 1, 0.42};
  ToProto(result, options, &report);
  ASSERT_TRUE(report.has_max_move());
  EXPECT_EQ(report.max_move().limit(), 0.3);
  EXPECT_EQ(report.max_move().worst_ratio(), 0.97);
  EXPECT_EQ(report.max_move().nodes_at_limit(), 2);
  EXPECT_EQ(report.max_move().worst_node_tag(), 20);
  EXPECT_EQ(report.max_move().max_distance(), 0.42);
  EXPECT_EQ(report.options().max_move(), 0.3);
}

}  // namespace
}  // namespace shellsmooth
