// Reference normals from the facets (docs/metrics.md §2 n_ref): the right facets are averaged, the
// closest facet is the fallback, the grid agrees with a brute-force scan, errors name the
// element and face.
#include "core/quality/reference_normals.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include <Eigen/Geometry>

#include "core/brep/brep.h"
#include "core/mesh/shell_mesh.h"
#include "tests/quality/quality_test_util.h"

namespace shellsmooth::quality {
namespace {

using testing::AddElement;
using testing::AddFace;
using testing::GridFacets;
using testing::Triangle;
using ::testing::HasSubstr;

double Flat(double, double) { return 0.0; }

// Distance from p to a triangle, computed independently of the library: the plane distance when
// the projection falls inside, else the nearest of the three edges (segments).
double SegmentDistance(const Vec3& p, const Vec3& a, const Vec3& b) {
  const Vec3 ab = b - a;
  const double t = std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
  return (p - (a + t * ab)).norm();
}
double TriangleDistance(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 n = (b - a).cross(c - a).normalized();
  const Vec3 q = p - n.dot(p - a) * n;
  const bool inside = n.dot((b - a).cross(q - a)) >= 0 && n.dot((c - b).cross(q - b)) >= 0 &&
                      n.dot((a - c).cross(q - c)) >= 0;
  if (inside) return std::abs(n.dot(p - a));
  return std::min({SegmentDistance(p, a, b), SegmentDistance(p, b, c), SegmentDistance(p, c, a)});
}

// Checks `got` against the definition, by brute force over all facets of the face: the
// normalised sum of (p1−p0)×(p2−p0) over facets with centroid within r, else the normal of a
// facet at the smallest distance (any of them when several tie within 1e-9).
void ExpectDefinition(const Brep& brep, int face_index, const Vec3& c, double r,
                      const Vec3& got) {
  const BrepFace& face = brep.faces[face_index];
  Vec3 sum = Vec3::Zero();
  bool any = false;
  std::vector<double> dist(face.facets.size());
  std::vector<Vec3> normal(face.facets.size());
  double best = std::numeric_limits<double>::max();
  for (size_t f = 0; f < face.facets.size(); ++f) {
    const Vec3& a = brep.points[face.facets[f][0]];
    const Vec3& b = brep.points[face.facets[f][1]];
    const Vec3& d = brep.points[face.facets[f][2]];
    if ((((a + b + d) / 3.0) - c).norm() <= r) {
      sum += (b - a).cross(d - a);
      any = true;
    }
    normal[f] = (b - a).cross(d - a).normalized();
    dist[f] = TriangleDistance(c, a, b, d);
    best = std::min(best, dist[f]);
  }
  if (any && sum.norm() > 0.0) {
    EXPECT_NEAR((got - sum.normalized()).norm(), 0.0, 1e-12) << "mean of facets in the ball";
    return;
  }
  bool matched = false;
  for (size_t f = 0; f < face.facets.size(); ++f) {
    if (dist[f] <= best + 1e-9 && (got - normal[f]).norm() <= 1e-12) matched = true;
  }
  EXPECT_TRUE(matched) << "not the normal of a closest facet (distance " << best << ")";
}

TEST(PointTriangleDistance, Regions) {
  const Vec3 a(0, 0, 0), b(2, 0, 0), c(0, 2, 0);
  EXPECT_NEAR(PointTriangleDistanceSquared(Vec3(0.5, 0.5, 3), a, b, c), 9.0, 1e-14);  // face
  EXPECT_NEAR(PointTriangleDistanceSquared(Vec3(-1, -1, 0), a, b, c), 2.0, 1e-14);   // vertex a
  EXPECT_NEAR(PointTriangleDistanceSquared(Vec3(3, -1, 0), a, b, c), 2.0, 1e-14);    // vertex b
  EXPECT_NEAR(PointTriangleDistanceSquared(Vec3(1, -2, 1), a, b, c), 5.0, 1e-14);    // edge ab
  EXPECT_NEAR(PointTriangleDistanceSquared(Vec3(-3, 1, 0), a, b, c), 9.0, 1e-14);    // edge ac
  EXPECT_NEAR(PointTriangleDistanceSquared(Vec3(2, 2, 0), a, b, c), 2.0, 1e-14);     // edge bc
  EXPECT_NEAR(PointTriangleDistanceSquared(Vec3(0, 5, 0), a, b, c), 9.0, 1e-14);     // vertex c
}

TEST(ElementBall, CentroidAndLargestCornerDistance) {
  const std::vector<Vec3> square = {{0, 0, 0}, {2, 0, 0}, {2, 2, 0}, {0, 2, 0}};
  const ElementBall b = ElementBallOf(Corners(square.data(), 4));
  EXPECT_NEAR((b.centre - Vec3(1, 1, 0)).norm(), 0.0, 1e-15);
  EXPECT_NEAR(b.radius, std::sqrt(2.0), 1e-15);  // the square's circumradius
  const std::vector<Vec3> tri = {{0, 0, 0}, {3, 0, 0}, {0, 3, 0}};
  const ElementBall t = ElementBallOf(Corners(tri.data(), 3));
  EXPECT_NEAR((t.centre - Vec3(1, 1, 0)).norm(), 0.0, 1e-15);
  EXPECT_NEAR(t.radius, std::sqrt(5.0), 1e-15);
}

TEST(FacetGrid, AreaWeightedMeanOfFacetsWithinRadius) {
  Brep brep;
  // Two facets near the origin with different normals and areas, one big facet far away whose
  // normal would dominate if it were included.
  const Triangle flat = {Vec3(-1, -1, 0), Vec3(1, -1, 0), Vec3(0, 1, 0)};       // area 2, +z
  const Triangle tilted = {Vec3(0, 0, 0.2), Vec3(1, 0, 1.2), Vec3(0, 1, 0.2)};  // area ~0.71
  const Triangle far = {Vec3(50, 0, 0), Vec3(50, 40, 0), Vec3(90, 0, 0)};       // -z, area 800
  AddFace(brep, 5, {flat, tilted, far});
  absl::StatusOr<FacetGrid> grid = FacetGrid::Build(brep, 0, 1.0);
  ASSERT_TRUE(grid.ok()) << grid.status();
  EXPECT_EQ(grid->NumFacets(), 3);
  const Vec3 expected =
      ((flat[1] - flat[0]).cross(flat[2] - flat[0]) +
       (tilted[1] - tilted[0]).cross(tilted[2] - tilted[0]))
          .normalized();
  const Vec3 n = grid->ReferenceNormal(Vec3(0, 0, 0), 1.5);
  EXPECT_NEAR((n - expected).norm(), 0.0, 1e-14);
  EXPECT_GT(n.z(), 0.5);
  // A ball holding only the flat facet's centroid (0, -1/3, 0).
  const Vec3 only_flat = grid->ReferenceNormal(Vec3(0, -0.6, 0), 0.3);
  EXPECT_NEAR((only_flat - Vec3(0, 0, 1)).norm(), 0.0, 1e-15);
  // A ball around the far facet only.
  EXPECT_NEAR((grid->ReferenceNormal(Vec3(63, 13, 0), 2.0) - Vec3(0, 0, -1)).norm(), 0.0, 1e-15);
}

TEST(FacetGrid, ClosestFacetWhenNoCentroidWithinRadius) {
  Brep brep;
  const Triangle a = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0)};   // +z, centroid (1/3,1/3)
  const Triangle b = {Vec3(5, 0, 0), Vec3(5, 1, 0), Vec3(6, 0, 0)};   // -z, centroid (16/3,1/3)
  AddFace(brep, 2, {a, b});
  absl::StatusOr<FacetGrid> grid = FacetGrid::Build(brep, 0, 0.0);
  ASSERT_TRUE(grid.ok()) << grid.status();
  EXPECT_NEAR((grid->ReferenceNormal(Vec3(1.5, 0.3, 0), 0.01) - Vec3(0, 0, 1)).norm(), 0.0,
              1e-15);
  EXPECT_NEAR((grid->ReferenceNormal(Vec3(4.0, 0.3, 0), 0.01) - Vec3(0, 0, -1)).norm(), 0.0,
              1e-15);
  // Far outside the face's box.
  EXPECT_NEAR((grid->ReferenceNormal(Vec3(-100, 3, 7), 0.5) - Vec3(0, 0, 1)).norm(), 0.0, 1e-15);
}

void CompareWithBruteForce(const Brep& brep, double cell_size, const Vec3& lo, const Vec3& hi,
                           int queries, unsigned seed) {
  absl::StatusOr<FacetGrid> grid = FacetGrid::Build(brep, 0, cell_size);
  ASSERT_TRUE(grid.ok()) << grid.status();
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int q = 0; q < queries; ++q) {
    const Vec3 c(lo.x() + unit(rng) * (hi.x() - lo.x()), lo.y() + unit(rng) * (hi.y() - lo.y()),
                 lo.z() + unit(rng) * (hi.z() - lo.z()));
    const double r = std::pow(10.0, -3.0 + 3.5 * unit(rng));  // 1e-3 .. 3
    SCOPED_TRACE(::testing::Message() << "query " << q << " at " << c.transpose() << " radius "
                                      << r << " cell " << grid->CellSize());
    ExpectDefinition(brep, 0, c, r, grid->ReferenceNormal(c, r));
  }
}

TEST(FacetGrid, MatchesBruteForceOnWavySurface) {
  Brep brep;
  AddFace(brep, 1, GridFacets(0, 0, 10, 60, [](double x, double y) {
            return std::sin(x) * std::cos(0.7 * y);
          }));
  for (double cell : {0.0, 0.3, 2.0, 50.0}) {
    SCOPED_TRACE(cell);
    CompareWithBruteForce(brep, cell, Vec3(-2, -2, -2), Vec3(12, 12, 2), 400, 17);
  }
}

TEST(FacetGrid, MatchesBruteForceOnSparseGrid) {
  // Two small clusters far apart: the grid is far too big to be dense (hash-map cells).
  Brep brep;
  std::vector<Triangle> facets = GridFacets(0, 0, 1, 10, Flat);
  for (const Triangle& t : GridFacets(0, 0, 1, 10, Flat, /*flip=*/true)) {
    facets.push_back({t[0] + Vec3(1e4, 1e4, 1e4), t[1] + Vec3(1e4, 1e4, 1e4),
                      t[2] + Vec3(1e4, 1e4, 1e4)});
  }
  AddFace(brep, 1, facets);
  CompareWithBruteForce(brep, 0.0, Vec3(-0.5, -0.5, -0.5), Vec3(1.5, 1.5, 0.5), 200, 3);
  CompareWithBruteForce(brep, 0.0, Vec3(1e4 - 0.5, 1e4 - 0.5, 1e4 - 0.5),
                        Vec3(1e4 + 1.5, 1e4 + 1.5, 1e4 + 0.5), 200, 4);
  CompareWithBruteForce(brep, 0.0, Vec3(0, 0, 0), Vec3(1e4, 1e4, 1e4), 50, 5);  // in between
}

TEST(FacetGrid, BuildErrorsNameTheFace) {
  Brep brep;
  AddFace(brep, 12, {});
  absl::StatusOr<FacetGrid> empty = FacetGrid::Build(brep, 0, 1.0);
  ASSERT_FALSE(empty.ok());
  EXPECT_THAT(empty.status().message(), HasSubstr("face 12"));
  EXPECT_FALSE(FacetGrid::Build(brep, 3, 1.0).ok());
  Brep bad;
  AddFace(bad, 4, {{Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0)}});
  bad.faces[0].facets[0][2] = 99;
  absl::StatusOr<FacetGrid> out_of_range = FacetGrid::Build(bad, 0, 1.0);
  ASSERT_FALSE(out_of_range.ok());
  EXPECT_THAT(out_of_range.status().message(), HasSubstr("face 4"));
  EXPECT_THAT(out_of_range.status().message(), HasSubstr("99"));
}

TEST(ComputeReferenceNormals, PerElementFromItsOwnFace) {
  Brep brep;
  // Face 1: z = 0, normal +z. Face 2: z = 0 too but oriented -z: the element's face decides.
  AddFace(brep, 1, GridFacets(0, 0, 10, 20, Flat));
  AddFace(brep, 2, GridFacets(0, 0, 10, 20, Flat, /*flip=*/true));
  // Face 3: a tent, facets within the ball of an element at the ridge average to +z-ish tilt.
  AddFace(brep, 3, GridFacets(20, 0, 10, 40, [](double x, double) { return 0.5 * x; }));
  ShellMesh mesh;
  const std::vector<Vec3> quad = {{2, 2, 0}, {3, 2, 0}, {3, 3, 0}, {2, 3, 0}};
  AddElement(mesh, 1001, 1, quad);
  AddElement(mesh, 1002, 2, quad);
  AddElement(mesh, 1003, 3, {{24, 4, 12}, {25, 4, 12.5}, {25, 5, 12.5}});
  absl::StatusOr<std::vector<Vec3>> normals = ComputeReferenceNormals(mesh, brep);
  ASSERT_TRUE(normals.ok()) << normals.status();
  ASSERT_EQ(normals->size(), 3u);
  EXPECT_NEAR(((*normals)[0] - Vec3(0, 0, 1)).norm(), 0.0, 1e-14);
  EXPECT_NEAR(((*normals)[1] - Vec3(0, 0, -1)).norm(), 0.0, 1e-14);
  EXPECT_NEAR(((*normals)[2] - Vec3(-0.5, 0, 1).normalized()).norm(), 0.0, 1e-12);
}

TEST(ComputeReferenceNormals, UnknownFaceTagNamesElementAndFace) {
  Brep brep;
  AddFace(brep, 1, GridFacets(0, 0, 1, 2, Flat));
  ShellMesh mesh;
  AddElement(mesh, 41, 1, {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}});
  AddElement(mesh, 42, 99, {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}});
  absl::StatusOr<std::vector<Vec3>> normals = ComputeReferenceNormals(mesh, brep);
  ASSERT_FALSE(normals.ok());
  EXPECT_EQ(normals.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(normals.status().message(), HasSubstr("element 42"));
  EXPECT_THAT(normals.status().message(), HasSubstr("face tag 99"));
}

TEST(ComputeReferenceNormals, FaceWithoutFacetsNamesElement) {
  Brep brep;
  AddFace(brep, 8, {});
  ShellMesh mesh;
  AddElement(mesh, 7, 8, {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}});
  absl::StatusOr<std::vector<Vec3>> normals = ComputeReferenceNormals(mesh, brep);
  ASSERT_FALSE(normals.ok());
  EXPECT_THAT(normals.status().message(), HasSubstr("element 7"));
  EXPECT_THAT(normals.status().message(), HasSubstr("face 8"));
}


// The index built for one set of positions gives, for moved positions of the same mesh, exactly
// what a fresh computation gives, to rounding (grid cell sizes only affect speed and the order of
// the normal sum); a mesh with other
// elements is refused.
TEST(ReferenceNormalIndex, ReusedForMovedPositionsAndRefusesAnotherMesh) {
  Brep brep;
  AddFace(brep, 3, GridFacets(0, 0, 10, 40, [](double x, double y) {
            return 0.3 * std::sin(x) + 0.2 * std::cos(1.3 * y);
          }));
  ShellMesh mesh;
  for (int i = 0; i < 6; ++i) {
    const double x = 1.0 + 1.3 * i;
    AddElement(mesh, 100 + i, 3, {{x, 1, 0}, {x + 1, 1, 0}, {x + 1, 2, 0}, {x, 2, 0}});
  }
  absl::StatusOr<ReferenceNormalIndex> index = ReferenceNormalIndex::Build(mesh, brep);
  ASSERT_TRUE(index.ok()) << index.status();
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> jitter(-0.4, 0.4);
  for (Vec3& p : mesh.xyz) p += Vec3(jitter(rng), 2.0 * jitter(rng), 0.0);  // moved, grown
  absl::StatusOr<std::vector<Vec3>> reused = index->Compute(mesh);
  absl::StatusOr<std::vector<Vec3>> fresh = ComputeReferenceNormals(mesh, brep);
  ASSERT_TRUE(reused.ok()) << reused.status();
  ASSERT_TRUE(fresh.ok()) << fresh.status();
  ASSERT_EQ(reused->size(), fresh->size());
  for (size_t e = 0; e < fresh->size(); ++e) {
    // Equal up to the summation order (the grid cell size decides the order facets are visited).
    EXPECT_NEAR(((*reused)[e] - (*fresh)[e]).norm(), 0.0, 1e-14) << "element " << e;
  }

  ShellMesh other = mesh;
  AddElement(other, 200, 3, {{1, 5, 0}, {2, 5, 0}, {2, 6, 0}});
  absl::StatusOr<std::vector<Vec3>> refused = index->Compute(other);
  ASSERT_FALSE(refused.ok());
  EXPECT_THAT(refused.status().message(), HasSubstr("built for 6 elements, the mesh has 7"));
}

}  // namespace
}  // namespace shellsmooth::quality
