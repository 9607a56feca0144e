#include "core/spatial/curve_locator.h"

#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <thread>
#include <vector>

#include "gtest/gtest.h"

namespace shellsmooth {
namespace {

// Brute-force closest distance over all segments (docs/algorithms.md §3.6 step 1, literally).
double BruteForceDistance(const std::vector<Vec3>& pts, const Vec3& x) {
  double best = std::numeric_limits<double>::infinity();
  for (size_t k = 0; k + 1 < pts.size(); ++k) {
    const Vec3 ab = pts[k + 1] - pts[k];
    const double len_sq = ab.squaredNorm();
    const double t = len_sq > 0 ? std::clamp((x - pts[k]).dot(ab) / len_sq, 0.0, 1.0) : 0.0;
    best = std::min(best, (x - (pts[k] + t * ab)).norm());
  }
  return best;
}

std::vector<Vec3> Circle(int segments, double radius) {
  std::vector<Vec3> pts;
  for (int i = 0; i < segments; ++i) {
    const double a = 2 * std::numbers::pi * i / segments;
    pts.emplace_back(radius * std::cos(a), radius * std::sin(a), 0.0);
  }
  pts.push_back(pts.front());
  return pts;
}

// Lower branch y = 0 from x = 0 to 10 (100 segments), a semicircular turn of radius 0.1
// around (10, 0.1) (10 segments), upper branch y = 0.2 from x = 10 back to 0 (100 segments).
std::vector<Vec3> Hairpin() {
  std::vector<Vec3> pts;
  for (int i = 0; i <= 100; ++i) pts.emplace_back(0.1 * i, 0.0, 0.0);
  for (int i = 1; i < 10; ++i) {
    const double a = -std::numbers::pi / 2 + std::numbers::pi * i / 10;
    pts.emplace_back(10.0 + 0.1 * std::cos(a), 0.1 + 0.1 * std::sin(a), 0.0);
  }
  for (int i = 100; i >= 0; --i) pts.emplace_back(0.1 * i, 0.2, 0.0);
  return pts;
}

TEST(CurveLocatorTest, StraightPolyline) {
  const std::vector<Vec3> pts = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {3, 0, 0}};
  auto loc = CurveLocator::Create(pts, false, 7);
  ASSERT_TRUE(loc.ok()) << loc.status();
  EXPECT_EQ(loc->NumSegments(), 3);
  EXPECT_DOUBLE_EQ(loc->Length(), 3.0);

  CurvePoint p = loc->Closest(Vec3(1.5, 2.0, 0.0));
  EXPECT_EQ(p.segment, 1);
  EXPECT_DOUBLE_EQ(p.tau, 0.5);
  EXPECT_DOUBLE_EQ(p.distance, 2.0);
  EXPECT_TRUE(p.point.isApprox(Vec3(1.5, 0, 0)));

  p = loc->Closest(Vec3(-1.0, 0.0, 0.0));  // before the start: clamped to p_0
  EXPECT_EQ(p.segment, 0);
  EXPECT_DOUBLE_EQ(p.tau, 0.0);
  EXPECT_DOUBLE_EQ(p.distance, 1.0);

  p = loc->Closest(Vec3(4.0, 0.0, 3.0));  // beyond the end: p_3 at distance sqrt(1 + 9)
  EXPECT_EQ(p.segment, 2);
  EXPECT_DOUBLE_EQ(p.tau, 1.0);
  EXPECT_DOUBLE_EQ(p.distance, std::sqrt(10.0));

  EXPECT_DOUBLE_EQ(loc->ArcLength(1, 0.5), 1.5);
  EXPECT_DOUBLE_EQ(loc->ArcLength(2, 1.0), 3.0);
  p = loc->AtArcLength(1.5);
  EXPECT_EQ(p.segment, 1);
  EXPECT_DOUBLE_EQ(p.tau, 0.5);
  p = loc->AtArcLength(-2.0);  // open curve: clamped
  EXPECT_EQ(p.segment, 0);
  EXPECT_DOUBLE_EQ(p.tau, 0.0);
  p = loc->AtArcLength(99.0);
  EXPECT_EQ(p.segment, 2);
  EXPECT_DOUBLE_EQ(p.tau, 1.0);
  EXPECT_TRUE(loc->PointAt(2, 0.25).isApprox(Vec3(2.25, 0, 0)));
}

TEST(CurveLocatorTest, RandomPolylineMatchesBruteForce) {
  std::mt19937 rng(42);
  std::normal_distribution<double> step(0.0, 1.0);
  std::vector<Vec3> pts = {Vec3::Zero()};
  for (int i = 0; i < 600; ++i) pts.push_back(pts.back() + Vec3(step(rng), step(rng), step(rng)));
  auto loc = CurveLocator::Create(pts, false);
  ASSERT_TRUE(loc.ok());
  std::uniform_real_distribution<double> coord(-20, 20);
  for (int q = 0; q < 2000; ++q) {
    const Vec3 x(coord(rng), coord(rng), coord(rng));
    const CurvePoint p = loc->Closest(x);
    ASSERT_NEAR(p.distance, BruteForceDistance(pts, x), 1e-12) << "query " << q;
    ASSERT_GE(p.tau, 0.0);
    ASSERT_LE(p.tau, 1.0);
    ASSERT_NEAR((loc->PointAt(p.segment, p.tau) - p.point).norm(), 0.0, 1e-12);
    ASSERT_NEAR((x - p.point).norm(), p.distance, 1e-12);
    // Arc length round trip.
    const CurvePoint back = loc->AtArcLength(loc->ArcLength(p.segment, p.tau));
    ASSERT_NEAR((back.point - p.point).norm(), 0.0, 1e-9);
  }
}

TEST(CurveLocatorTest, CircleDistanceAndClosedArcLength) {
  const double radius = 5.0;
  const int segments = 200;
  const std::vector<Vec3> pts = Circle(segments, radius);
  auto loc = CurveLocator::Create(pts, true, 3);
  ASSERT_TRUE(loc.ok()) << loc.status();
  EXPECT_TRUE(loc->closed());
  const double chord = 2 * radius * std::sin(std::numbers::pi / segments);
  EXPECT_NEAR(loc->Length(), segments * chord, 1e-9);
  // Sagitta: the polyline lies between radius cos(pi/M) and radius.
  const double sagitta = radius * (1 - std::cos(std::numbers::pi / segments));
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> angle(0, 2 * std::numbers::pi), r(0.5, 9.0);
  for (int q = 0; q < 1000; ++q) {
    const double a = angle(rng), rr = r(rng);
    const Vec3 x(rr * std::cos(a), rr * std::sin(a), 0.3);
    const CurvePoint p = loc->Closest(x);
    ASSERT_NEAR(p.distance, BruteForceDistance(pts, x), 1e-12);
    const double exact = std::hypot(rr - radius, 0.3);
    ASSERT_LE(std::abs(p.distance - exact), sagitta + 1e-12);
    // The closest segment is the one spanning the query's angle, or (outside the polygon,
    // in the Voronoi wedge of a vertex) a neighbour ending at that vertex.
    const int expected = static_cast<int>(a / (2 * std::numbers::pi) * segments) % segments;
    const bool ok = p.segment == expected ||
                    (p.segment == (expected + 1) % segments && p.tau == 0.0) ||
                    (p.segment == (expected + segments - 1) % segments && p.tau == 1.0);
    ASSERT_TRUE(ok) << "angle " << a << " segment " << p.segment << " tau " << p.tau;
  }
  // Closed: arc length wraps modulo the length.
  const double length = loc->Length();
  for (double s : {0.3, 7.7, 20.0}) {
    const CurvePoint a = loc->AtArcLength(s);
    const CurvePoint b = loc->AtArcLength(s + length);
    const CurvePoint c = loc->AtArcLength(s - 2 * length);
    EXPECT_NEAR((a.point - b.point).norm(), 0.0, 1e-9);
    EXPECT_NEAR((a.point - c.point).norm(), 0.0, 1e-9);
    EXPECT_NEAR(loc->ArcLength(a.segment, a.tau), s, 1e-9);
  }
  const CurvePoint end = loc->AtArcLength(-0.5 * chord);  // wraps onto the last segment
  EXPECT_EQ(end.segment, segments - 1);
  EXPECT_NEAR(end.tau, 0.5, 1e-9);
}

TEST(CurveLocatorTest, ClosedCurveHintWrapsAroundTheJoint) {
  const int segments = 120;
  const std::vector<Vec3> pts = Circle(segments, 1.0);
  auto loc = CurveLocator::Create(pts, true);
  ASSERT_TRUE(loc.ok());
  const double da = 2 * std::numbers::pi / segments;
  // Hint on segment 0, the node moved backwards across p_0 onto the last segment.
  Vec3 x(std::cos(-0.5 * da), std::sin(-0.5 * da), 0.0);
  CurvePoint p = loc->ClosestNear(x, 0, 0.1);
  EXPECT_EQ(p.segment, segments - 1);
  EXPECT_NEAR(p.tau, 0.5, 1e-9);
  // Hint on the last segment, node moved forward 10 segments past the joint (beyond the
  // window: the window slides).
  x = Vec3(std::cos(10.5 * da), std::sin(10.5 * da), 0.0);
  p = loc->ClosestNear(x, segments - 1, 0.1);
  EXPECT_EQ(p.segment, 10);
  EXPECT_NEAR(p.tau, 0.5, 1e-9);
}

TEST(CurveLocatorTest, HairpinHintKeepsNodeOnItsBranch) {
  const std::vector<Vec3> pts = Hairpin();
  auto loc = CurveLocator::Create(pts, false, 11);
  ASSERT_TRUE(loc.ok());
  ASSERT_EQ(loc->NumSegments(), 210);
  // A node of the lower branch (previously on segment 50 at x = 5.05) smoothed to a point
  // nearer to the upper branch (0.08 from it, 0.12 from its own branch).
  const Vec3 x(5.33, 0.12, 0.0);
  const CurvePoint global = loc->Closest(x);
  EXPECT_GT(global.segment, 110);  // the upper branch
  EXPECT_NEAR(global.distance, 0.08, 1e-12);
  const CurvePoint kept = loc->ClosestNear(x, 50, /*jump_tolerance=*/0.5);
  EXPECT_EQ(kept.segment, 53);
  EXPECT_NEAR(kept.tau, 0.3, 1e-9);
  EXPECT_NEAR(kept.point.y(), 0.0, 1e-15);
  EXPECT_NEAR(kept.distance, 0.12, 1e-12);

  // The node moved 20 segments along its branch: the window slides along it.
  // It ends nearer to the upper branch (0.09 vs 0.11), so only a sliding window keeps it.
  const CurvePoint slid = loc->ClosestNear(Vec3(7.05, 0.11, 0.0), 50, 0.5);
  EXPECT_EQ(slid.segment, 70);
  EXPECT_NEAR(slid.tau, 0.5, 1e-9);

  // A stale hint (upper branch, segment 200 near x = 0.95) for a node lying on the lower
  // branch: the local distance (0.2) exceeds the tolerance and the global point is clearly
  // better, so it jumps.
  const CurvePoint fixed = loc->ClosestNear(Vec3(5.05, 0.0, 0.0), 200, 0.05);
  EXPECT_EQ(fixed.segment, 50);
  EXPECT_NEAR(fixed.distance, 0.0, 1e-12);
  // With a large tolerance it stays on the upper branch (distance 0.2 ≤ 0.5).
  const CurvePoint stay = loc->ClosestNear(Vec3(5.05, 0.0, 0.0), 200, 0.5);
  EXPECT_GT(stay.segment, 110);
  EXPECT_NEAR(stay.distance, 0.2, 1e-12);
  // Out-of-range hint: the global closest point.
  EXPECT_EQ(loc->ClosestNear(x, -1, 0.5).segment, global.segment);
  EXPECT_EQ(loc->ClosestNear(x, 1000, 0.5).segment, global.segment);
}

TEST(CurveLocatorTest, ZeroLengthSegmentsAreSkippedByArcLength) {
  const std::vector<Vec3> pts = {{0, 0, 0}, {0, 0, 0}, {1, 0, 0}, {1, 0, 0}, {2, 0, 0}, {2, 0, 0}};
  auto loc = CurveLocator::Create(pts, false);
  ASSERT_TRUE(loc.ok());
  EXPECT_DOUBLE_EQ(loc->Length(), 2.0);
  for (double s : {0.0, 0.5, 1.0, 1.5, 2.0}) {
    const CurvePoint p = loc->AtArcLength(s);
    EXPECT_GT((pts[p.segment + 1] - pts[p.segment]).norm(), 0.0) << "s = " << s;
    EXPECT_NEAR(p.point.x(), s, 1e-15);
  }
  const CurvePoint p = loc->Closest(Vec3(1.0, 1.0, 0.0));
  EXPECT_DOUBLE_EQ(p.distance, 1.0);
}

TEST(CurveLocatorTest, RejectsBadInput) {
  const std::vector<Vec3> one = {{0, 0, 0}};
  auto a = CurveLocator::Create(one, false, 17);
  ASSERT_FALSE(a.ok());
  EXPECT_NE(a.status().message().find("curve 17"), std::string_view::npos);
  const std::vector<Vec3> nan = {{0, 0, 0}, {std::numeric_limits<double>::quiet_NaN(), 0, 0}};
  auto b = CurveLocator::Create(nan, false, 18);
  ASSERT_FALSE(b.ok());
  EXPECT_NE(b.status().message().find("point 1"), std::string_view::npos);
  const std::vector<Vec3> open = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}};
  auto c = CurveLocator::Create(open, true, 19);
  ASSERT_FALSE(c.ok());
  EXPECT_NE(c.status().message().find("curve 19 is closed"), std::string_view::npos);
}

TEST(CurveLocatorTest, ConcurrentQueriesMatchSerial) {
  const std::vector<Vec3> pts = Hairpin();
  auto loc = CurveLocator::Create(pts, false);
  ASSERT_TRUE(loc.ok());
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> ux(-1, 11), uy(-1, 1);
  std::vector<Vec3> queries(4000);
  for (Vec3& q : queries) q = Vec3(ux(rng), uy(rng), 0.1);
  std::vector<CurvePoint> serial(queries.size());
  for (size_t i = 0; i < queries.size(); ++i) serial[i] = loc->ClosestNear(queries[i], 50, 0.3);
  std::vector<CurvePoint> parallel(queries.size());
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&, t] {
      for (size_t i = t; i < queries.size(); i += 4) {
        parallel[i] = loc->ClosestNear(queries[i], 50, 0.3);
      }
    });
  }
  for (auto& th : threads) th.join();
  for (size_t i = 0; i < queries.size(); ++i) {
    ASSERT_EQ(parallel[i].segment, serial[i].segment);
    ASSERT_EQ(parallel[i].tau, serial[i].tau);
  }
}

}  // namespace
}  // namespace shellsmooth
