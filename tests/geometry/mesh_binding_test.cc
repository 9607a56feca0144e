// Prepared geometry + mesh binding on every bundled case: all faces
// bijective, every node on its entity, uv → xyz → uv round trips, seam sides chosen so that
// every element is counter-clockwise in uv.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>

#include "core/geometry/mesh_binding.h"
#include "core/geometry/prepared_geometry.h"
#include "core/io/mesh_files.h"
#include "tests/common/case_loading.h"
#include "tests/common/test_data.h"

namespace shellsmooth {
namespace {

double SignedArea(const std::array<Vec2, 4>& p, int n) {
  double a = 0.0;
  for (int i = 0; i < n; ++i) {
    const Vec2& u = p[i];
    const Vec2& v = p[(i + 1) % n];
    a += u.x() * v.y() - v.x() * u.y();
  }
  return 0.5 * a;
}

using Loaded = testing::LoadedCase;

Loaded Load(const std::filesystem::path& dir) {
  absl::StatusOr<Loaded> loaded = testing::LoadCase(dir);
  EXPECT_TRUE(loaded.ok()) << loaded.status();
  return loaded.ok() ? *std::move(loaded) : Loaded{};
}

class BindingOnCase : public ::testing::TestWithParam<std::string> {};

TEST_P(BindingOnCase, NodesElementsAndUvAreConsistent) {
  SHELLSMOOTH_REQUIRE_CASE(dir, GetParam());
  Loaded c = Load(dir);
  const PreparedGeometry& g = *c.geometry;
  for (const auto& param : g.params) {
    ASSERT_TRUE(param.has_value());
    EXPECT_TRUE(param->quality.bijective) << "face " << param->face_tag;
  }
  auto binding = MeshBinding::Bind(c.mesh, c.geometry);
  ASSERT_TRUE(binding.ok()) << binding.status();
  const double tol = 1e-9 * g.diagonal;

  // Every node's located point is the node.
  for (int32_t v = 0; v < c.mesh.NumNodes(); ++v) {
    ASSERT_LE((binding->PointOf(v) - c.mesh.xyz[v]).norm(), 1e-7 * g.diagonal)
        << "node " << c.mesh.node_tags[v];
  }

  int64_t checked = 0, two_sided = 0, boundary_only = 0, flat_boundary_only = 0;
  for (const FaceMeshPatch& patch : binding->patches()) {
    if (patch.elements.empty()) continue;
    const FaceParametrization& param = *g.params[patch.face];
    const UvLocator& locator = *g.uv_locators[patch.face];
    const BrepFace& face = g.brep.faces[patch.face];
    // Every element with a node inside the face is counter-clockwise in uv with the chosen
    // seam sides. An element whose corners all lie on the face's boundary can be flat in uv
    // (e.g. a triangle across a B-rep vertex where the boundary turns less than the corner
    // angle, so the vertex sits on a straight polygon side); the face smoother never moves it.
    for (size_t k = 0; k < patch.elements.size(); ++k) {
      const auto& corners = patch.corners[k];
      const int n = corners[3] >= 0 ? 4 : 3;
      std::array<Vec2, 4> uv;
      bool has_interior = false;
      for (int i = 0; i < n; ++i) {
        const PatchNode& pn = patch.nodes[corners[i]];
        const NodeUv nuv = binding->UvOnFace(pn.node, patch.face);
        uv[i] = nuv.uv[pn.side];
        has_interior = has_interior || !patch.fixed[corners[i]];
      }
      const double area = SignedArea(uv, n);
      if (has_interior) {
        EXPECT_GT(area, 0.0) << "element " << c.mesh.element_tags[patch.elements[k]]
                             << " on face " << face.tag << " is not counter-clockwise in uv";
      } else {
        ++boundary_only;
        if (area <= 0.0) ++flat_boundary_only;
      }
    }
    // uv → xyz → uv round trip for every patch node (both sides on seams).
    for (const PatchNode& pn : patch.nodes) {
      const NodeUv nuv = binding->UvOnFace(pn.node, patch.face);
      two_sided += nuv.two_sided ? 1 : 0;
      for (int side = 0; side < (nuv.two_sided ? 2 : 1); ++side) {
        const UvPoint at = locator.Locate(nuv.uv[side]);
        ASSERT_GE(at.facet, 0);
        const Vec3 bary(at.bary[0], at.bary[1], at.bary[2]);
        const Vec3 xyz = UvToXyz(param, g.brep, at.facet, bary);
        EXPECT_LE((xyz - c.mesh.xyz[pn.node]).norm(), 1e-7 * g.diagonal)
            << "node " << c.mesh.node_tags[pn.node] << " side " << side << " face " << face.tag;
        // Back to uv through the facet found: the same uv.
        const auto& f = param.facets[at.facet];
        const Vec2 uv_back =
            bary[0] * param.uv[f[0]] + bary[1] * param.uv[f[1]] + bary[2] * param.uv[f[2]];
        EXPECT_LE((uv_back - nuv.uv[side]).norm(), tol + 1e-12 * nuv.uv[side].norm());
        ++checked;
      }
    }
  }
  EXPECT_GT(checked, c.mesh.NumNodes() / 2);
  // Flat boundary-only elements are rare (26 of 48177 in casting_ribs_large).
  EXPECT_LE(flat_boundary_only, std::max<int64_t>(1, c.mesh.NumElements() / 1000));
  std::cout << GetParam() << ": " << boundary_only << " elements with all corners on the face "
            << "boundary, " << flat_boundary_only << " of them flat in uv\n";
  const bool has_seam = std::any_of(g.brep.curves.begin(), g.brep.curves.end(),
                                    [](const BrepCurve& cv) { return cv.kind == CurveKind::kSeam; });
  if (has_seam) {
    EXPECT_GT(two_sided, 0) << "seam nodes must carry two uv positions";
  }
  EXPECT_LE(binding->distance_summary().max_distance_rel, 1e-7);
}

INSTANTIATE_TEST_SUITE_P(Cases, BindingOnCase, ::testing::ValuesIn([] {
                           auto cases = testing::AllCases();
                           if (cases.empty()) cases.push_back("smoke_bent_strip");
                           return cases;
                         }()));

TEST(MeshBinding, NodeMovedOffItsCurveIsNamed) {
  const auto dir = testing::BundledSampleDir();
  Loaded c = Load(dir);
  int32_t curve_node = -1;
  for (int32_t v = 0; v < c.mesh.NumNodes(); ++v) {
    if (c.mesh.classification[v].dim == EntityDim::kCurve) {
      curve_node = v;
      break;
    }
  }
  ASSERT_GE(curve_node, 0);
  c.mesh.xyz[curve_node] += Vec3(0.0, 0.0, 0.5);
  auto binding = MeshBinding::Bind(c.mesh, c.geometry);
  ASSERT_FALSE(binding.ok());
  EXPECT_NE(binding.status().message().find(std::to_string(c.mesh.node_tags[curve_node])),
            std::string::npos)
      << binding.status();
}

TEST(MeshBinding, ElementOnUnknownFaceIsNamed) {
  Loaded c = Load(testing::BundledSampleDir());
  c.mesh.element_face[0] = 999;
  auto binding = MeshBinding::Bind(c.mesh, c.geometry);
  ASSERT_FALSE(binding.ok());
  EXPECT_NE(binding.status().message().find("999"), std::string::npos) << binding.status();
}

}  // namespace
}  // namespace shellsmooth
