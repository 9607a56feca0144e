// Criteria files and QualityCriteria on the wire (proto/convert/criteria_convert.h): a good file
// parses to its set, bad ones are refused with an error naming the criterion index and field,
// presets resolve, SmoothOptions carries the set both ways, and the report holds its counts.
#include <gtest/gtest.h>

#include <string>

#include "proto/convert/criteria_convert.h"
#include "proto/convert/smoothing_convert.h"

namespace shellsmooth {
namespace {

std::string ErrorOf(const std::string& json) {
  auto set = CriteriaFromJson(json);
  EXPECT_FALSE(set.ok()) << json;
  return set.ok() ? "" : std::string(set.status().message());
}

TEST(CriteriaFile, GoodFileParses) {
  auto set = CriteriaFromJson(R"({"name": "shop", "criteria": [
      {"metric": "taper", "fail": 0.4, "good": 0.1, "weight": 2},
      {"metric": "min_angle", "fail": 20, "elements": "triangles"},
      {"metric": "min_edge_length", "fail": 3.5}]})");
  ASSERT_TRUE(set.ok()) << set.status();
  EXPECT_EQ(set->name, "shop");
  ASSERT_EQ(set->criteria.size(), 3u);
  EXPECT_EQ(set->criteria[0].metric, quality::Metric::kTaper);
  EXPECT_EQ(set->criteria[0].fail, 0.4);
  EXPECT_EQ(set->criteria[0].good, 0.1);
  EXPECT_EQ(set->criteria[0].weight, 2.0);
  EXPECT_EQ(set->criteria[1].elements, quality::ElementKind::kTriangles);
  EXPECT_FALSE(set->criteria[1].good.has_value());
  EXPECT_EQ(set->criteria[1].weight, 1.0);
  EXPECT_EQ(set->criteria[2].metric, quality::Metric::kMinEdgeLength);
  auto preset = CriteriaFromJson(R"({"preset": "abaqus"})");
  ASSERT_TRUE(preset.ok()) << preset.status();
  EXPECT_EQ(preset->name, "abaqus");
}

TEST(CriteriaFile, BadFilesNameTheCriterionAndField) {
  EXPECT_NE(ErrorOf(R"({"criteria": [{"metric": "taper", "fail": 0.5},
                                     {"metric": "jacobian", "fail": 0.5}]})")
                .find("criteria[1]: unknown metric 'jacobian'"),
            std::string::npos);
  EXPECT_NE(ErrorOf(R"({"criteria": [{"metric": "skew", "good": 60}]})")
                .find("criteria[0] (skew): 'fail' (the failure threshold) is missing"),
            std::string::npos);
  EXPECT_NE(ErrorOf(R"({"criteria": [{"metric": "taper", "fail": 0.5},
                                     {"metric": "taper", "fail": 0.5, "good": 0.7}]})")
                .find("criteria[1] (taper): good 0.7 is not better than fail 0.5"),
            std::string::npos);
  EXPECT_NE(ErrorOf(R"({"criteria": []})").find("empty"), std::string::npos);
  EXPECT_NE(ErrorOf(R"({})").find("empty"), std::string::npos);
  EXPECT_NE(ErrorOf(R"({"criteria": [{"fail": 1}]})").find("criteria[0]: 'metric' is missing"),
            std::string::npos);
  EXPECT_NE(ErrorOf(R"({"criteria": [{"metric": "warp", "fail": 0.05, "elements": "hexes"}]})")
                .find("criteria[0] (warp): unknown elements 'hexes'"),
            std::string::npos);
  EXPECT_NE(ErrorOf(R"({"criteria": [{"metric": "warp", "fail": 0.05, "threshold": 1}]})")
                .find("criteria file:"),
            std::string::npos);  // unknown field
  EXPECT_NE(ErrorOf("{not json").find("criteria file:"), std::string::npos);
  EXPECT_NE(ErrorOf(R"({"preset": "nx-nastran", "criteria": [{"metric": "warp", "fail": 1}]})")
                .find("not both"),
            std::string::npos);
  EXPECT_NE(ErrorOf(R"({"preset": "ansa"})").find("unknown criteria preset 'ansa'"),
            std::string::npos);
}

TEST(CriteriaFile, ArgumentIsAPresetOrAReadableFile) {
  auto nx = ResolveCriteriaArgument("nx-nastran");
  ASSERT_TRUE(nx.ok()) << nx.status();
  EXPECT_EQ(nx->name, "nx-nastran");
  auto missing = ResolveCriteriaArgument("/nonexistent/criteria.json");
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.status().message().find("neither a preset"), std::string::npos);
}

TEST(CriteriaWire, SmoothOptionsCarryTheSetBothWays) {
  v1::SmoothOptions wire;
  wire.set_stage(v1::STAGE_BOTH);
  wire.mutable_criteria()->set_preset("lsdyna-crash");
  auto options = FromProto(wire);
  ASSERT_TRUE(options.ok()) << options.status();
  ASSERT_TRUE(options->local.criteria.has_value());
  EXPECT_EQ(options->local.criteria->name, "lsdyna-crash");
  EXPECT_TRUE(options->local.constraints.empty());  // the set brings its own bounds
  v1::SmoothOptions back;
  ToProto(*options, &back);
  EXPECT_TRUE(back.criteria().preset().empty());
  EXPECT_EQ(back.criteria().name(), "lsdyna-crash");
  auto again = FromProto(back);
  ASSERT_TRUE(again.ok()) << again.status();
  ASSERT_EQ(again->local.criteria->criteria.size(), options->local.criteria->criteria.size());
  for (size_t i = 0; i < again->local.criteria->criteria.size(); ++i) {
    const auto& a = again->local.criteria->criteria[i];
    const auto& b = options->local.criteria->criteria[i];
    EXPECT_EQ(a.metric, b.metric);
    EXPECT_EQ(a.fail, b.fail);
    EXPECT_EQ(a.good, b.good);
    EXPECT_EQ(a.weight, b.weight);
    EXPECT_EQ(a.elements, b.elements);
  }
  // Explicit constraints stay with a set.
  v1::SmoothOptions with_constraint = back;
  v1::MetricBound* c = with_constraint.add_constraints();
  c->set_metric("min_angle");
  c->set_comparison(v1::MetricBound::COMPARISON_GREATER);
  c->set_value(20.0);
  auto kept = FromProto(with_constraint);
  ASSERT_TRUE(kept.ok()) << kept.status();
  EXPECT_EQ(kept->local.constraints.size(), 1u);
  // A bad criterion is refused by FromProto.
  v1::SmoothOptions bad;
  bad.mutable_criteria()->add_criteria()->set_metric("taper");
  auto refused = FromProto(bad);
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.status().message().find("'fail'"), std::string::npos);
  // No set: none in the core options, none on the wire.
  auto plain = FromProto(v1::SmoothOptions());
  ASSERT_TRUE(plain.ok());
  EXPECT_FALSE(plain->local.criteria.has_value());
  EXPECT_EQ(plain->local.constraints.size(), 2u);
  v1::SmoothOptions plain_back;
  ToProto(*plain, &plain_back);
  EXPECT_FALSE(plain_back.has_criteria());
}

TEST(CriteriaWire, ReportAndProgressHoldTheCounts) {
  auto set = quality::CriteriaPreset("nx-nastran");
  ASSERT_TRUE(set.ok());
  CriteriaResult result;
  result.before.failing.assign(set->criteria.size(), 3);
  result.after.failing.assign(set->criteria.size(), 1);
  result.before.failing_any = 5;
  result.after.failing_any = 2;
  result.before.quality_index = 0.75;
  result.after.quality_index = 0.25;
  v1::CriteriaReport report;
  ToProto(*set, result, &report);
  EXPECT_EQ(report.name(), "nx-nastran");
  ASSERT_EQ(report.criteria_size(), static_cast<int>(set->criteria.size()));
  EXPECT_EQ(report.criteria(0).criterion().metric(), "taper");
  EXPECT_EQ(report.criteria(0).failing_before(), 3);
  EXPECT_EQ(report.criteria(0).failing_after(), 1);
  EXPECT_EQ(report.failing_any_before(), 5);
  EXPECT_EQ(report.failing_any_after(), 2);
  EXPECT_EQ(report.quality_index_after(), 0.25);
  ProgressEvent ev;
  ev.criteria_failing = {4, 0, 2};
  ev.quality_index = 0.5;
  v1::Progress p;
  ToProto(ev, &p);
  ASSERT_EQ(p.criteria_failing_size(), 3);
  EXPECT_EQ(p.criteria_failing(2), 2);
  EXPECT_EQ(p.quality_index(), 0.5);
}

}  // namespace
}  // namespace shellsmooth
