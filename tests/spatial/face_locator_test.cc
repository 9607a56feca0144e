#include "core/spatial/face_locator.h"

#include <cmath>
#include <limits>
#include <random>
#include <thread>
#include <vector>

#include "Eigen/Geometry"
#include "core/spatial/closest_point.h"
#include "gtest/gtest.h"

namespace shellsmooth {
namespace {

// A wavy n × n grid patch z = 0.3 sin(x) cos(y) over [0, 4]², two facets per cell.
struct Patch {
  std::vector<Vec3> points;
  std::vector<std::array<int32_t, 3>> facets;
};

Patch WavyPatch(int n) {
  Patch p;
  for (int j = 0; j <= n; ++j) {
    for (int i = 0; i <= n; ++i) {
      const double x = 4.0 * i / n, y = 4.0 * j / n;
      p.points.emplace_back(x, y, 0.3 * std::sin(x) * std::cos(y));
    }
  }
  const auto id = [n](int i, int j) { return j * (n + 1) + i; };
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) {
      p.facets.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      p.facets.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  }
  return p;
}

// Closest distance to the patch by brute force: each facet's distance computed
// independently as the minimum of (a) the distance to the facet's plane when the foot lies
// inside (barycentric ≥ 0), (b) the distance to each of the three edges.
double BruteForce(const Patch& p, const Vec3& x) {
  double best = std::numeric_limits<double>::infinity();
  for (const auto& f : p.facets) {
    const Vec3 &a = p.points[f[0]], &b = p.points[f[1]], &c = p.points[f[2]];
    const Vec3 n = (b - a).cross(c - a).normalized();
    const Vec3 foot = x - n * (x - a).dot(n);
    const double area = (b - a).cross(c - a).dot(n);
    const double la = (b - foot).cross(c - foot).dot(n) / area;
    const double lb = (c - foot).cross(a - foot).dot(n) / area;
    const double lc = 1 - la - lb;
    if (la >= 0 && lb >= 0 && lc >= 0) best = std::min(best, (x - foot).norm());
    for (auto [u, v] : {std::pair{&a, &b}, std::pair{&b, &c}, std::pair{&c, &a}}) {
      const Vec3 e = *v - *u;
      const double t = std::clamp((x - *u).dot(e) / e.squaredNorm(), 0.0, 1.0);
      best = std::min(best, (x - (*u + t * e)).norm());
    }
  }
  return best;
}

TEST(FaceLocatorTest, WavyPatchMatchesBruteForce) {
  const Patch patch = WavyPatch(20);
  auto loc = FaceLocator::Create(patch.points, patch.facets, 5);
  ASSERT_TRUE(loc.ok()) << loc.status();
  EXPECT_EQ(loc->NumFacets(), 800);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> uxy(-1.0, 5.0), uz(-1.0, 1.0);
  for (int q = 0; q < 3000; ++q) {
    const Vec3 x(uxy(rng), uxy(rng), uz(rng));
    const FacePoint p = loc->Closest(x);
    ASSERT_GE(p.facet, 0);
    ASSERT_LT(p.facet, 800);
    ASSERT_NEAR(p.distance, BruteForce(patch, x), 1e-12) << "query " << q;
    double sum = 0;
    for (double l : p.bary) {
      ASSERT_GE(l, 0.0);
      ASSERT_LE(l, 1.0);
      sum += l;
    }
    ASSERT_NEAR(sum, 1.0, 1e-14);
    ASSERT_NEAR((loc->PointAt(p.facet, p.bary) - p.point).norm(), 0.0, 1e-14);
    ASSERT_NEAR((x - p.point).norm(), p.distance, 1e-14);
    // A hint (right or wrong) gives the same distance.
    ASSERT_NEAR(loc->Closest(x, p.facet).distance, p.distance, 1e-15);
    ASSERT_NEAR(loc->Closest(x, (p.facet * 7 + 13) % 800).distance, p.distance, 1e-15);
  }
}

TEST(FaceLocatorTest, PointsOnTheSurfaceHaveZeroDistance) {
  const Patch patch = WavyPatch(10);
  auto loc = FaceLocator::Create(patch.points, patch.facets);
  ASSERT_TRUE(loc.ok());
  std::mt19937 rng(8);
  std::uniform_real_distribution<double> u(0, 1);
  for (int q = 0; q < 500; ++q) {
    const int f = static_cast<int>(u(rng) * 199.999);
    double a = u(rng), b = u(rng);
    if (a + b > 1) {
      a = 1 - a;
      b = 1 - b;
    }
    const std::array<double, 3> bary{1 - a - b, a, b};
    const Vec3 x = loc->PointAt(f, bary);
    const FacePoint p = loc->Closest(x);
    ASSERT_LT(p.distance, 1e-14);
  }
}

TEST(FaceLocatorTest, ConcurrentQueriesMatchSerial) {
  const Patch patch = WavyPatch(30);
  auto loc = FaceLocator::Create(patch.points, patch.facets);
  ASSERT_TRUE(loc.ok());
  std::mt19937 rng(21);
  std::uniform_real_distribution<double> uxy(-0.5, 4.5), uz(-0.5, 0.5);
  std::vector<Vec3> queries(6000);
  for (Vec3& q : queries) q = Vec3(uxy(rng), uxy(rng), uz(rng));
  std::vector<FacePoint> serial(queries.size()), parallel(queries.size());
  for (size_t i = 0; i < queries.size(); ++i) serial[i] = loc->Closest(queries[i]);
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&, t] {
      for (size_t i = t; i < queries.size(); i += 4) parallel[i] = loc->Closest(queries[i]);
    });
  }
  for (auto& th : threads) th.join();
  for (size_t i = 0; i < queries.size(); ++i) {
    ASSERT_EQ(parallel[i].facet, serial[i].facet);
    ASSERT_EQ(parallel[i].distance, serial[i].distance);
  }
}

TEST(FaceLocatorTest, TriangleRegions) {
  const Vec3 a(0, 0, 0), b(2, 0, 0), c(0, 2, 0);
  auto l = ClosestOnTriangle<3>(Vec3(0.5, 0.5, 3.0), a, b, c);  // interior
  EXPECT_NEAR(l[0], 0.5, 1e-15);
  EXPECT_NEAR(l[1], 0.25, 1e-15);
  EXPECT_NEAR(l[2], 0.25, 1e-15);
  l = ClosestOnTriangle<3>(Vec3(-1, -1, 0), a, b, c);  // vertex a
  EXPECT_EQ(l, (std::array<double, 3>{1, 0, 0}));
  l = ClosestOnTriangle<3>(Vec3(3, -1, 0), a, b, c);  // vertex b
  EXPECT_EQ(l, (std::array<double, 3>{0, 1, 0}));
  l = ClosestOnTriangle<3>(Vec3(1, -1, 1), a, b, c);  // edge ab at its middle
  EXPECT_NEAR(l[1], 0.5, 1e-15);
  EXPECT_EQ(l[2], 0.0);
  l = ClosestOnTriangle<3>(Vec3(2, 2, 0), a, b, c);  // edge bc at its middle
  EXPECT_EQ(l[0], 0.0);
  EXPECT_NEAR(l[1], 0.5, 1e-15);
  // Collinear triangle: the closest point of its edges.
  l = ClosestOnTriangle<3>(Vec3(1.5, 1, 0), a, b, Vec3(1, 0, 0));
  const Vec3 q = l[0] * a + l[1] * b + l[2] * Vec3(1, 0, 0);
  EXPECT_NEAR((q - Vec3(1.5, 0, 0)).norm(), 0.0, 1e-15);
  // Fully collapsed triangle.
  l = ClosestOnTriangle<3>(Vec3(1, 1, 1), a, a, a);
  EXPECT_NEAR(l[0] + l[1] + l[2], 1.0, 0.0);
}

TEST(FaceLocatorTest, RejectsBadInput) {
  const std::vector<Vec3> pts = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  std::vector<std::array<int32_t, 3>> facets = {{0, 1, 3}};
  auto a = FaceLocator::Create(pts, facets, 12);
  ASSERT_FALSE(a.ok());
  EXPECT_NE(a.status().message().find("face 12: facet 0 corner 2 refers to point 3"),
            std::string_view::npos)
      << a.status();
  auto b = FaceLocator::Create(pts, {}, 13);
  ASSERT_FALSE(b.ok());
  EXPECT_NE(b.status().message().find("face 13 has no facets"), std::string_view::npos);
  std::vector<Vec3> bad = pts;
  bad[1].y() = std::numeric_limits<double>::infinity();
  facets = {{0, 1, 2}};
  auto c = FaceLocator::Create(bad, facets, 14);
  ASSERT_FALSE(c.ok());
  EXPECT_NE(c.status().message().find("non-finite"), std::string_view::npos);
}

}  // namespace
}  // namespace shellsmooth
