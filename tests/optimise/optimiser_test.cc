// Analytic tests of the bounded Brent, Powell with feasible intervals, the search polygon and
// the NLopt wrapper (docs/algorithms.md §4.1–4.3). Evaluation counts are printed and recorded.
#include <cmath>
#include <iostream>

#include "core/optimise/brent.h"
#include "core/optimise/nlopt_minimiser.h"
#include "core/optimise/powell.h"
#include "core/optimise/search_polygon.h"
#include "gtest/gtest.h"

namespace shellsmooth::optimise {
namespace {

constexpr double kBarrier = 1e30;

TEST(BrentTest, QuadraticInsideInterval) {
  int calls = 0;
  const BrentResult r = MinimiseBrent([&](double x) { ++calls; return (x - 0.3) * (x - 0.3) + 2; },
                                      0.0, 1.0, {1e-9, 0.0, 100});
  EXPECT_NEAR(r.x, 0.3, 1e-6);
  EXPECT_NEAR(r.fx, 2.0, 1e-12);
  EXPECT_TRUE(r.converged);
  EXPECT_EQ(r.evaluations, calls);
  EXPECT_LT(r.evaluations, 30);  // measured 26 with tol 1e-9 (golden + parabolic + tol steps)
  std::cout << "brent quadratic: " << r.evaluations << " evaluations\n";
  RecordProperty("evaluations", r.evaluations);
}

TEST(BrentTest, MinimumOnTheBoundary) {
  // f decreasing on [1, 2]: the minimum is the right end.
  const BrentResult r = MinimiseBrent([](double x) { return std::exp(-x); }, 1.0, 2.0,
                                      {1e-8, 0.0, 100});
  EXPECT_NEAR(r.x, 2.0, 1e-6);
  EXPECT_LE(r.x, 2.0);
  std::cout << "brent boundary: " << r.evaluations << " evaluations\n";
}

TEST(BrentTest, NonSmoothMaxOfLinearFunctions) {
  // max(2 − 3x, x − 1): kink at x = 0.75.
  const BrentResult r = MinimiseBrent([](double x) { return std::max(2 - 3 * x, x - 1); }, -1.0,
                                      3.0, {1e-8, 0.0, 200});
  EXPECT_NEAR(r.x, 0.75, 1e-6);
  EXPECT_NEAR(r.fx, -0.25, 1e-6);
  std::cout << "brent kink: " << r.evaluations << " evaluations\n";
}

TEST(BrentTest, StartPointNeverWorseAndBarrierRespected) {
  // Feasible only on [0, 0.5]; the unconstrained minimum (0.8) is behind the barrier.
  auto f = [](double x) { return x > 0.5 ? kBarrier : (x - 0.8) * (x - 0.8); };
  const BrentResult r = MinimiseBrent(f, 0.0, 1.0, {1e-8, 0.0, 200}, 0.1, f(0.1));
  EXPECT_LE(r.x, 0.5);
  EXPECT_NEAR(r.x, 0.5, 1e-5);
  EXPECT_LE(r.fx, f(0.1));
}

TEST(BrentTest, EvaluationBudget) {
  int calls = 0;
  const BrentResult r = MinimiseBrent([&](double x) { ++calls; return std::abs(x); }, -1, 2,
                                      {1e-15, 0.0, 7});
  EXPECT_EQ(calls, 7);
  EXPECT_EQ(r.evaluations, 7);
  EXPECT_FALSE(r.converged);
}

std::pair<double, double> UnitBox(const Vec2& p, const Vec2& d) {
  return BoxLineInterval(Vec2(0, 0), Vec2(1, 1), p, d);
}

TEST(PowellTest, QuadraticInBox) {
  auto f = [](const Vec2& x) {
    const Vec2 d = x - Vec2(0.3, 0.7);
    return d.x() * d.x() + 4 * d.y() * d.y() + d.x() * d.y();
  };
  PowellOptions o;
  o.ftol = 1e-12;
  o.max_iterations = 50;
  o.line = {1e-10, 0.0, 100};
  const PowellResult r = MinimisePowell(f, Vec2(0.9, 0.1), UnitBox, {Vec2(1, 0), Vec2(0, 1)}, o);
  EXPECT_NEAR(r.x.x(), 0.3, 1e-5);
  EXPECT_NEAR(r.x.y(), 0.7, 1e-5);
  std::cout << "powell quadratic: " << r.evaluations << " evaluations, " << r.iterations
            << " iterations\n";
  RecordProperty("evaluations", r.evaluations);
}

TEST(PowellTest, RosenbrockInABox) {
  auto f = [](const Vec2& x) {
    return 100 * std::pow(x.y() - x.x() * x.x(), 2) + std::pow(1 - x.x(), 2);
  };
  PowellOptions o;
  o.ftol = 1e-14;
  o.max_iterations = 500;
  o.max_evaluations = 20000;
  o.line = {1e-10, 0.0, 200};
  auto box = [](const Vec2& p, const Vec2& d) {
    return BoxLineInterval(Vec2(-2, -1), Vec2(2, 3), p, d);
  };
  const PowellResult r = MinimisePowell(f, Vec2(-1.2, 1.0), box, {Vec2(1, 0), Vec2(0, 1)}, o);
  EXPECT_NEAR(r.x.x(), 1.0, 1e-3);
  EXPECT_NEAR(r.x.y(), 1.0, 2e-3);
  EXPECT_LT(r.fx, 1e-6);
  std::cout << "powell rosenbrock: " << r.evaluations << " evaluations, " << r.iterations
            << " iterations\n";
}

TEST(PowellTest, MinimumOnTheBoundaryStaysInside) {
  int outside = 0;
  auto f = [&](const Vec2& x) {
    if (x.x() < 0 || x.x() > 1 || x.y() < 0 || x.y() > 1) ++outside;
    return std::pow(x.x() - 3, 2) + std::pow(x.y() - 0.5, 2);
  };
  PowellOptions o;
  o.ftol = 1e-12;
  o.line = {1e-10, 0.0, 100};
  const PowellResult r = MinimisePowell(f, Vec2(0.2, 0.2), UnitBox, {Vec2(1, 0), Vec2(0, 1)}, o);
  EXPECT_EQ(outside, 0);
  EXPECT_NEAR(r.x.x(), 1.0, 1e-6);
  EXPECT_NEAR(r.x.y(), 0.5, 1e-5);
}

TEST(PowellTest, NonSmoothMaxOfLinear) {
  // max of linear functions: |x − 0.3| + |y − 0.6| written as a max of four planes.
  auto f = [](const Vec2& x) {
    const double a = x.x() - 0.3, b = x.y() - 0.6;
    return std::max({a + b, a - b, -a + b, -a - b});
  };
  PowellOptions o;
  o.ftol = 1e-12;
  o.max_iterations = 50;
  o.line = {1e-10, 0.0, 100};
  const PowellResult r = MinimisePowell(f, Vec2(0.9, 0.05), UnitBox, {Vec2(1, 0), Vec2(0, 1)}, o);
  EXPECT_NEAR(r.x.x(), 0.3, 1e-6);
  EXPECT_NEAR(r.x.y(), 0.6, 1e-6);
  std::cout << "powell max-linear: " << r.evaluations << " evaluations\n";
}

TEST(PowellTest, BarrierRegionAndNeverWorse) {
  // Feasible: the disc |x| < 1 (barrier outside, not expressed in the interval callback).
  auto f = [](const Vec2& x) {
    return x.squaredNorm() >= 1.0 ? kBarrier : std::pow(x.x() - 2, 2) + std::pow(x.y() - 2, 2);
  };
  auto wide = [](const Vec2& p, const Vec2& d) {
    return BoxLineInterval(Vec2(-3, -3), Vec2(3, 3), p, d);
  };
  const PowellResult r = MinimisePowell(f, Vec2(0, 0), wide);
  EXPECT_LT(r.x.norm(), 1.0);
  EXPECT_GT(r.x.norm(), 0.9);
  EXPECT_LT(r.fx, f(Vec2(0, 0)));
}

TEST(BoxLineIntervalTest, Exact) {
  const auto [lo, hi] = BoxLineInterval(Vec2(0, 0), Vec2(1, 1), Vec2(0.25, 0.5), Vec2(1, 0));
  EXPECT_DOUBLE_EQ(lo, -0.25);
  EXPECT_DOUBLE_EQ(hi, 0.75);
  const auto [lo2, hi2] = BoxLineInterval(Vec2(0, 0), Vec2(1, 1), Vec2(0.5, 0.5), Vec2(1, 2));
  EXPECT_DOUBLE_EQ(lo2, -0.25);
  EXPECT_DOUBLE_EQ(hi2, 0.25);
}

// A square one-ring: four quads around the origin, corners at (±1, ±1).
SearchPolygon SquareRing() {
  SearchPolygon s;
  s.SetCentre(Vec3(0, 0, 5));
  const Vec2 c[8] = {{1, 0}, {1, 1}, {0, 1}, {-1, 1}, {-1, 0}, {-1, -1}, {0, -1}, {1, -1}};
  for (int i = 0; i < 8; ++i) {
    const Vec2& a = c[i];
    const Vec2& b = c[(i + 1) % 8];
    s.AddTriangle(a, Vec3(a.x(), a.y(), 5), b, Vec3(b.x(), b.y(), 5));
  }
  return s;
}

TEST(SearchPolygonTest, LineIntervalAndMap) {
  const SearchPolygon s = SquareRing();
  const auto [lo, hi] = s.LineInterval(Vec2(0.5, 0), Vec2(1, 0), 1.0);
  EXPECT_NEAR(lo, -1.5, 1e-12);
  EXPECT_NEAR(hi, 0.5, 1e-12);
  const auto [lo2, hi2] = s.LineInterval(Vec2(0, 0), Vec2(1, 1), 0.5);
  EXPECT_NEAR(lo2, -0.5, 1e-12);
  EXPECT_NEAR(hi2, 0.5, 1e-12);
  const auto x = s.Map(Vec2(0.3, -0.6));
  ASSERT_TRUE(x.has_value());
  EXPECT_NEAR((*x - Vec3(0.3, -0.6, 5)).norm(), 0.0, 1e-12);
  EXPECT_FALSE(s.Map(Vec2(1.2, 0.0)).has_value());
}

TEST(NloptTest, QuadraticInBoxAllMethods) {
  for (NloptMethod m : {NloptMethod::kBobyqa, NloptMethod::kCobyla, NloptMethod::kPraxis}) {
    auto f = [](std::span<const double> x) {
      return std::pow(x[0] - 0.3, 2) + 4 * std::pow(x[1] - 0.7, 2);
    };
    const std::array<double, 2> x0{0.9, 0.1}, lo{0, 0}, hi{1, 1};
    const auto r = MinimiseNlopt(m, f, x0, lo, hi, {1e-8, 1e-12, 2000, 0.0});
    ASSERT_TRUE(r.ok()) << r.status();
    EXPECT_NEAR(r->x[0], 0.3, 1e-4) << NloptMethodName(m);
    EXPECT_NEAR(r->x[1], 0.7, 1e-4) << NloptMethodName(m);
    std::cout << "nlopt " << NloptMethodName(m) << " quadratic: " << r->evaluations
              << " evaluations\n";
  }
}

TEST(NloptTest, BoundaryMinimumWithBobyqaAndCobyla) {
  for (NloptMethod m : {NloptMethod::kBobyqa, NloptMethod::kCobyla}) {
    auto f = [](std::span<const double> x) {
      return std::pow(x[0] - 3, 2) + std::pow(x[1] - 0.5, 2);
    };
    const std::array<double, 2> x0{0.2, 0.2}, lo{0, 0}, hi{1, 1};
    const auto r = MinimiseNlopt(m, f, x0, lo, hi, {1e-8, 1e-12, 2000, 0.0});
    ASSERT_TRUE(r.ok()) << r.status();
    EXPECT_NEAR(r->x[0], 1.0, 1e-5) << NloptMethodName(m);
    EXPECT_NEAR(r->x[1], 0.5, 1e-4) << NloptMethodName(m);
  }
}

TEST(NloptTest, RejectsBadInput) {
  auto f = [](std::span<const double> x) { return x[0]; };
  const std::array<double, 1> x0{2.0}, lo{0}, hi{1};
  EXPECT_FALSE(MinimiseNlopt(NloptMethod::kCobyla, f, x0, lo, hi).ok());
}

}  // namespace
}  // namespace shellsmooth::optimise
