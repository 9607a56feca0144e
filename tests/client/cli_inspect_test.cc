// `shellsmooth inspect --json` (docs/report.md) on every bundled case: counts against case.json, all
// faces bijective, nodes on their entities.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "proto/convert/json.h"
#include "shellsmooth/v1/inspect.pb.h"
#include "tests/client/cli_runner.h"
#include "tests/common/test_data.h"

namespace shellsmooth::testing {
namespace {

long JsonCount(const std::string& json, const std::string& key) {
  const size_t at = json.find("\"" + key + "\":");
  if (at == std::string::npos) return -1;
  return std::stol(json.substr(json.find(':', at) + 1));
}

TEST(CliInspect, EveryCase) {
  auto cases = AllCases();
  std::vector<std::filesystem::path> dirs;
  for (const auto& name : cases) dirs.push_back(testing::CaseDir(name));
  if (dirs.empty()) dirs.push_back(BundledSampleDir());
  const auto scratch = std::filesystem::temp_directory_path() /
                       ("shellsmooth_cli_inspect_" + std::to_string(::getpid()));
  std::filesystem::create_directories(scratch);
  for (const auto& dir : dirs) {
    SCOPED_TRACE(dir.string());
    const CliResult r = RunCli("inspect --geometry '" + testing::CaseGeometry(dir).string() +
                                   "' --mesh '" + testing::CaseMesh(dir).string() + "' --json",
                               scratch);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    v1::InspectReport report;
    ASSERT_TRUE(FromJson(r.out, &report).ok()) << r.out;
    for (const char* field : {"faces", "curves", "vertices", "seam_curves", "seams_cut",
                              "free_curves", "non_manifold_curves", "faces_bijective",
                              "max_param_distortion", "max_node_distance_rel", "t_init_s"}) {
      EXPECT_NE(r.out.find(std::string("\"") + field + "\":"), std::string::npos) << field;
    }
    const std::string json = testing::ReadFileContent(dir / "case.json");
    EXPECT_EQ(report.faces(), JsonCount(json, "faces"));
    EXPECT_EQ(report.curves(), JsonCount(json, "curves"));
    EXPECT_EQ(report.vertices(), JsonCount(json, "points"));
    EXPECT_EQ(report.seam_curves(), JsonCount(json, "seam_curves"));
    EXPECT_EQ(report.seams_cut(), report.seam_curves());
    EXPECT_EQ(report.degenerate_curves(), JsonCount(json, "degenerate_curves"));
    EXPECT_EQ(report.faces_bijective(), report.faces());
    EXPECT_GE(report.max_param_distortion(), 1.0);
    EXPECT_LE(report.max_node_distance_rel(), 1e-7);  // data README guarantee
    EXPECT_GT(report.t_init_s(), 0.0);
    // Feature curves at the default angle: only two-face curves can be non-features, and only
    // curve / vertex nodes can lie on them.
    EXPECT_EQ(report.feature_angle_deg(), 30.0);
    EXPECT_LE(report.non_feature_curves(), report.manifold_curves());
    EXPECT_LE(report.non_feature_vertices(), report.vertices());
    EXPECT_LE(report.nodes_on_non_feature_curves() + report.nodes_on_non_feature_vertices(),
              report.mesh_nodes());
    EXPECT_EQ(report.nodes_on_non_feature_curves() == 0, report.non_feature_curves() == 0);
  }
  std::filesystem::remove_all(scratch);
}

TEST(CliInspect, FeatureAngleCountsGrowWithTheAngleAndAreValidated) {
  const auto dir = testing::CaseDir("linkrods_fillets");
  const auto scratch = std::filesystem::temp_directory_path() /
                       ("shellsmooth_cli_inspect_fa_" + std::to_string(::getpid()));
  std::filesystem::create_directories(scratch);
  const std::string inputs = "inspect --geometry '" + testing::CaseGeometry(dir).string() +
                             "' --mesh '" + testing::CaseMesh(dir).string() + "'";
  int previous = -1;
  for (const char* angle : {"1", "30", "90"}) {
    const CliResult r = RunCli(inputs + " --json --feature-angle " + angle, scratch);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    v1::InspectReport report;
    ASSERT_TRUE(FromJson(r.out, &report).ok()) << r.out;
    EXPECT_EQ(report.feature_angle_deg(), std::stod(angle));
    EXPECT_GE(report.non_feature_curves(), previous) << angle;
    previous = report.non_feature_curves();
  }
  EXPECT_GT(previous, 0);  // the fillets' tangent edges
  const CliResult text = RunCli(inputs + " --feature-angle 30", scratch);
  ASSERT_EQ(text.exit_code, 0) << text.err;
  EXPECT_NE(text.out.find("feature angle 30 deg: "), std::string::npos) << text.out;
  for (const char* bad : {"0", "180", "-5", "nan"}) {
    const CliResult r = RunCli(inputs + " --feature-angle " + bad, scratch);
    EXPECT_EQ(r.exit_code, 3) << bad << ": " << r.err;
    EXPECT_NE(r.err.find("--feature-angle"), std::string::npos) << bad << ": " << r.err;
  }
  std::filesystem::remove_all(scratch);
}

// A Nastran mesh (no classification) is classified by projection: `inspect` and `smooth` work
// on it, and smoothing it gives the same nodes as smoothing the .msh file (compared in the
// Nastran output, whose GRID cards carry the coordinates).
TEST(CliInspect, NastranMeshIsClassifiedByProjection) {
  const auto scratch = std::filesystem::temp_directory_path() /
                       ("shellsmooth_cli_nastran_" + std::to_string(::getpid()));
  std::filesystem::create_directories(scratch);
  const auto dir = BundledSampleDir();
  const std::string geometry = "'" + testing::CaseGeometry(dir).string() + "'";
  auto in_scratch = [&](const char* name) { return "'" + (scratch / name).string() + "'"; };
  CliResult r =
      RunCli("convert '" + testing::CaseMesh(dir).string() + "' " + in_scratch("mesh.bdf"), scratch);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = RunCli("inspect --geometry " + geometry + " --mesh " + in_scratch("mesh.bdf"), scratch);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("classified by projection"), std::string::npos) << r.out;
  r = RunCli("smooth --geometry " + geometry + " --mesh " + in_scratch("mesh.bdf") + " -o " +
                 in_scratch("from_bdf.bdf"),
             scratch);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("8 vertex, 44 curve, 79 face nodes"), std::string::npos) << r.err;
  r = RunCli("smooth -q --geometry " + geometry + " --mesh '" + testing::CaseMesh(dir).string() +
                 "' -o " + in_scratch("from_msh.bdf"),
             scratch);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // The same node coordinates (large-field GRID*: x, y in columns 41-72, z on the
  // continuation), up to the 15 digits the Nastran input kept of the .msh coordinates.
  auto grids = [](const std::string& text) {
    std::vector<double> out;
    size_t at = 0;
    while ((at = text.find("\nGRID*", at)) != std::string::npos) {
      const size_t next = text.find('\n', at + 1);
      out.push_back(std::stod(text.substr(at + 41, 16)));
      out.push_back(std::stod(text.substr(at + 57, 16)));
      out.push_back(std::stod(text.substr(next + 9, 16)));
      at = next;
    }
    return out;
  };
  const std::vector<double> a = grids(testing::ReadFileContent(scratch / "from_bdf.bdf"));
  const std::vector<double> b = grids(testing::ReadFileContent(scratch / "from_msh.bdf"));
  const std::vector<double> in = grids(testing::ReadFileContent(scratch / "mesh.bdf"));
  ASSERT_EQ(a.size(), 3u * 131u);
  ASSERT_EQ(b.size(), a.size());
  ASSERT_EQ(in.size(), a.size());
  double worst = 0.0, moved = 0.0;
  for (size_t k = 0; k < a.size(); ++k) {
    worst = std::max(worst, std::abs(a[k] - b[k]));
    moved = std::max(moved, std::abs(a[k] - in[k]));
  }
  EXPECT_LT(worst, 1e-9);  // the strip is ~20 units long
  EXPECT_GT(moved, 0.1);   // and the nodes did move
  std::filesystem::remove_all(scratch);
}

TEST(CliInspect, NodeOffItsEntityIsBadInput) {
  const auto scratch = std::filesystem::temp_directory_path() /
                       ("shellsmooth_cli_inspect_bad_" + std::to_string(::getpid()));
  std::filesystem::create_directories(scratch);
  // Move face node 100's coordinates 1 mm off the bent strip by rewriting its line.
  std::string mesh = testing::ReadFileContent(testing::CaseMesh(BundledSampleDir()));
  const std::string key = "\n$EndNodes";
  // The last node of the file is a face node (blocks of surfaces come last).
  const size_t end = mesh.find(key);
  const size_t line_start = mesh.rfind('\n', end - 1) + 1;
  mesh.replace(line_start, end - line_start, "0 0 500");
  const auto bad = scratch / "moved.msh";
  std::ofstream(bad) << mesh;
  const CliResult r = RunCli("inspect --geometry '" +
                                 testing::CaseGeometry(BundledSampleDir()).string() + "' --mesh '" +
                                 bad.string() + "'",
                             scratch);
  EXPECT_EQ(r.exit_code, 3) << r.err;
  EXPECT_NE(r.err.find("lies"), std::string::npos) << r.err;
  std::filesystem::remove_all(scratch);
}

}  // namespace
}  // namespace shellsmooth::testing
