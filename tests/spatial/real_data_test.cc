// LocateMeshNodes on every bundled case: every node lies within 1e-7 of the model diagonal of
// its entity (data README: nodes were projected onto the facets, round-off only). Prints the
// index build and location timings.
#include <chrono>
#include <iostream>
#include <string>

#include "core/brep/brep_builder.h"
#include "core/io/msh_reader.h"
#include "core/mesh/mesh_builder.h"
#include "core/spatial/geometry_index.h"
#include "core/spatial/node_location.h"
#include "gtest/gtest.h"
#include "tests/common/test_data.h"

namespace shellsmooth {
namespace {

double Seconds(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

class SpatialRealDataTest : public ::testing::TestWithParam<std::string> {};

TEST_P(SpatialRealDataTest, AllNodesLieOnTheirEntities) {
  SHELLSMOOTH_REQUIRE_CASE(dir, GetParam());
  auto geometry_doc = ReadMshFile(testing::CaseGeometry(dir));
  ASSERT_TRUE(geometry_doc.ok()) << geometry_doc.status();
  auto brep = BuildBrep(*geometry_doc, "geometry.msh");
  ASSERT_TRUE(brep.ok()) << brep.status();
  auto mesh_doc = ReadMshFile(testing::CaseMesh(dir));
  ASSERT_TRUE(mesh_doc.ok()) << mesh_doc.status();
  auto mesh = BuildShellMesh(*mesh_doc, "mesh.msh");
  ASSERT_TRUE(mesh.ok()) << mesh.status();

  auto t0 = std::chrono::steady_clock::now();
  auto index = GeometryIndex::Build(*brep);
  const double build_s = Seconds(t0);
  ASSERT_TRUE(index.ok()) << index.status();
  t0 = std::chrono::steady_clock::now();
  auto locations = LocateMeshNodes(*mesh, *brep, *index);
  const double locate_s = Seconds(t0);
  ASSERT_TRUE(locations.ok()) << locations.status();
  ASSERT_EQ(static_cast<int32_t>(locations->size()), mesh->NumNodes());

  const NodeDistanceSummary s = SummariseNodeDistances(*mesh, *brep, *locations);
  EXPECT_LE(s.max_distance_rel, 1e-7) << "worst node " << s.worst_node_tag;
  int64_t facets = 0;
  for (const BrepFace& f : brep->faces) facets += static_cast<int64_t>(f.facets.size());
  for (size_t i = 0; i < locations->size(); ++i) {
    const NodeLocation& l = (*locations)[i];
    ASSERT_EQ(l.dim, mesh->classification[i].dim);
    ASSERT_GE(l.entity, 0);
    if (l.dim == EntityDim::kCurve) {
      const CurveLocator* curve = index->curve(l.entity);
      ASSERT_NE(curve, nullptr);
      ASSERT_GE(l.segment, 0);
      ASSERT_LT(l.segment, curve->NumSegments());
    } else if (l.dim == EntityDim::kFace) {
      const FaceLocator* face = index->face(l.entity);
      ASSERT_NE(face, nullptr);
      ASSERT_GE(l.facet, 0);
      ASSERT_LT(l.facet, face->NumFacets());
    }
  }
  std::cout << GetParam() << ": " << brep->faces.size() << " faces, " << facets << " facets, "
            << brep->curves.size() << " curves; index build " << build_s * 1e3 << " ms; "
            << mesh->NumNodes() << " nodes located in " << locate_s * 1e3 << " ms ("
            << locate_s * 1e6 / mesh->NumNodes() << " us/node); max distance "
            << s.max_distance << " (" << s.max_distance_rel << " of the diagonal)\n";
  RecordProperty("index_build_ms", std::to_string(build_s * 1e3));
  RecordProperty("locate_ms", std::to_string(locate_s * 1e3));
}

INSTANTIATE_TEST_SUITE_P(Cases, SpatialRealDataTest, ::testing::ValuesIn(testing::AllCases()),
                         [](const auto& test_info) { return test_info.param; });

}  // namespace
}  // namespace shellsmooth
