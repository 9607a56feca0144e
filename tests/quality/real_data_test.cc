// EvaluateMesh with the geometry on the real cases of tests/data (and the smoke
// case), against the "initial_quality" block of each case.json where its definitions coincide
// with ours (data/meshgeom.py element_quality): the edge aspect ratio, the corner angles
// (theirs take the reflex side under n_ref, ours under n̂: equal while no corner is reflex),
// the count of elements with a corner angle above 150°, no inverted element. Their scaled
// Jacobian (per-corner normal = n_ref) and taper (signed areas, Q = Σt/4) differ from the
// Verdict / NX definitions on warped elements and are compared loosely only.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>

#include "core/brep/brep.h"
#include "core/brep/brep_builder.h"
#include "core/io/msh_reader.h"
#include "core/mesh/mesh_builder.h"
#include "core/mesh/shell_mesh.h"
#include "core/quality/quality_report.h"
#include "tests/common/test_data.h"
#include "tests/common/test_files.h"

namespace shellsmooth::quality {
namespace {

// The number after "key": in a JSON text (flat numeric fields of case.json only).
std::optional<double> JsonNumber(const std::string& json, const std::string& key) {
  const std::string needle = "\"" + key + "\":";
  const size_t at = json.find(needle);
  if (at == std::string::npos) return std::nullopt;
  return std::stod(json.substr(at + needle.size()));
}

void CheckCase(const std::filesystem::path& dir) {
  SCOPED_TRACE(dir.string());
  absl::StatusOr<MshDocument> geometry_doc = ReadMshFile(testing::CaseGeometry(dir));
  ASSERT_TRUE(geometry_doc.ok()) << geometry_doc.status();
  absl::StatusOr<Brep> brep = BuildBrep(*geometry_doc, "geometry.msh");
  ASSERT_TRUE(brep.ok()) << brep.status();
  absl::StatusOr<MshDocument> mesh_doc = ReadMshFile(testing::CaseMesh(dir));
  ASSERT_TRUE(mesh_doc.ok()) << mesh_doc.status();
  absl::StatusOr<ShellMesh> mesh = BuildShellMesh(*mesh_doc, "mesh.msh");
  ASSERT_TRUE(mesh.ok()) << mesh.status();

  absl::StatusOr<MeshQuality> q = EvaluateMesh(*mesh, &*brep, Thresholds());
  ASSERT_TRUE(q.ok()) << q.status();
  const QualityReport& r = q->report;
  const std::string json = testing::ReadFileContent(dir / "case.json");
  const size_t initial = json.find("\"initial_quality\"");
  ASSERT_NE(initial, std::string::npos);
  const std::string quality = json.substr(initial, json.find('}', initial) - initial);

  EXPECT_EQ(r.quads, JsonNumber(json, "quads").value_or(-1));
  EXPECT_EQ(r.triangles, JsonNumber(json, "tris").value_or(-1));
  ASSERT_TRUE(r.inverted.has_value());
  EXPECT_EQ(*r.inverted, JsonNumber(quality, "inverted_elements").value_or(-1));

  auto summary = [&r](Metric m) -> const MetricSummary& { return r.metrics[static_cast<int>(m)]; };
  // case.json rounds to 6 decimals.
  const double tol = 1e-6;
  EXPECT_NEAR(summary(Metric::kAspectRatio).max, *JsonNumber(quality, "max_edge_aspect_ratio"),
              tol * (1.0 + summary(Metric::kAspectRatio).max));
  EXPECT_NEAR(summary(Metric::kMinAngle).min, *JsonNumber(quality, "min_corner_angle_deg"), tol);
  EXPECT_NEAR(summary(Metric::kMaxAngle).max, *JsonNumber(quality, "max_corner_angle_deg"), tol);
  int above_150 = 0;
  for (const ElementMetrics& em : q->elements) above_150 += em[Metric::kMaxAngle] > 150.0;
  EXPECT_EQ(above_150, JsonNumber(quality, "elements_max_angle_above_150deg").value_or(-1));

  // Loose agreement where the definitions differ on warped elements.
  EXPECT_NEAR(summary(Metric::kScaledJacobian).min, *JsonNumber(quality, "min_scaled_jacobian"),
              0.05);
  EXPECT_NEAR(summary(Metric::kTaper).max, *JsonNumber(quality, "max_quad_taper"), 0.05);

  for (const MetricSummary& s : r.metrics) {
    EXPECT_TRUE(std::isfinite(s.min) && std::isfinite(s.max) && std::isfinite(s.mean))
        << MetricName(s.metric);
  }
}

TEST(RealData, BundledSmokeCase) { CheckCase(::shellsmooth::testing::BundledSampleDir()); }

TEST(RealData, AllSharedCases) {
  const std::vector<std::string> cases = ::shellsmooth::testing::AllCases();
  ASSERT_FALSE(cases.empty()) << "no cases under " << ::shellsmooth::testing::BundledDataDir();
  for (const std::string& name : cases) CheckCase(testing::CaseDir(name));
}

}  // namespace
}  // namespace shellsmooth::quality
