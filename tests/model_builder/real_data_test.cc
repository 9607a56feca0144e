// BuildBrep / BuildShellMesh / CheckMeshAgainstBrep / ShellMeshToMsh on every real case in
// tests/data (README "Format details"), checked against each case's case.json.
#include <google/protobuf/struct.pb.h>
#include <google/protobuf/util/json_util.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <fstream>
#include <iostream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "absl/container/flat_hash_map.h"
#include "core/brep/brep_builder.h"
#include "core/io/msh_reader.h"
#include "core/io/msh_writer.h"
#include "core/mesh/mesh_builder.h"
#include "tests/common/test_data.h"
#include "tests/common/test_files.h"
#include "tests/model_builder/build_checks.h"

namespace shellsmooth {
namespace {

using google::protobuf::Struct;
using google::protobuf::Value;

Struct ReadCaseJson(const std::filesystem::path& path) {
  Struct json;
  const auto status = google::protobuf::util::JsonStringToMessage(
      ::shellsmooth::testing::ReadFileContent(path), &json);
  EXPECT_TRUE(status.ok()) << path << ": " << status.ToString();
  return json;
}

// The value at `keys` (nested objects), or a null Value when absent.
Value At(const Struct& json, std::initializer_list<std::string> keys) {
  Value value;
  *value.mutable_struct_value() = json;
  for (const std::string& key : keys) {
    if (!value.has_struct_value()) return Value();
    auto it = value.struct_value().fields().find(key);
    if (it == value.struct_value().fields().end()) return Value();
    Value next = it->second;
    value = std::move(next);
  }
  return value;
}

int64_t Count(const Struct& json, std::initializer_list<std::string> keys) {
  const Value v = At(json, keys);
  EXPECT_TRUE(v.has_number_value()) << "case.json lacks " << *std::prev(keys.end());
  return static_cast<int64_t>(v.number_value());
}

std::vector<int> SortedTags(const Struct& json, const std::string& key) {
  std::vector<int> tags;
  const Value v = At(json, {key});
  EXPECT_TRUE(v.has_list_value()) << "case.json lacks " << key;
  for (const Value& t : v.list_value().values()) tags.push_back(static_cast<int>(t.number_value()));
  std::sort(tags.begin(), tags.end());
  return tags;
}

// Arc length along `curve`'s polyline of the point closest to `x`.
double ArcParameter(const Brep& brep, const BrepCurve& curve, const Vec3& x) {
  double best = std::numeric_limits<double>::infinity(), at = 0.0, start = 0.0;
  for (size_t i = 1; i < curve.polyline.size(); ++i) {
    const Vec3& a = brep.points[curve.polyline[i - 1]];
    const Vec3& b = brep.points[curve.polyline[i]];
    const double length = (b - a).norm();
    const double t =
        length > 0.0 ? std::clamp((x - a).dot(b - a) / (length * length), 0.0, 1.0) : 0.0;
    const double d = (a + t * (b - a) - x).norm();
    if (d < best) {
      best = d;
      at = start + t * length;
    }
    start += length;
  }
  return at;
}

class RealCaseTest : public ::testing::TestWithParam<std::string> {};

TEST_P(RealCaseTest, BuildsWithCaseJsonCountsAndRoundTrips) {
  SHELLSMOOTH_REQUIRE_CASE(dir, GetParam());
  const Struct json = ReadCaseJson(dir / "case.json");
  absl::StatusOr<MshDocument> geometry_doc = ReadMshFile(testing::CaseGeometry(dir));
  ASSERT_TRUE(geometry_doc.ok()) << geometry_doc.status();
  absl::StatusOr<MshDocument> mesh_doc = ReadMshFile(testing::CaseMesh(dir));
  ASSERT_TRUE(mesh_doc.ok()) << mesh_doc.status();
  absl::StatusOr<Brep> brep = BuildBrep(*geometry_doc, testing::CaseGeometry(dir).string());
  ASSERT_TRUE(brep.ok()) << brep.status();
  absl::StatusOr<ShellMesh> mesh = BuildShellMesh(*mesh_doc, testing::CaseMesh(dir).string());
  ASSERT_TRUE(mesh.ok()) << mesh.status();

  // B-rep counts.
  EXPECT_EQ(static_cast<int64_t>(brep->faces.size()), Count(json, {"counts", "faces"}));
  EXPECT_EQ(static_cast<int64_t>(brep->curves.size()), Count(json, {"counts", "curves"}));
  EXPECT_EQ(static_cast<int64_t>(brep->vertices.size()), Count(json, {"counts", "points"}));
  std::vector<int> seams, degenerate;
  int64_t segments = 0, facets = 0;
  for (const BrepCurve& c : brep->curves) {
    if (c.kind == CurveKind::kSeam) seams.push_back(c.tag);
    if (c.kind == CurveKind::kDegenerate) degenerate.push_back(c.tag);
    if (!c.polyline.empty()) {
      segments += static_cast<int64_t>(c.polyline.size()) - 1;
      EXPECT_EQ(c.polyline.front(), brep->vertices[c.start_vertex].point) << "curve " << c.tag;
      EXPECT_EQ(c.polyline.back(), brep->vertices[c.end_vertex].point) << "curve " << c.tag;
    }
  }
  std::sort(seams.begin(), seams.end());
  std::sort(degenerate.begin(), degenerate.end());
  EXPECT_EQ(static_cast<int64_t>(seams.size()), Count(json, {"counts", "seam_curves"}));
  EXPECT_EQ(static_cast<int64_t>(degenerate.size()), Count(json, {"counts", "degenerate_curves"}));
  EXPECT_EQ(seams, SortedTags(json, "seam_curve_tags"));
  EXPECT_EQ(degenerate, SortedTags(json, "degenerate_curve_tags"));
  for (const BrepFace& f : brep->faces) facets += static_cast<int64_t>(f.facets.size());
  EXPECT_EQ(static_cast<int64_t>(brep->points.size()),
            Count(json, {"counts", "geometry", "nodes"}));
  EXPECT_EQ(facets, Count(json, {"counts", "geometry", "facets"}));
  EXPECT_EQ(segments, Count(json, {"counts", "geometry", "curve_segments"}));
  testing::ExpectLoopsChain(*brep);
  // A seam appears in exactly one loop of its face, twice, in both directions.
  for (int tag : seams) {
    const BrepCurve& c = brep->curves[brep->CurveIndex(tag)];
    int uses = 0, reversed = 0, loops_with = 0;
    for (const auto& loop : brep->faces[c.faces[0]].loops) {
      int here = 0;
      for (const CurveUse& u : loop) {
        if (u.curve != brep->CurveIndex(tag)) continue;
        ++here;
        reversed += u.reversed ? 1 : 0;
      }
      uses += here;
      loops_with += here > 0 ? 1 : 0;
    }
    EXPECT_EQ(uses, 2) << "seam " << tag;
    EXPECT_EQ(reversed, 1) << "seam " << tag;
    EXPECT_EQ(loops_with, 1) << "seam " << tag;
  }

  // Mesh counts.
  int64_t on_points = 0, on_curves = 0, on_faces = 0, quads = 0;
  for (const EntityRef& r : mesh->classification) {
    on_points += r.dim == EntityDim::kVertex;
    on_curves += r.dim == EntityDim::kCurve;
    on_faces += r.dim == EntityDim::kFace;
  }
  for (int32_t e = 0; e < mesh->NumElements(); ++e) quads += mesh->IsQuad(e);
  EXPECT_EQ(mesh->NumNodes(), Count(json, {"counts", "mesh", "nodes"}));
  EXPECT_EQ(on_points, Count(json, {"counts", "mesh", "nodes_on_points"}));
  EXPECT_EQ(on_curves, Count(json, {"counts", "mesh", "nodes_on_curves"}));
  EXPECT_EQ(on_faces, Count(json, {"counts", "mesh", "nodes_on_surfaces"}));
  EXPECT_EQ(quads, Count(json, {"counts", "mesh", "quads"}));
  EXPECT_EQ(mesh->NumElements() - quads, Count(json, {"counts", "mesh", "tris"}));
  EXPECT_EQ(static_cast<int64_t>(mesh->lines.size()),
            Count(json, {"counts", "mesh", "line_elements"}));
  EXPECT_EQ(static_cast<int64_t>(mesh->points.size()),
            Count(json, {"counts", "mesh", "point_elements"}));

  // Curve chains cover every node on a curve exactly once (as an interior node of its own
  // curve's chain); chain ends are the nodes on the curve's points, at the geometry points.
  std::vector<int> seen(mesh->NumNodes(), 0);
  const double tolerance = 1e-9 * brep->Diagonal();
  for (const CurveNodeChain& chain : mesh->curve_chains) {
    ASSERT_GE(chain.nodes.size(), 2u);
    for (size_t i = 1; i + 1 < chain.nodes.size(); ++i) {
      const int32_t n = chain.nodes[i];
      ++seen[n];
      EXPECT_EQ(mesh->classification[n], (EntityRef{EntityDim::kCurve, chain.curve_tag}));
    }
    const BrepCurve& c = brep->curves[brep->CurveIndex(chain.curve_tag)];
    ASSERT_NE(c.kind, CurveKind::kDegenerate) << "curve " << c.tag;
    EXPECT_EQ(chain.closed, c.closed) << "curve " << c.tag;
    EXPECT_LE((mesh->xyz[chain.nodes.front()] - brep->points[c.polyline.front()]).norm(), tolerance)
        << "curve " << c.tag;
    EXPECT_LE((mesh->xyz[chain.nodes.back()] - brep->points[c.polyline.back()]).norm(), tolerance)
        << "curve " << c.tag;
    // The chain runs in the direction of the geometry polyline: arc parameters increase.
    double previous = 0.0;
    for (size_t i = 1; i + 1 < chain.nodes.size(); ++i) {
      const double t = ArcParameter(*brep, c, mesh->xyz[chain.nodes[i]]);
      EXPECT_GT(t, previous - tolerance)
          << "curve " << c.tag << " node " << mesh->node_tags[chain.nodes[i]];
      previous = t;
    }
    EXPECT_EQ(mesh->classification[chain.nodes.front()].dim, EntityDim::kVertex);
    EXPECT_EQ(mesh->classification[chain.nodes.back()].dim, EntityDim::kVertex);
  }
  for (int32_t n = 0; n < mesh->NumNodes(); ++n) {
    if (mesh->classification[n].dim == EntityDim::kCurve) {
      EXPECT_EQ(seen[n], 1) << "node " << mesh->node_tags[n];
    }
  }
  EXPECT_EQ(mesh->curve_chains.size(), brep->curves.size() - degenerate.size());

  const absl::Status check = CheckMeshAgainstBrep(*mesh, *brep);
  EXPECT_TRUE(check.ok()) << check;

  // Round trip: ShellMeshToMsh gives the input's blocks; written and read back, the same mesh.
  const MshDocument out = ShellMeshToMsh(*mesh);
  testing::ExpectSameBlocks(*mesh_doc, out);
  absl::StatusOr<std::string> text = WriteMshToString(out);
  ASSERT_TRUE(text.ok()) << text.status();
  absl::StatusOr<MshDocument> reread = ReadMsh(*text, "round trip");
  ASSERT_TRUE(reread.ok()) << reread.status();
  absl::StatusOr<ShellMesh> again = BuildShellMesh(*reread, "round trip");
  ASSERT_TRUE(again.ok()) << again.status();
  testing::ExpectSameMesh(*mesh, *again);
}

INSTANTIATE_TEST_SUITE_P(SharedData, RealCaseTest,
                         ::testing::ValuesIn(::shellsmooth::testing::AllCases()),
                         [](const ::testing::TestParamInfo<std::string>& param_info) {
                           return param_info.param;
                         });
GTEST_ALLOW_UNINSTANTIATED_PARAMETERIZED_TEST(RealCaseTest);

// The case bundled in the repository builds and lives on its geometry even without
// tests/data.
TEST(BundledSampleTest, SmokeBentStripBuildsAndChecks) {
  const std::filesystem::path dir = ::shellsmooth::testing::BundledSampleDir();
  absl::StatusOr<MshDocument> geometry_doc = ReadMshFile(testing::CaseGeometry(dir));
  ASSERT_TRUE(geometry_doc.ok()) << geometry_doc.status();
  absl::StatusOr<MshDocument> mesh_doc = ReadMshFile(testing::CaseMesh(dir));
  ASSERT_TRUE(mesh_doc.ok()) << mesh_doc.status();
  absl::StatusOr<Brep> brep = BuildBrep(*geometry_doc, "geometry.msh");
  ASSERT_TRUE(brep.ok()) << brep.status();
  absl::StatusOr<ShellMesh> mesh = BuildShellMesh(*mesh_doc, "mesh.msh");
  ASSERT_TRUE(mesh.ok()) << mesh.status();
  // README: 3 faces, 10 curves, 8 points, 131 mesh nodes, 95 quads + 26 triangles.
  EXPECT_EQ(brep->faces.size(), 3u);
  EXPECT_EQ(brep->curves.size(), 10u);
  EXPECT_EQ(brep->vertices.size(), 8u);
  EXPECT_EQ(mesh->NumNodes(), 131);
  EXPECT_EQ(mesh->NumElements(), 95 + 26);
  // The fillet (surface 2) shares curves 5 and 7 with the planes (surfaces 1 and 3).
  EXPECT_EQ(brep->curves[brep->CurveIndex(5)].kind, CurveKind::kManifold);
  EXPECT_EQ(brep->curves[brep->CurveIndex(7)].kind, CurveKind::kManifold);
  EXPECT_EQ(brep->curves[brep->CurveIndex(1)].kind, CurveKind::kFree);
  EXPECT_TRUE(CheckMeshAgainstBrep(*mesh, *brep).ok());
}

// Load time of the largest case (target: load incl. parse <= 1 s).
// Printed for the report; the assertion only catches gross regressions on a shared machine.
TEST(RealDataTimingTest, CastingRibsLargeLoad) {
  SHELLSMOOTH_REQUIRE_CASE(dir, "casting_ribs_large");
  using Clock = std::chrono::steady_clock;
  auto seconds = [](Clock::time_point a, Clock::time_point b) {
    return std::chrono::duration<double>(b - a).count();
  };
  const auto t0 = Clock::now();
  absl::StatusOr<MshDocument> geometry_doc = ReadMshFile(testing::CaseGeometry(dir));
  absl::StatusOr<MshDocument> mesh_doc = ReadMshFile(testing::CaseMesh(dir));
  const auto t1 = Clock::now();
  ASSERT_TRUE(geometry_doc.ok()) << geometry_doc.status();
  ASSERT_TRUE(mesh_doc.ok()) << mesh_doc.status();
  absl::StatusOr<Brep> brep = BuildBrep(*geometry_doc, "geometry.msh");
  const auto t2 = Clock::now();
  absl::StatusOr<ShellMesh> mesh = BuildShellMesh(*mesh_doc, "mesh.msh");
  const auto t3 = Clock::now();
  ASSERT_TRUE(brep.ok()) << brep.status();
  ASSERT_TRUE(mesh.ok()) << mesh.status();
  const absl::Status check = CheckMeshAgainstBrep(*mesh, *brep);
  const auto t4 = Clock::now();
  EXPECT_TRUE(check.ok()) << check;
  std::cout << "casting_ribs_large: parse " << seconds(t0, t1) << " s, BuildBrep "
            << seconds(t1, t2) << " s, BuildShellMesh " << seconds(t2, t3)
            << " s, CheckMeshAgainstBrep " << seconds(t3, t4) << " s, total " << seconds(t0, t4)
            << " s\n";
  RecordProperty("build_brep_s", std::to_string(seconds(t1, t2)));
  RecordProperty("build_shell_mesh_s", std::to_string(seconds(t2, t3)));
  EXPECT_LT(seconds(t1, t3), 5.0);
}

}  // namespace
}  // namespace shellsmooth
