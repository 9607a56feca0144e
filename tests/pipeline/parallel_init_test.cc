// The initialisation steps that run at the same time (ReadSmoothingJobFiles: geometry and mesh;
// PrepareGeometry: spatial indexes and parametrisations; SmoothMesh: binding and reference
// normals) give exactly what the same steps give one after the other, and report the error the
// serial order would.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include <unistd.h>

#include "core/geometry/prepared_geometry.h"
#include "core/io/mesh_files.h"
#include "core/param/parametrize_face.h"
#include "core/pipeline/smoothing_job.h"
#include "core/quality/quality_report.h"
#include "core/spatial/geometry_index.h"
#include "tests/common/test_data.h"

namespace shellsmooth {
namespace {

// Two small cases: one with a seam, one with holes and many faces.
class ParallelInitOnCase : public ::testing::TestWithParam<std::string> {};

TEST_P(ParallelInitOnCase, ReadPrepareBindEqualTheSerialSteps) {
  SHELLSMOOTH_REQUIRE_CASE(dir, GetParam());
  const auto geometry_file = testing::CaseGeometry(dir);
  const auto mesh_file = testing::CaseMesh(dir);

  absl::StatusOr<SmoothingJobInput> input = ReadSmoothingJobFiles(geometry_file, mesh_file);
  ASSERT_TRUE(input.ok()) << input.status();
  absl::StatusOr<Brep> brep = ReadGeometryFile(geometry_file);
  ASSERT_TRUE(brep.ok()) << brep.status();
  absl::StatusOr<ShellMesh> mesh = ReadMeshFile(mesh_file);
  ASSERT_TRUE(mesh.ok()) << mesh.status();
  ASSERT_TRUE(input->brep.has_value());
  EXPECT_EQ(input->brep->points, brep->points);
  ASSERT_EQ(input->brep->faces.size(), brep->faces.size());
  for (size_t f = 0; f < brep->faces.size(); ++f) {
    EXPECT_EQ(input->brep->faces[f].facets, brep->faces[f].facets) << "face " << f;
  }
  EXPECT_EQ(input->mesh.xyz, mesh->xyz);
  EXPECT_EQ(input->mesh.element_nodes, mesh->element_nodes);
  EXPECT_EQ(input->mesh.node_tags, mesh->node_tags);

  absl::StatusOr<std::shared_ptr<const PreparedGeometry>> prepared =
      PrepareGeometry(*std::move(input->brep));
  ASSERT_TRUE(prepared.ok()) << prepared.status();
  const PreparedGeometry& g = **prepared;

  // Parametrisations: each face on its own, bit for bit.
  for (int f = 0; f < static_cast<int>(brep->faces.size()); ++f) {
    absl::StatusOr<FaceParametrization> serial = ParametrizeFace(*brep, f, {});
    ASSERT_TRUE(serial.ok()) << serial.status();
    ASSERT_TRUE(g.params[f].has_value()) << "face " << f;
    EXPECT_EQ(g.params[f]->uv, serial->uv) << "face " << f;
    EXPECT_EQ(g.params[f]->facets, serial->facets) << "face " << f;
    ASSERT_TRUE(g.uv_locators[f].has_value()) << "face " << f;
  }
  // Indexes: the same closest points as an index built alone, at every facet centroid.
  absl::StatusOr<GeometryIndex> index = GeometryIndex::Build(*brep);
  ASSERT_TRUE(index.ok()) << index.status();
  ASSERT_EQ(g.index.NumFaces(), index->NumFaces());
  ASSERT_EQ(g.index.NumCurves(), index->NumCurves());
  for (int f = 0; f < index->NumFaces(); ++f) {
    for (const auto& facet : brep->faces[f].facets) {
      const Vec3 c = (brep->points[facet[0]] + brep->points[facet[1]] + brep->points[facet[2]]) / 3.0;
      const FacePoint a = g.index.face(f)->Closest(c);
      const FacePoint b = index->face(f)->Closest(c);
      EXPECT_EQ(a.facet, b.facet);
      EXPECT_EQ(a.point, b.point);
    }
  }
  for (int c = 0; c < index->NumCurves(); ++c) {
    if (index->curve(c) == nullptr) continue;
    for (int32_t p : brep->curves[c].polyline) {
      const CurvePoint a = g.index.curve(c)->Closest(brep->points[p]);
      const CurvePoint b = index->curve(c)->Closest(brep->points[p]);
      EXPECT_EQ(a.segment, b.segment);
      EXPECT_EQ(a.tau, b.tau);
    }
  }

  // SmoothMesh binds the nodes and computes the reference normals at once: its "before" report
  // equals the one from serially computed normals, and two runs give the same result (a race
  // would show here, and under ThreadSanitizer).
  SmoothOptions options;
  options.stage = SmoothStage::kGlobal;
  absl::StatusOr<SmoothResult> first = SmoothMesh(*mesh, *prepared, options);
  ASSERT_TRUE(first.ok()) << first.status();
  absl::StatusOr<SmoothResult> second = SmoothMesh(*mesh, *prepared, options);
  ASSERT_TRUE(second.ok()) << second.status();
  EXPECT_EQ(first->mesh.xyz, second->mesh.xyz);
  absl::StatusOr<quality::MeshQuality> serial =
      quality::EvaluateMesh(*mesh, &g.brep, options.thresholds);
  ASSERT_TRUE(serial.ok()) << serial.status();
  EXPECT_EQ(first->before.inverted, serial->report.inverted);
  ASSERT_EQ(first->before.metrics.size(), serial->report.metrics.size());
  for (size_t m = 0; m < serial->report.metrics.size(); ++m) {
    EXPECT_EQ(first->before.metrics[m].min, serial->report.metrics[m].min) << "metric " << m;
    EXPECT_EQ(first->before.metrics[m].mean, serial->report.metrics[m].mean) << "metric " << m;
    EXPECT_EQ(first->before.metrics[m].failing, serial->report.metrics[m].failing);
  }
}

INSTANTIATE_TEST_SUITE_P(Cases, ParallelInitOnCase,
                         ::testing::Values("pipe_seam", "plate_hole_annuli"));

// Both files bad: the geometry's error, as when the geometry is read first; only the mesh bad:
// the mesh's error.
TEST(ParallelInitErrors, GeometryErrorFirst) {
  const std::filesystem::path tmp =
      std::filesystem::temp_directory_path() / ("parallel_init_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(tmp);
  const std::filesystem::path bad_geometry = tmp / "bad_geometry.msh";
  const std::filesystem::path bad_mesh = tmp / "bad_mesh.msh";
  std::ofstream(bad_geometry) << "not a mesh file\n";
  std::ofstream(bad_mesh) << "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n";
  const std::filesystem::path good_geometry =
      testing::CaseGeometry(testing::BundledSampleDir());

  absl::StatusOr<SmoothingJobInput> both = ReadSmoothingJobFiles(bad_geometry, bad_mesh);
  ASSERT_FALSE(both.ok());
  EXPECT_NE(std::string(both.status().message()).find("bad_geometry.msh"), std::string::npos)
      << both.status();
  absl::StatusOr<SmoothingJobInput> mesh_only = ReadSmoothingJobFiles(good_geometry, bad_mesh);
  ASSERT_FALSE(mesh_only.ok());
  EXPECT_NE(std::string(mesh_only.status().message()).find("bad_mesh.msh"), std::string::npos)
      << mesh_only.status();
  std::filesystem::remove_all(tmp);
}

}  // namespace
}  // namespace shellsmooth
