// ValidateSmoothOptions (core/pipeline/smooth_options.h): the defaults pass, each range written in
// the stage option structs is enforced with the field named, and min_edge_ratio is one value that
// both stages receive.
#include "core/pipeline/smooth_options.h"

#include <cmath>
#include <memory>
#include <string>

#include "gtest/gtest.h"

namespace shellsmooth {
namespace {

void ExpectRefused(const SmoothOptions& options, const std::string& field) {
  const absl::Status status = ValidateSmoothOptions(options);
  EXPECT_EQ(status.code(), absl::StatusCode::kInvalidArgument) << field << ": " << status;
  EXPECT_NE(status.message().find(field), std::string::npos) << status;
}

TEST(SmoothOptions, DefaultsAreValid) {
  EXPECT_TRUE(ValidateSmoothOptions(SmoothOptions{}).ok());
  EXPECT_TRUE(ValidateGlobalSmoothOptions(GlobalSmoothOptions{}).ok());
  EXPECT_TRUE(ValidateLocalSmoothOptions(LocalSmoothOptions{}).ok());
}

TEST(SmoothOptions, RangesAreEnforcedNamingTheField) {
  SmoothOptions o;
  o.global.iterations = 0;
  ExpectRefused(o, "iterations");
  o = {};
  o.global.iterations = kMaxGlobalIterations + 1;
  ExpectRefused(o, "iterations");
  o = {};
  o.local.iterations = kMaxLocalIterations + 1;
  ExpectRefused(o, "local_iterations");
  o = {};
  o.global.convergence = 1.0;
  ExpectRefused(o, "convergence");
  o = {};
  o.global.theta_max_deg = 180.5;
  ExpectRefused(o, "theta_max_deg");
  o = {};
  o.global.max_face_node_valence = -1;
  ExpectRefused(o, "max_face_node_valence");
  o = {};
  o.global.principle = {0, 0, 0, 0, 0};
  ExpectRefused(o, "principle");
  o = {};
  o.local.constraints.assign(kMaxLocalConstraints + 1, o.local.target);
  ExpectRefused(o, "constraints");
  for (double ratio : {-0.1, 1.0}) {
    o = {};
    o.min_edge_ratio = ratio;
    ExpectRefused(o, "min_edge_ratio");
  }
}

TEST(SmoothOptions, MaxMoveIsOffOrAFactorInRange) {
  SmoothOptions o;
  EXPECT_EQ(o.max_move, 0.0);  // off by default
  for (double f : {0.2, 1.0, kMaxMoveFactor}) {
    o.max_move = f;
    EXPECT_TRUE(ValidateSmoothOptions(o).ok()) << f;
  }
  for (double f : {-0.1, kMaxMoveFactor * 2, std::nan(""), HUGE_VAL}) {
    o = {};
    o.max_move = f;
    ExpectRefused(o, "max_move");
  }
  // The stages' limits are SmoothMesh's to build: setting one here is refused.
  o = {};
  o.global.move_limit = std::make_shared<const MoveLimit>();
  ExpectRefused(o, "SmoothOptions::max_move");
}

TEST(SmoothOptions, MinEdgeRatioIsOneValueForBothStages) {
  SmoothOptions o;
  o.min_edge_ratio = 0.3;
  ASSERT_TRUE(ValidateSmoothOptions(o).ok());
  EXPECT_EQ(GlobalStageOptions(o).min_edge_ratio, 0.3);
  EXPECT_EQ(LocalStageOptions(o).min_edge_ratio, 0.3);
  // The stages' own copies are not the job's option: setting one is refused, not ignored.
  o.global.min_edge_ratio = 0.5;
  ExpectRefused(o, "SmoothOptions::min_edge_ratio");
}

TEST(SmoothOptions, FixedNodesAreOneSetForBothStages) {
  SmoothOptions o;
  o.fixed_nodes = {3, 1, 4};
  ASSERT_TRUE(ValidateSmoothOptions(o).ok());
  EXPECT_EQ(GlobalStageOptions(o).fixed_nodes, o.fixed_nodes);
  EXPECT_EQ(LocalStageOptions(o).fixed_nodes, o.fixed_nodes);
  o.local.fixed_nodes = {2};
  ExpectRefused(o, "SmoothOptions::fixed_nodes");
}

}  // namespace
}  // namespace shellsmooth
