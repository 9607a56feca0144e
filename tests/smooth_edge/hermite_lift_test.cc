// Tests of the cubic Hermite lift (core/smooth/hermite_lift.h).
#include "core/smooth/hermite_lift.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>
#include <vector>

namespace shellsmooth {
namespace {

constexpr double kPi = std::numbers::pi;

TEST(HermiteLift, StraightPolylineWithUnevenSpacingIsExact) {
  const Vec3 origin(1.0, -2.0, 0.5);
  const Vec3 dir = Vec3(1.0, 2.0, -0.5).normalized();
  std::vector<Vec3> poly;
  for (double s : {0.0, 0.1, 0.15, 1.0, 3.0, 3.2, 7.0}) poly.push_back(origin + s * dir);
  auto curve = HermiteCurve::Create(poly, false);
  ASSERT_TRUE(curve.ok()) << curve.status();
  for (int32_t k = 0; k < curve->num_segments(); ++k) {
    for (double tau : {0.0, 0.13, 0.5, 0.77, 1.0}) {
      auto p = curve->Lift({k, tau});
      ASSERT_TRUE(p.ok());
      const Vec3 linear =
          (1.0 - tau) * poly[static_cast<size_t>(k)] + tau * poly[static_cast<size_t>(k) + 1];
      EXPECT_LT((*p - linear).norm(), 1e-14) << "segment " << k << " tau " << tau;
    }
  }
  EXPECT_LT(curve->MaxDeviationFromPolyline().max_deviation, 1e-14);
}

// Vertices are interpolated; an interior smooth vertex is C¹ (same derivative both sides).
TEST(HermiteLift, InterpolatesVerticesAndIsC1AtSmoothVertices) {
  std::vector<Vec3> poly;
  for (int k = 0; k <= 8; ++k) {
    const double x = 0.3 * k + 0.05 * k * k;
    poly.emplace_back(x, std::sin(x), 0.2 * x * x);
  }
  auto curve = HermiteCurve::Create(poly, false);
  ASSERT_TRUE(curve.ok()) << curve.status();
  for (int32_t k = 0; k < curve->num_segments(); ++k) {
    EXPECT_LT((curve->Evaluate(k, 0.0) - poly[static_cast<size_t>(k)]).norm(), 1e-15);
    EXPECT_LT((curve->Evaluate(k, 1.0) - poly[static_cast<size_t>(k) + 1]).norm(), 1e-15);
    if (k > 0) {
      EXPECT_FALSE(curve->is_corner(k));
      EXPECT_LT((curve->start_derivative(k) - curve->end_derivative(k - 1)).norm(), 1e-15);
    }
  }
  EXPECT_TRUE(curve->is_corner(0));
  EXPECT_TRUE(curve->is_corner(8));
}

// Polyline sampled from a planar cubic c(x) = (x, x³ − x, 0): the lifted curve converges to
// the cubic at third order (tangents from adjacent segments are second order) and is far
// closer to it than the polyline.
TEST(HermiteLift, CubicSampledPolylineConvergesAtThirdOrder) {
  auto f = [](double x) { return x * x * x - x; };
  auto df = [](double x) { return 3.0 * x * x - 1.0; };
  std::vector<double> lift_error;
  std::vector<double> chord_error;
  for (int n : {16, 32, 64}) {
    const double x0 = -1.0;
    const double x1 = 1.2;
    std::vector<Vec3> poly;
    for (int k = 0; k <= n; ++k) {
      const double x = x0 + (x1 - x0) * k / n;
      poly.emplace_back(x, f(x), 0.0);
    }
    auto curve = HermiteCurve::Create(poly, false);
    ASSERT_TRUE(curve.ok()) << curve.status();
    double e_lift = 0.0;
    double e_chord = 0.0;
    for (int32_t k = 0; k < n; ++k) {
      for (int i = 0; i <= 20; ++i) {
        const double tau = i / 20.0;
        const Vec3 p = curve->Evaluate(k, tau);
        // Normal distance to the graph (first-order, errors are small).
        e_lift = std::max(e_lift, std::abs(p.y() - f(p.x())) / std::hypot(1.0, df(p.x())));
        const Vec3 q =
            (1.0 - tau) * poly[static_cast<size_t>(k)] + tau * poly[static_cast<size_t>(k) + 1];
        e_chord = std::max(e_chord, std::abs(q.y() - f(q.x())) / std::hypot(1.0, df(q.x())));
      }
    }
    lift_error.push_back(e_lift);
    chord_error.push_back(e_chord);
  }
  // Measured (n = 16, 32, 64): lift 3.7e-3, 4.2e-4, 4.8e-5 (worst at the one-sided end
  // segment); polyline 8.9e-3, 2.2e-3, 5.6e-4.
  for (size_t i = 0; i < lift_error.size(); ++i) {
    EXPECT_LT(lift_error[i], 0.5 * chord_error[i]) << "refinement " << i;
    if (i + 1 < lift_error.size()) {
      EXPECT_GT(lift_error[i] / lift_error[i + 1], 6.0) << "refinement " << i;
      EXPECT_GT(chord_error[i] / chord_error[i + 1], 3.5) << "refinement " << i;
    }
  }
  EXPECT_LT(lift_error.back(), 0.1 * chord_error.back());
}

// A circle faceted by 24 segments: every lifted point stays within the facet chordal error
// (sagitta) of the true circle, in fact far inside it; the reported deviation from the
// polyline is about the sagitta.
TEST(HermiteLift, CircleStaysWithinChordalError) {
  const Vec3 centre(1.0, 2.0, 3.0);
  const Vec3 e1 = Vec3(1.0, 1.0, 0.0).normalized();
  const Vec3 e2 = Vec3(-1.0, 1.0, 1.0).normalized();
  const double radius = 5.0;
  const int n = 24;
  const double sagitta = radius * (1.0 - std::cos(kPi / n));
  for (bool closed : {true, false}) {
    std::vector<Vec3> poly;
    const int segments = closed ? n : n / 2;  // open: a half circle
    for (int k = 0; k <= segments; ++k) {
      const double phi = 2.0 * kPi * (k % n) / n;
      poly.push_back(centre + radius * (std::cos(phi) * e1 + std::sin(phi) * e2));
    }
    auto curve = HermiteCurve::Create(poly, closed);
    ASSERT_TRUE(curve.ok()) << curve.status();
    double worst = 0.0;
    for (int32_t k = 0; k < curve->num_segments(); ++k) {
      for (int i = 0; i <= 32; ++i) {
        const Vec3 p = curve->Evaluate(k, i / 32.0);
        worst = std::max(worst, std::abs((p - centre).norm() - radius));
        EXPECT_LT(std::abs((p - centre).dot(e1.cross(e2))), 1e-12);  // stays in the plane
      }
    }
    EXPECT_LE(worst, sagitta) << "closed " << closed;
    EXPECT_LT(worst, (closed ? 0.02 : 0.1) * sagitta) << "closed " << closed;
    const HermiteDeviation dev = curve->MaxDeviationFromPolyline();
    EXPECT_NEAR(dev.max_deviation, sagitta, (closed ? 0.02 : 0.15) * sagitta)
        << "closed " << closed;
  }
}

// A 90° corner gets one-sided tangents: both straight legs stay exactly straight.
TEST(HermiteLift, CornerUsesOneSidedTangents) {
  const std::vector<Vec3> poly = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(2.5, 0, 0),
                                  Vec3(3, 0, 0), Vec3(3, 1, 0), Vec3(3, 3, 0)};
  auto curve = HermiteCurve::Create(poly, false);
  ASSERT_TRUE(curve.ok()) << curve.status();
  EXPECT_TRUE(curve->is_corner(3));
  EXPECT_FALSE(curve->is_corner(2));
  EXPECT_LT(curve->MaxDeviationFromPolyline().max_deviation, 1e-15);
  // Without corner detection the Bessel tangent at the corner bends both legs.
  HermiteLiftOptions no_corners;
  no_corners.corner_angle_deg = 0.0;
  auto smooth = HermiteCurve::Create(poly, false, no_corners);
  ASSERT_TRUE(smooth.ok());
  EXPECT_FALSE(smooth->is_corner(3));
  EXPECT_GT(smooth->MaxDeviationFromPolyline().max_deviation, 0.01);
}

TEST(HermiteLift, BadInputIsAnError) {
  const std::vector<Vec3> poly = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(2, 1, 0)};
  EXPECT_EQ(HermiteLift(poly, false, {2, 0.5}).status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(HermiteLift(poly, false, {0, 1.5}).status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(HermiteLift(poly, false, {0, std::nan("")}).status().code(),
            absl::StatusCode::kInvalidArgument);
  auto ok = HermiteLift(poly, false, {1, 1.0 + 1e-12});  // within tolerance: clamped
  ASSERT_TRUE(ok.ok());
  EXPECT_LT((*ok - poly[2]).norm(), 1e-15);
  const std::vector<Vec3> duplicate = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(1, 0, 0)};
  auto bad = HermiteCurve::Create(duplicate, false);
  EXPECT_EQ(bad.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(bad.status().message().find("segment 1"), std::string::npos) << bad.status();
  EXPECT_FALSE(HermiteCurve::Create(poly, true).ok());  // closed but ends differ
  EXPECT_FALSE(HermiteCurve::Create(std::vector<Vec3>{Vec3(0, 0, 0)}, false).ok());
}

}  // namespace
}  // namespace shellsmooth
