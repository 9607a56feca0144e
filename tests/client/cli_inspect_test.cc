// `shellsmooth inspect --json` (DESIGN §12) on every shared case: counts against case.json, all
// faces bijective, nodes on their entities.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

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
  for (const auto& name : cases) dirs.push_back(SharedDataDir() / name);
  if (dirs.empty()) dirs.push_back(BundledSampleDir());
  const auto scratch = std::filesystem::temp_directory_path() /
                       ("shellsmooth_cli_inspect_" + std::to_string(::getpid()));
  std::filesystem::create_directories(scratch);
  for (const auto& dir : dirs) {
    SCOPED_TRACE(dir.string());
    const CliResult r = RunCli("inspect --geometry '" + (dir / "geometry.msh").string() +
                                   "' --mesh '" + (dir / "mesh.msh").string() + "' --json",
                               scratch);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    v1::InspectReport report;
    ASSERT_TRUE(FromJson(r.out, &report).ok()) << r.out;
    for (const char* field : {"faces", "curves", "vertices", "seam_curves", "seams_cut",
                              "free_curves", "non_manifold_curves", "faces_bijective",
                              "max_param_distortion", "max_node_distance_rel", "t_init_s"}) {
      EXPECT_NE(r.out.find(std::string("\"") + field + "\":"), std::string::npos) << field;
    }
    const std::string json = ReadAll(dir / "case.json");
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
  }
  std::filesystem::remove_all(scratch);
}

TEST(CliInspect, NodeOffItsEntityIsBadInput) {
  const auto scratch = std::filesystem::temp_directory_path() /
                       ("shellsmooth_cli_inspect_bad_" + std::to_string(::getpid()));
  std::filesystem::create_directories(scratch);
  // Move face node 100's coordinates 1 mm off the bent strip by rewriting its line.
  std::string mesh = ReadAll(BundledSampleDir() / "mesh.msh");
  const std::string key = "\n$EndNodes";
  // The last node of the file is a face node (blocks of surfaces come last).
  const size_t end = mesh.find(key);
  const size_t line_start = mesh.rfind('\n', end - 1) + 1;
  mesh.replace(line_start, end - line_start, "0 0 500");
  const auto bad = scratch / "moved.msh";
  std::ofstream(bad) << mesh;
  const CliResult r = RunCli("inspect --geometry '" +
                                 (BundledSampleDir() / "geometry.msh").string() + "' --mesh '" +
                                 bad.string() + "'",
                             scratch);
  EXPECT_EQ(r.exit_code, 3) << r.err;
  EXPECT_NE(r.err.find("lies"), std::string::npos) << r.err;
  std::filesystem::remove_all(scratch);
}

}  // namespace
}  // namespace shellsmooth::testing
