#include "core/spatial/uv_locator.h"

#include <cmath>
#include <limits>
#include <random>
#include <span>
#include <thread>
#include <vector>

#include "core/spatial/closest_point.h"
#include "gtest/gtest.h"

namespace shellsmooth {
namespace {

// Jittered n × n grid over [0, 1]², two triangles per cell; `flip` reverses every triangle.
std::vector<std::array<Vec2, 3>> JitteredGrid(int n, bool flip, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> jitter(-0.3 / n, 0.3 / n);
  std::vector<Vec2> p;
  for (int j = 0; j <= n; ++j) {
    for (int i = 0; i <= n; ++i) {
      Vec2 q(double(i) / n, double(j) / n);
      if (i > 0 && i < n) q.x() += jitter(rng);
      if (j > 0 && j < n) q.y() += jitter(rng);
      p.push_back(q);
    }
  }
  const auto id = [n](int i, int j) { return j * (n + 1) + i; };
  std::vector<std::array<Vec2, 3>> tris;
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) {
      std::array<Vec2, 3> t1{p[id(i, j)], p[id(i + 1, j)], p[id(i + 1, j + 1)]};
      std::array<Vec2, 3> t2{p[id(i, j)], p[id(i + 1, j + 1)], p[id(i, j + 1)]};
      if (flip) {
        std::swap(t1[1], t1[2]);
        std::swap(t2[1], t2[2]);
      }
      tris.push_back(t1);
      tris.push_back(t2);
    }
  }
  return tris;
}

double Cross(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }

// Brute force: does facet t contain uv (signed areas, independent of the locator)?
bool Contains(const std::array<Vec2, 3>& t, const Vec2& uv, double eps) {
  const double area = Cross(t[1] - t[0], t[2] - t[0]);
  const double la = Cross(t[1] - uv, t[2] - uv) / area;
  const double lb = Cross(t[2] - uv, t[0] - uv) / area;
  return la >= -eps && lb >= -eps && 1 - la - lb >= -eps;
}

double BruteForceDistance(const std::vector<std::array<Vec2, 3>>& tris, const Vec2& uv) {
  double best = std::numeric_limits<double>::infinity();
  for (const auto& t : tris) {
    if (Contains(t, uv, 0.0)) return 0.0;
    for (int i = 0; i < 3; ++i) {
      const Vec2 a = t[i], e = t[(i + 1) % 3] - t[i];
      const double s = std::clamp((uv - a).dot(e) / e.squaredNorm(), 0.0, 1.0);
      best = std::min(best, (uv - (a + s * e)).norm());
    }
  }
  return best;
}

Vec2 Interpolate(const std::array<Vec2, 3>& t, const std::array<double, 3>& l) {
  return l[0] * t[0] + l[1] * t[1] + l[2] * t[2];
}

class UvLocatorTest : public ::testing::TestWithParam<bool> {};

TEST_P(UvLocatorTest, InsidePointsMatchBruteForce) {
  const auto tris = JitteredGrid(30, GetParam(), 11);
  auto loc = UvLocator::Create(tris, 4);
  ASSERT_TRUE(loc.ok()) << loc.status();
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int q = 0; q < 5000; ++q) {
    const Vec2 uv(u(rng), u(rng));
    const UvPoint p = loc->Locate(uv);
    ASSERT_TRUE(p.inside) << "query " << q;
    ASSERT_EQ(p.distance, 0.0);
    ASSERT_TRUE(Contains(tris[p.facet], uv, 1e-12));
    ASSERT_NEAR((Interpolate(tris[p.facet], p.bary) - uv).norm(), 0.0, 1e-14);
    double sum = 0;
    for (double l : p.bary) {
      ASSERT_GE(l, 0.0);
      sum += l;
    }
    ASSERT_NEAR(sum, 1.0, 1e-15);
    // Walking from any hint ends in a facet containing the point too.
    const UvPoint w = loc->Locate(uv, (q * 37) % loc->NumFacets());
    ASSERT_TRUE(w.inside);
    ASSERT_TRUE(Contains(tris[w.facet], uv, 1e-12));
  }
}

TEST_P(UvLocatorTest, PointsOnEdgesAndCorners) {
  const auto tris = JitteredGrid(12, GetParam(), 5);
  auto loc = UvLocator::Create(tris);
  ASSERT_TRUE(loc.ok());
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int f = 0; f < loc->NumFacets(); ++f) {
    for (int i = 0; i < 3; ++i) {
      const double s = u(rng);
      const Vec2 on_edge = (1 - s) * tris[f][i] + s * tris[f][(i + 1) % 3];
      for (const Vec2& uv : {on_edge, tris[f][i]}) {
        const UvPoint p = loc->Locate(uv);
        // An edge point is in (at least) this facet; round-off may put it just outside all.
        if (p.inside) {
          ASSERT_TRUE(Contains(tris[p.facet], uv, 1e-12));
        } else {
          ASSERT_LT(p.distance, 1e-15);
        }
        ASSERT_NEAR((Interpolate(tris[p.facet], p.bary) - uv).norm(), 0.0, 1e-14);
      }
    }
  }
}

TEST_P(UvLocatorTest, SlightlyOutsideGivesClosestFacet) {
  const auto tris = JitteredGrid(20, GetParam(), 7);
  auto loc = UvLocator::Create(tris);
  ASSERT_TRUE(loc.ok());
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> u(0.0, 1.0), gap(1e-9, 1e-3);
  for (int q = 0; q < 2000; ++q) {
    const double t = u(rng), g = gap(rng);
    Vec2 uv;
    switch (q % 4) {
      case 0: uv = Vec2(-g, t); break;
      case 1: uv = Vec2(1 + g, t); break;
      case 2: uv = Vec2(t, -g); break;
      default: uv = Vec2(t, 1 + g); break;
    }
    const UvPoint p = loc->Locate(uv, q % 3 == 0 ? 100 : -1);
    ASSERT_FALSE(p.inside);
    ASSERT_NEAR(p.distance, BruteForceDistance(tris, uv), 1e-15) << "query " << q;
    ASSERT_NEAR(p.distance, g, 1e-15);  // the boundary of the grid is the unit square
    const Vec2 foot = Interpolate(tris[p.facet], p.bary);
    ASSERT_NEAR((foot - uv).norm(), p.distance, 1e-15);
    for (double l : p.bary) {
      ASSERT_GE(l, 0.0);
      ASSERT_LE(l, 1.0);
    }
  }
}

TEST_P(UvLocatorTest, ConcurrentQueriesMatchSerial) {
  const auto tris = JitteredGrid(25, GetParam(), 3);
  auto loc = UvLocator::Create(tris);
  ASSERT_TRUE(loc.ok());
  std::mt19937 rng(6);
  std::uniform_real_distribution<double> u(-0.05, 1.05);
  std::vector<Vec2> queries(6000);
  for (Vec2& q : queries) q = Vec2(u(rng), u(rng));
  std::vector<UvPoint> serial(queries.size()), parallel(queries.size());
  for (size_t i = 0; i < queries.size(); ++i) serial[i] = loc->Locate(queries[i], int32_t(i % 50));
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&, t] {
      for (size_t i = t; i < queries.size(); i += 4) {
        parallel[i] = loc->Locate(queries[i], int32_t(i % 50));
      }
    });
  }
  for (auto& th : threads) th.join();
  for (size_t i = 0; i < queries.size(); ++i) {
    ASSERT_EQ(parallel[i].facet, serial[i].facet);
    ASSERT_EQ(parallel[i].inside, serial[i].inside);
    ASSERT_EQ(parallel[i].distance, serial[i].distance);
  }
}

INSTANTIATE_TEST_SUITE_P(Orientation, UvLocatorTest, ::testing::Bool());

TEST(UvLocatorAdjacencyTest, NeighboursShareEdges) {
  const auto tris = JitteredGrid(3, false, 1);
  auto loc = UvLocator::Create(tris);
  ASSERT_TRUE(loc.ok());
  int interior = 0, boundary = 0;
  for (int f = 0; f < loc->NumFacets(); ++f) {
    for (int i = 0; i < 3; ++i) {
      const int g = loc->Neighbour(f, i);
      if (g < 0) {
        ++boundary;
        continue;
      }
      ++interior;
      // The neighbour has both ends of the edge opposite corner i.
      int shared = 0;
      for (int k = 1; k <= 2; ++k) {
        for (int m = 0; m < 3; ++m) shared += tris[g][m] == tris[f][(i + k) % 3] ? 1 : 0;
      }
      EXPECT_EQ(shared, 2);
    }
  }
  EXPECT_EQ(boundary, 12);              // 4 sides × 3 cells
  EXPECT_EQ(interior, 42);  // 18 facets × 3 sides = 54, minus the 12 boundary sides
}

TEST(UvLocatorAdjacencyTest, IndexedInputMatchesTriangles) {
  // 2 × 1 cells over [0, 2] × [0, 1] as uv points + index triples.
  const std::vector<Vec2> uv = {{0, 0}, {1, 0}, {2, 0}, {0, 1}, {1, 1}, {2, 1}};
  const std::vector<std::array<int32_t, 3>> idx = {{0, 1, 4}, {0, 4, 3}, {1, 2, 5}, {1, 5, 4}};
  auto loc = UvLocator::Create(uv, idx, 8);
  ASSERT_TRUE(loc.ok()) << loc.status();
  EXPECT_EQ(loc->NumFacets(), 4);
  EXPECT_EQ(loc->Neighbour(0, 0), 3);  // edge (1, 4) is shared with facet 3
  EXPECT_EQ(loc->Neighbour(0, 1), 1);  // edge (4, 0) with facet 1
  const UvPoint p = loc->Locate(Vec2(1.75, 0.5), 1);  // walk 1 → 0 → 3 → 2
  EXPECT_TRUE(p.inside);
  EXPECT_EQ(p.facet, 2);
  EXPECT_NEAR(p.bary[0], 0.25, 1e-15);
  EXPECT_NEAR(p.bary[1], 0.25, 1e-15);
  EXPECT_NEAR(p.bary[2], 0.5, 1e-15);
  const std::vector<std::array<int32_t, 3>> bad = {{0, 1, 6}};
  auto b = UvLocator::Create(uv, bad, 9);
  ASSERT_FALSE(b.ok());
  EXPECT_NE(b.status().message().find("face 9: uv facet 0 corner 2 refers to uv point 6"),
            std::string_view::npos);
}

TEST(UvLocatorAdjacencyTest, RejectsBadInput) {
  auto a = UvLocator::Create(std::span<const std::array<Vec2, 3>>(), 21);
  ASSERT_FALSE(a.ok());
  EXPECT_NE(a.status().message().find("face 21"), std::string_view::npos);
  std::vector<std::array<Vec2, 3>> tris = {
      {Vec2(0, 0), Vec2(1, 0), Vec2(0, std::numeric_limits<double>::quiet_NaN())}};
  auto b = UvLocator::Create(tris, 22);
  ASSERT_FALSE(b.ok());
  EXPECT_NE(b.status().message().find("facet 0 corner 2"), std::string_view::npos);
}

TEST(UvLocatorAdjacencyTest, DegenerateFacetNeverContainsButCanBeClosest) {
  std::vector<std::array<Vec2, 3>> tris = {{Vec2(0, 0), Vec2(1, 0), Vec2(2, 0)}};
  auto loc = UvLocator::Create(tris);
  ASSERT_TRUE(loc.ok());
  const UvPoint p = loc->Locate(Vec2(1.5, 0.0));
  EXPECT_FALSE(p.inside);
  EXPECT_EQ(p.facet, 0);
  EXPECT_NEAR(p.distance, 0.0, 1e-15);
  EXPECT_NEAR((Interpolate(tris[0], p.bary) - Vec2(1.5, 0)).norm(), 0.0, 1e-15);
}

}  // namespace
}  // namespace shellsmooth
