// Synthetic faces with known answers for ParametrizeFace / ParametrizeAllFaces and the uv <-> xyz
// helpers (core/param).
#include "core/param/parametrize_face.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <algorithm>
#include <numbers>
#include <random>

#include "core/param/boundary_polygon.h"
#include "tests/param/patch_brep.h"

namespace shellsmooth {
namespace {

using ::shellsmooth::testing::BrepFromPatch;
using ::shellsmooth::testing::GridPatch;
using ::shellsmooth::testing::GridPatchWithHoles;
using ::shellsmooth::testing::PatchSpec;
using ::shellsmooth::testing::PipeWithSeam;
using ::testing::HasSubstr;

// Every facet edge has the same length in uv as in 3D (the map is an isometry).
void ExpectIsometric(const FaceParametrization& p, const Brep& brep, double tol) {
  for (const auto& f : p.facets) {
    for (int k = 0; k < 3; ++k) {
      const int32_t a = f[static_cast<size_t>(k)], b = f[static_cast<size_t>((k + 1) % 3)];
      const double l3 = (brep.points[static_cast<size_t>(p.points[static_cast<size_t>(a)])] -
                         brep.points[static_cast<size_t>(p.points[static_cast<size_t>(b)])])
                            .norm();
      const double l2 = (p.uv[static_cast<size_t>(a)] - p.uv[static_cast<size_t>(b)]).norm();
      ASSERT_NEAR(l2, l3, tol) << "edge " << a << "-" << b;
    }
  }
}

// uv bounding box extents.
Vec2 UvExtent(const FaceParametrization& p) {
  Vec2 lo = p.uv[0], hi = p.uv[0];
  for (const Vec2& q : p.uv) {
    lo = lo.cwiseMin(q);
    hi = hi.cwiseMax(q);
  }
  return hi - lo;
}

// A 2 × 2 square in a tilted plane, interior points jittered inside the plane.
PatchSpec TiltedSquare(int n, bool jitter) {
  const Vec3 e1 = Vec3(1, 1, 0).normalized();
  const Vec3 e2 = Vec3(-1, 1, 1).normalized();
  PatchSpec spec = GridPatch(n, n, [&](double s, double t) -> Vec3 { return Vec3(5, -2, 1) + 2 * s * e1 + 2 * t * e2; });
  if (jitter) {
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> d(-0.3, 0.3);
    const double h = 2.0 / n;
    for (int j = 1; j < n; ++j) {
      for (int i = 1; i < n; ++i) {
        spec.points[static_cast<size_t>(j * (n + 1) + i)] += h * (d(rng) * e1 + d(rng) * e2);
      }
    }
  }
  return spec;
}

TEST(ParametrizeFace, PlanarSquareIsAnIsometry) {
  for (bool reverse : {false, true}) {
    PatchSpec spec = TiltedSquare(10, /*jitter=*/true);
    spec.reverse_loops = reverse;
    absl::StatusOr<Brep> brep = BrepFromPatch(spec);
    ASSERT_TRUE(brep.ok()) << brep.status();
    absl::StatusOr<FaceParametrization> p = ParametrizeFace(*brep, 0, ParamOptions{});
    ASSERT_TRUE(p.ok()) << p.status();
    EXPECT_TRUE(p->quality.bijective);
    EXPECT_EQ(p->num_corners, 4);
    EXPECT_EQ(p->num_holes, 0);
    EXPECT_EQ(p->num_seams, 0);
    EXPECT_EQ(p->bowed_sides, 0);
    EXPECT_EQ(p->facets.size(), brep->faces[0].facets.size());
    EXPECT_EQ(p->points.size(), brep->points.size());
    EXPECT_NEAR(p->quality.max_distortion, 1.0, 1e-9);
    EXPECT_NEAR(p->quality.mean_distortion, 1.0, 1e-9);
    EXPECT_NEAR(p->quality.uv_area, 4.0, 1e-9);
    EXPECT_NEAR(p->quality.xyz_area, 4.0, 1e-9);
    EXPECT_GT(p->quality.min_facet_uv_area, 0.0);
    ExpectIsometric(*p, *brep, 1e-9);
    const Vec2 ext = UvExtent(*p);
    EXPECT_NEAR(ext.x(), 2.0, 1e-12);
    EXPECT_NEAR(ext.y(), 2.0, 1e-12);
  }
}

TEST(ParametrizeFace, UniformWeightsAreBijectiveButNotIsometric) {
  absl::StatusOr<Brep> brep = BrepFromPatch(TiltedSquare(10, /*jitter=*/true));
  ASSERT_TRUE(brep.ok());
  ParamOptions options;
  options.weights = ParamWeights::kUniform;
  absl::StatusOr<FaceParametrization> p = ParametrizeFace(*brep, 0, options);
  ASSERT_TRUE(p.ok()) << p.status();
  EXPECT_TRUE(p->quality.bijective);
  EXPECT_GT(p->quality.max_distortion, 1.01);  // Tutte does not reproduce the jittered points
}

TEST(ParametrizeFace, ThinFilletKeepsItsAspectRatio) {
  // Quarter cylinder of radius 1 (arc ≈ π/2), 20 arcs long.
  const double arc = std::numbers::pi / 2;
  const double length = 20 * arc;
  PatchSpec spec = GridPatch(4, 80, [&](double s, double t) {
    return Vec3(std::cos(s * arc), std::sin(s * arc), t * length);
  });
  absl::StatusOr<Brep> brep = BrepFromPatch(spec);
  ASSERT_TRUE(brep.ok());
  absl::StatusOr<FaceParametrization> p = ParametrizeFace(*brep, 0, ParamOptions{});
  ASSERT_TRUE(p.ok()) << p.status();
  EXPECT_TRUE(p->quality.bijective);
  EXPECT_EQ(p->num_corners, 4);
  const Vec2 ext = UvExtent(*p);
  const double aspect = std::max(ext.x(), ext.y()) / std::min(ext.x(), ext.y());
  EXPECT_NEAR(aspect, 20.0, 0.03 * 20.0);
  // Developable and exactly unrolled: chord lengths across, straight rulings along.
  EXPECT_NEAR(p->quality.mean_distortion, 1.0, 1e-6);
  EXPECT_NEAR(std::max(ext.x(), ext.y()), length, 1e-9);
}

TEST(ParametrizeFace, PipeWithSeamUnrollsToCircumferenceTimesLength) {
  const double radius = 1.5, length = 4.0;
  const int nu = 32, nv = 8;
  const Brep brep = PipeWithSeam(radius, length, nu, nv);
  absl::StatusOr<FaceParametrization> p = ParametrizeFace(brep, 0, ParamOptions{});
  ASSERT_TRUE(p.ok()) << p.status();
  EXPECT_TRUE(p->quality.bijective);
  EXPECT_EQ(p->num_seams, 1);
  EXPECT_EQ(p->num_holes, 0);
  EXPECT_EQ(p->num_corners, 4);
  // The nv+1 seam points are duplicated.
  EXPECT_EQ(p->points.size(), brep.points.size() + static_cast<size_t>(nv + 1));
  const double circumference = 2 * nu * radius * std::sin(std::numbers::pi / nu);
  const Vec2 ext = UvExtent(*p);
  EXPECT_NEAR(ext.x(), circumference, 1e-9);
  EXPECT_NEAR(ext.y(), length, 1e-9);
  EXPECT_NEAR(p->quality.max_distortion, 1.0, 1e-6);
  EXPECT_NEAR(p->quality.uv_area, p->quality.xyz_area, 1e-9);
  ExpectIsometric(*p, brep, 1e-9);

  // Seam nodes: two local vertices on the same Brep point, one per side, a circumference apart.
  const int seam = 1;
  EXPECT_TRUE(p->IsSeam(seam));
  EXPECT_FALSE(p->IsSeam(0));
  for (int i = 0; i <= nv; ++i) {
    absl::StatusOr<CurveNodeVertices> v = p->CurveNode(seam, i);
    ASSERT_TRUE(v.ok()) << v.status();
    EXPECT_TRUE(v->on_seam());
    EXPECT_EQ(p->points[static_cast<size_t>(v->forward_side)],
              brep.curves[seam].polyline[static_cast<size_t>(i)]);
    EXPECT_EQ(p->points[static_cast<size_t>(v->reversed_side)],
              brep.curves[seam].polyline[static_cast<size_t>(i)]);
    const Vec2 d = p->uv[static_cast<size_t>(v->forward_side)] -
                   p->uv[static_cast<size_t>(v->reversed_side)];
    EXPECT_NEAR(std::abs(d.x()), circumference, 1e-9);
    EXPECT_NEAR(d.y(), 0.0, 1e-9);
    EXPECT_NEAR(p->uv[static_cast<size_t>(v->forward_side)].y(), length * i / nv, 1e-9);
  }
  // A non-seam curve: one vertex, both fields equal; the closed curve's ends meet.
  absl::StatusOr<CurveNodeVertices> b = p->CurveNode(0, 3);
  ASSERT_TRUE(b.ok());
  EXPECT_FALSE(b->on_seam());
  EXPECT_EQ(p->points[static_cast<size_t>(b->forward_side)], brep.curves[0].polyline[3]);
  EXPECT_EQ(p->CurveNode(7, 0).status().code(), absl::StatusCode::kNotFound);
  EXPECT_EQ(p->CurveNode(0, nu + 1).status().code(), absl::StatusCode::kOutOfRange);
  // No facet uses both copies of a seam point.
  for (const auto& f : p->facets) {
    EXPECT_NE(p->points[static_cast<size_t>(f[0])], p->points[static_cast<size_t>(f[1])]);
    EXPECT_NE(p->points[static_cast<size_t>(f[1])], p->points[static_cast<size_t>(f[2])]);
    EXPECT_NE(p->points[static_cast<size_t>(f[0])], p->points[static_cast<size_t>(f[2])]);
  }
}

TEST(ParametrizeFace, PipeWithARingListedAgainstTheFacets) {
  // A closed curve chains in either direction: the top circle listed forward (against the
  // facets) must be turned, giving the same unrolled pipe.
  Brep brep = PipeWithSeam(1.0, 2.0, 24, 6);
  brep.faces[0].loops[0][2].reversed = false;
  absl::StatusOr<FaceParametrization> p = ParametrizeFace(brep, 0, ParamOptions{});
  ASSERT_TRUE(p.ok()) << p.status();
  EXPECT_TRUE(p->quality.bijective);
  EXPECT_NEAR(p->quality.max_distortion, 1.0, 1e-6);
  EXPECT_NEAR(UvExtent(*p).y(), 2.0, 1e-9);
  // The mirrored listing of the whole loop works too.
  Brep mirrored = PipeWithSeam(1.0, 2.0, 24, 6);
  auto& loop = mirrored.faces[0].loops[0];
  std::reverse(loop.begin(), loop.end());
  for (CurveUse& use : loop) use.reversed = !use.reversed;
  p = ParametrizeFace(mirrored, 0, ParamOptions{});
  ASSERT_TRUE(p.ok()) << p.status();
  EXPECT_TRUE(p->quality.bijective);
  EXPECT_NEAR(p->quality.max_distortion, 1.0, 1e-6);
}

TEST(ParametrizeFace, AnnulusHoleIsFilledNotCut) {
  // Planar annulus r ∈ [1, 2], 48 sectors, 5 rings.
  const int nu = 48, nv = 5;
  PatchSpec spec;
  auto id = [&](int i, int j) { return static_cast<int32_t>(j * nu + (i % nu)); };
  for (int j = 0; j <= nv; ++j) {
    for (int i = 0; i < nu; ++i) {
      const double phi = 2 * std::numbers::pi * i / nu, r = 1.0 + static_cast<double>(j) / nv;
      spec.points.emplace_back(r * std::cos(phi), r * std::sin(phi), 0.0);
    }
  }
  for (int j = 0; j < nv; ++j) {
    for (int i = 0; i < nu; ++i) {
      spec.triangles.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      spec.triangles.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  }
  absl::StatusOr<Brep> brep = BrepFromPatch(spec);
  ASSERT_TRUE(brep.ok());
  ASSERT_EQ(brep->faces[0].loops.size(), 2u);
  absl::StatusOr<FaceParametrization> p = ParametrizeFace(*brep, 0, ParamOptions{});
  ASSERT_TRUE(p.ok()) << p.status();
  EXPECT_TRUE(p->quality.bijective);
  EXPECT_EQ(p->num_holes, 1);
  EXPECT_EQ(p->num_seams, 0);
  EXPECT_EQ(p->num_corners, 0);
  EXPECT_EQ(p->points.size(), spec.points.size());  // nothing duplicated: no cut
  EXPECT_EQ(p->facets.size(), spec.triangles.size());  // virtual triangles dropped
  // Local vertex of each point (no point is duplicated without a seam).
  std::vector<int32_t> local(spec.points.size(), -1);
  for (size_t v = 0; v < p->points.size(); ++v) local[static_cast<size_t>(p->points[v])] = static_cast<int32_t>(v);
  auto uv_of = [&](int32_t point) { return p->uv[static_cast<size_t>(local[static_cast<size_t>(point)])]; };
  // Outer loop on the circle of its own length; the inner loop strictly inside.
  const double outer_len = 2 * nu * 2.0 * std::sin(std::numbers::pi / nu);
  const double radius = outer_len / (2 * std::numbers::pi);
  Vec2 centre = Vec2::Zero();
  for (int i = 0; i < nu; ++i) centre += uv_of(id(i, nv)) / nu;
  for (int i = 0; i < nu; ++i) {
    EXPECT_NEAR((uv_of(id(i, nv)) - centre).norm(), radius, 1e-9);
    EXPECT_LT((uv_of(id(i, 0)) - centre).norm(), radius * 0.9);
    EXPECT_TRUE(p->on_boundary[static_cast<size_t>(local[static_cast<size_t>(id(i, 0))])]);
    EXPECT_FALSE(p->on_boundary[static_cast<size_t>(local[static_cast<size_t>(id(i, 2))])]);
  }
  // The whole hole maps inside: the uv area of the real facets is less than the disk's.
  EXPECT_LT(p->quality.uv_area, std::numbers::pi * radius * radius);
}

TEST(ParametrizeFace, PlateWithTwoHoles) {
  // 4 × 2 plate, 40 × 20 cells, two 6 × 6-cell square holes.
  PatchSpec spec = GridPatchWithHoles(
      40, 20, [](double s, double t) { return Vec3(4 * s, 2 * t, 0.1 * s * s); },
      [](int i, int j) {
        const bool in_y = j >= 7 && j < 13;
        return !(in_y && ((i >= 5 && i < 11) || (i >= 25 && i < 31)));
      });
  absl::StatusOr<Brep> brep = BrepFromPatch(spec);
  ASSERT_TRUE(brep.ok());
  ASSERT_EQ(brep->faces[0].loops.size(), 3u);
  absl::StatusOr<FaceParametrization> p = ParametrizeFace(*brep, 0, ParamOptions{});
  ASSERT_TRUE(p.ok()) << p.status();
  EXPECT_TRUE(p->quality.bijective);
  EXPECT_EQ(p->num_holes, 2);
  EXPECT_EQ(p->num_corners, 4);
  EXPECT_EQ(p->facets.size(), spec.triangles.size());
  EXPECT_LT(p->quality.mean_distortion, 1.5);
  // The facets tile the rectangle minus the two holes: total uv area below W × H.
  const Vec2 ext = UvExtent(*p);
  EXPECT_LT(p->quality.uv_area, ext.x() * ext.y());
  EXPECT_GT(p->quality.uv_area, 0.5 * ext.x() * ext.y());
}

TEST(ParametrizeFace, DiskWithoutCornersMapsToACircleOfItsLength) {
  const int nu = 40, nv = 6;
  PatchSpec spec;
  spec.points.emplace_back(0, 0, 0);
  auto id = [&](int i, int j) { return static_cast<int32_t>(1 + (j - 1) * nu + (i % nu)); };
  for (int j = 1; j <= nv; ++j) {
    for (int i = 0; i < nu; ++i) {
      const double phi = 2 * std::numbers::pi * i / nu, r = static_cast<double>(j) / nv;
      spec.points.emplace_back(r * std::cos(phi), r * std::sin(phi), 0.3 * r * r);  // a bowl
    }
  }
  for (int i = 0; i < nu; ++i) spec.triangles.push_back({0, id(i, 1), id(i + 1, 1)});
  for (int j = 1; j < nv; ++j) {
    for (int i = 0; i < nu; ++i) {
      spec.triangles.push_back({id(i, j), id(i + 1, j + 1), id(i + 1, j)});
      spec.triangles.push_back({id(i, j), id(i, j + 1), id(i + 1, j + 1)});
    }
  }
  absl::StatusOr<Brep> brep = BrepFromPatch(spec);
  ASSERT_TRUE(brep.ok()) << brep.status();
  absl::StatusOr<FaceParametrization> p = ParametrizeFace(*brep, 0, ParamOptions{});
  ASSERT_TRUE(p.ok()) << p.status();
  EXPECT_TRUE(p->quality.bijective);
  EXPECT_EQ(p->num_corners, 0);
  const Vec2 ext = UvExtent(*p);
  const double len = 2 * nu * std::sin(std::numbers::pi / nu);
  EXPECT_NEAR(ext.x(), len / std::numbers::pi, 1e-3);
  EXPECT_LT(p->quality.mean_distortion, 1.3);
}

TEST(ParametrizeFace, ManyCornersUseTheTurningAnglePolygon) {
  // Planar hexagon 3 × 2 with exterior angles 45°, 90°, 45°, 45°, 90°, 45°, fanned from (1, 1).
  PatchSpec spec;
  spec.points = {{0, 0, 0}, {2, 0, 0}, {3, 1, 0}, {2, 2, 0}, {0, 2, 0}, {-1, 1, 0}, {1, 1, 0}};
  for (int32_t i = 0; i < 6; ++i) spec.triangles.push_back({6, i, (i + 1) % 6});
  spec.vertex_points = {0, 1, 2, 3, 4, 5};
  absl::StatusOr<Brep> brep = BrepFromPatch(spec);
  ASSERT_TRUE(brep.ok());
  absl::StatusOr<FaceParametrization> p = ParametrizeFace(*brep, 0, ParamOptions{});
  ASSERT_TRUE(p.ok()) << p.status();
  EXPECT_TRUE(p->quality.bijective);
  EXPECT_EQ(p->num_corners, 6);
  // The polygon with the face's own turning angles and side lengths is the face itself.
  EXPECT_NEAR(p->quality.max_distortion, 1.0, 1e-9);
  ExpectIsometric(*p, *brep, 1e-9);

  ParamOptions circle_only;
  circle_only.choose_polygon = false;
  absl::StatusOr<FaceParametrization> q = ParametrizeFace(*brep, 0, circle_only);
  ASSERT_TRUE(q.ok()) << q.status();
  EXPECT_TRUE(q->quality.bijective);
  EXPECT_GT(q->quality.max_distortion, 1.05);  // corners on a circle distort this hexagon
}

// A side whose boundary points are joined by a dividing edge: the facet (b0, b1, b2) has all
// three vertices on the bottom side, so a straight side would give it zero uv area.
PatchSpec SquareWithDividingEdge() {
  PatchSpec spec;
  spec.points = {{0, 0, 0}, {1, -0.2, 0}, {2, 0, 0}, {2, 2, 0}, {0, 2, 0}, {1, 1, 0}};
  spec.triangles = {{0, 1, 2}, {0, 2, 5}, {2, 3, 5}, {3, 4, 5}, {4, 0, 5}};
  spec.vertex_points = {0, 2, 3, 4};
  return spec;
}

TEST(ParametrizeFace, DividingEdgeBowsItsSide) {
  absl::StatusOr<Brep> brep = BrepFromPatch(SquareWithDividingEdge());
  ASSERT_TRUE(brep.ok());
  absl::StatusOr<FaceParametrization> p = ParametrizeFace(*brep, 0, ParamOptions{});
  ASSERT_TRUE(p.ok()) << p.status();
  EXPECT_TRUE(p->quality.bijective);
  EXPECT_EQ(p->bowed_sides, 1);
  EXPECT_GT(FacetUvArea(*p, 0), 0.0);

  ParamOptions straight;
  straight.side_sagitta = 0.0;
  absl::StatusOr<FaceParametrization> bad = ParametrizeFace(*brep, 0, straight);
  EXPECT_EQ(bad.status().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_THAT(bad.status().message(), HasSubstr("face tag 1"));
  EXPECT_THAT(bad.status().message(), HasSubstr("facet 0"));
}

TEST(ParametrizeFace, DegenerateCurvesInLoopsAreSkipped) {
  absl::StatusOr<Brep> brep = BrepFromPatch(TiltedSquare(6, false));
  ASSERT_TRUE(brep.ok());
  BrepCurve degenerate;
  degenerate.tag = 99;
  degenerate.kind = CurveKind::kDegenerate;
  brep->curves.push_back(degenerate);
  auto& loop = brep->faces[0].loops[0];
  loop.insert(loop.begin() + 2, CurveUse{static_cast<int32_t>(brep->curves.size() - 1), false});
  absl::StatusOr<FaceParametrization> p = ParametrizeFace(*brep, 0, ParamOptions{});
  ASSERT_TRUE(p.ok()) << p.status();
  EXPECT_TRUE(p->quality.bijective);
  EXPECT_NEAR(p->quality.max_distortion, 1.0, 1e-9);
  EXPECT_EQ(p->CurveNode(static_cast<int>(brep->curves.size() - 1), 0).status().code(),
            absl::StatusCode::kNotFound);
}

TEST(ParametrizeFace, BadInputIsAnErrorNamingTheFace) {
  // Closed face: a tetrahedron surface has no boundary.
  PatchSpec tet;
  tet.points = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  tet.triangles = {{0, 2, 1}, {0, 1, 3}, {1, 2, 3}, {0, 3, 2}};
  absl::StatusOr<Brep> brep = BrepFromPatch(tet);
  ASSERT_TRUE(brep.ok());
  brep->faces[0].tag = 42;
  absl::StatusOr<FaceParametrization> p = ParametrizeFace(*brep, 0, ParamOptions{});
  EXPECT_EQ(p.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(p.status().message(), HasSubstr("face tag 42"));
  EXPECT_THAT(p.status().message(), HasSubstr("closed"));

  EXPECT_EQ(ParametrizeFace(*brep, 1, ParamOptions{}).status().code(),
            absl::StatusCode::kOutOfRange);

  // A loop that does not chain.
  absl::StatusOr<Brep> square = BrepFromPatch(TiltedSquare(4, false));
  ASSERT_TRUE(square.ok());
  std::swap(square->faces[0].loops[0][1], square->faces[0].loops[0][2]);
  p = ParametrizeFace(*square, 0, ParamOptions{});
  EXPECT_EQ(p.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(p.status().message(), HasSubstr("face tag 1"));

  // A facet index out of range.
  square = BrepFromPatch(TiltedSquare(4, false));
  square->faces[0].facets[3][1] = 1000;
  p = ParametrizeFace(*square, 0, ParamOptions{});
  EXPECT_EQ(p.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(p.status().message(), HasSubstr("facet 3"));
}

TEST(ParametrizeFace, LargeFaceUsesSuperLU) {
  // 60 × 60 grid on a saddle: 3481 unknowns, above superlu_min_unknowns.
  PatchSpec spec = GridPatch(60, 60, [](double s, double t) {
    return Vec3(10 * s, 10 * t, 2 * (s - 0.5) * (t - 0.5));
  });
  absl::StatusOr<Brep> brep = BrepFromPatch(spec);
  ASSERT_TRUE(brep.ok());
  ParamOptions superlu;
  absl::StatusOr<FaceParametrization> a = ParametrizeFace(*brep, 0, superlu);
  ParamOptions sparse_lu;
  sparse_lu.superlu_min_unknowns = 1 << 30;
  absl::StatusOr<FaceParametrization> b = ParametrizeFace(*brep, 0, sparse_lu);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_TRUE(a->quality.bijective);
  for (size_t v = 0; v < a->uv.size(); ++v) {
    ASSERT_NEAR((a->uv[v] - b->uv[v]).norm(), 0.0, 1e-9);
  }
  EXPECT_LT(a->quality.mean_distortion, 1.05);
}

TEST(ParametrizeAllFaces, RunsEveryFaceAndHonoursCancellation) {
  absl::StatusOr<Brep> brep = BrepFromPatch(TiltedSquare(8, true));
  ASSERT_TRUE(brep.ok());
  for (int f = 2; f <= 12; ++f) {
    BrepFace copy = brep->faces[0];
    copy.tag = f;
    brep->faces.push_back(copy);
  }
  absl::StatusOr<std::vector<FaceParametrization>> all =
      ParametrizeAllFaces(*brep, ParamOptions{});
  ASSERT_TRUE(all.ok()) << all.status();
  ASSERT_EQ(all->size(), brep->faces.size());
  for (size_t f = 0; f < all->size(); ++f) {
    EXPECT_EQ((*all)[f].face, static_cast<int>(f));
    EXPECT_EQ((*all)[f].face_tag, brep->faces[f].tag);
    EXPECT_TRUE((*all)[f].quality.bijective);
  }
  CancellationToken token;
  token.Cancel();
  EXPECT_EQ(ParametrizeAllFaces(*brep, ParamOptions{}, &token).status().code(),
            absl::StatusCode::kCancelled);
  // An error in one face is reported with its tag.
  brep->faces[5].loops.clear();
  absl::StatusOr<std::vector<FaceParametrization>> bad =
      ParametrizeAllFaces(*brep, ParamOptions{});
  EXPECT_THAT(bad.status().message(), HasSubstr("face tag 6"));
}

TEST(UvHelpers, LocateAndMapBack) {
  const Brep brep = PipeWithSeam(1.0, 2.0, 16, 4);
  absl::StatusOr<FaceParametrization> p = ParametrizeFace(brep, 0, ParamOptions{});
  ASSERT_TRUE(p.ok());
  for (int t = 0; t < static_cast<int>(p->facets.size()); ++t) {
    const auto& f = p->facets[static_cast<size_t>(t)];
    const Vec3 lambda(0.2, 0.3, 0.5);
    const Vec2 uv = lambda[0] * p->uv[static_cast<size_t>(f[0])] +
                    lambda[1] * p->uv[static_cast<size_t>(f[1])] +
                    lambda[2] * p->uv[static_cast<size_t>(f[2])];
    EXPECT_NEAR((UvBarycentric(*p, t, uv) - lambda).norm(), 0.0, 1e-12);
    std::optional<UvLocation> loc = LocateUvBruteForce(*p, uv);
    ASSERT_TRUE(loc.has_value());
    EXPECT_TRUE(loc->inside);
    EXPECT_EQ(loc->facet, t);
    Vec3 expected = Vec3::Zero();
    for (int k = 0; k < 3; ++k) {
      expected += lambda[k] * brep.points[static_cast<size_t>(
                                  p->points[static_cast<size_t>(f[static_cast<size_t>(k)])])];
    }
    EXPECT_NEAR((UvToXyz(*p, brep, loc->facet, loc->barycentric) - expected).norm(), 0.0, 1e-12);
    // On the cylinder: radius 1.
    const Vec3 x = UvToXyz(*p, brep, t, Vec3(1, 0, 0));
    EXPECT_NEAR(std::hypot(x.x(), x.y()), 1.0, 1e-12);
  }
  // Outside the domain: nearest facet, clamped coordinates on its boundary.
  std::optional<UvLocation> out = LocateUvBruteForce(*p, Vec2(-1.0, 1.0));
  ASSERT_TRUE(out.has_value());
  EXPECT_FALSE(out->inside);
  EXPECT_GE(out->barycentric.minCoeff(), 0.0);
  EXPECT_NEAR(out->barycentric.sum(), 1.0, 1e-12);
  const Vec2 nearest = out->barycentric[0] * p->uv[static_cast<size_t>(p->facets[static_cast<size_t>(out->facet)][0])] +
                       out->barycentric[1] * p->uv[static_cast<size_t>(p->facets[static_cast<size_t>(out->facet)][1])] +
                       out->barycentric[2] * p->uv[static_cast<size_t>(p->facets[static_cast<size_t>(out->facet)][2])];
  EXPECT_NEAR(nearest.x(), 0.0, 1e-12);  // the seam side u = 0
  EXPECT_NEAR(nearest.y(), 1.0, 1e-12);
}

TEST(BoundaryPolygon, ShapesAndSides) {
  EXPECT_EQ(BoundaryShapeFor(0), BoundaryShape::kCircle);
  EXPECT_EQ(BoundaryShapeFor(2), BoundaryShape::kCircle);
  EXPECT_EQ(BoundaryShapeFor(3), BoundaryShape::kInscribedPolygon);
  EXPECT_EQ(BoundaryShapeFor(4), BoundaryShape::kRectangle);
  EXPECT_EQ(BoundaryShapeFor(6), BoundaryShape::kInscribedPolygon);
  // Pentagon-ish loop of 10 unit steps, corners every 2 positions.
  std::vector<double> arc;
  for (int k = 0; k < 10; ++k) arc.push_back(k);
  const std::vector<int> corners = {0, 2, 4, 6, 8};
  EXPECT_EQ(CommonSide(0, 2, 10, corners), 0);
  EXPECT_EQ(CommonSide(9, 0, 10, corners), 4);
  EXPECT_EQ(CommonSide(1, 3, 10, corners), -1);
  std::vector<bool> bow(5, true);
  const std::vector<Vec2> uv = LayoutBoundaryPolygon(arc, 10.0, corners, bow, 0.05);
  // Strictly convex and counter-clockwise: every consecutive triple turns left.
  for (int k = 0; k < 10; ++k) {
    const Vec2 a = uv[static_cast<size_t>(k)], b = uv[static_cast<size_t>((k + 1) % 10)],
               c = uv[static_cast<size_t>((k + 2) % 10)];
    const Vec2 d1 = b - a, d2 = c - b;
    EXPECT_GT(d1.x() * d2.y() - d1.y() * d2.x(), 0.0) << k;
  }
  // Corners on the circle of circumference 10.
  for (int c : corners) {
    EXPECT_NEAR(uv[static_cast<size_t>(c)].norm(), 10.0 / (2 * std::numbers::pi), 1e-12);
  }
}

}  // namespace
}  // namespace shellsmooth
