#include "core/smooth/knupp_stencil.h"

#include <cmath>
#include <functional>
#include <numbers>
#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace shellsmooth {
namespace {

// Applies the stencil to samples f(ρ_m) of a scalar function with f(0) = f0.
DerivativeWeights Apply(const ReferenceStencil& st, double f0,
                        const std::function<double(const Vec2&)>& f) {
  DerivativeWeights d{};
  for (int k = 0; k < 5; ++k) d[k] = st.center[k] * f0;
  for (size_t m = 0; m < st.positions.size(); ++m) {
    const double v = f(st.positions[m]);
    for (int k = 0; k < 5; ++k) d[k] += st.weights[m][k] * v;
  }
  return d;
}

TEST(KnuppStencilTest, CircleFormulasForFiveToNineTriangles) {
  for (int k = 5; k <= 9; ++k) {
    const std::vector<uint8_t> fan(k, 3);
    absl::StatusOr<ReferenceStencil> st = ComputeReferenceStencil(fan);
    ASSERT_TRUE(st.ok()) << st.status();
    EXPECT_EQ(st->model, StencilModel::kFullQuadratic);
    ASSERT_EQ(st->positions.size(), static_cast<size_t>(k));
    for (int m = 0; m < k; ++m) {
      const double th = 2.0 * std::numbers::pi * m / k;
      const double c = std::cos(th), s = std::sin(th), c2 = std::cos(2 * th),
                   s2 = std::sin(2 * th);
      EXPECT_NEAR(st->positions[m].x(), c, 1e-14);
      EXPECT_NEAR(st->weights[m][kDXi], 2.0 / k * c, 1e-12) << "k=" << k << " m=" << m;
      EXPECT_NEAR(st->weights[m][kDEta], 2.0 / k * s, 1e-12);
      EXPECT_NEAR(st->weights[m][kDXiXi], 2.0 / k + 4.0 / k * c2, 1e-12);
      EXPECT_NEAR(st->weights[m][kDEtaEta], 2.0 / k - 4.0 / k * c2, 1e-12);
      EXPECT_NEAR(st->weights[m][kDXiEta], 4.0 / k * s2, 1e-12);
    }
    EXPECT_NEAR(st->center[kDXiXi], -2.0, 1e-12);
    EXPECT_NEAR(st->center[kDEtaEta], -2.0, 1e-12);
    EXPECT_NEAR(st->center[kDXi], 0.0, 1e-12);
  }
}

TEST(KnuppStencilTest, RegularQuadNodeGivesNinePointStencil) {
  const std::vector<uint8_t> fan = {4, 4, 4, 4};
  absl::StatusOr<ReferenceStencil> st = ComputeReferenceStencil(fan);
  ASSERT_TRUE(st.ok()) << st.status();
  ASSERT_EQ(st->positions.size(), 8u);
  // Points: E, N, W, S, then NE, NW, SW, SE (opposite corners in fan order).
  const Vec2 expected_pos[8] = {{1, 0}, {0, 1}, {-1, 0}, {0, -1},
                                {1, 1}, {-1, 1}, {-1, -1}, {1, -1}};
  const double xi[8] = {0.5, 0, -0.5, 0, 0, 0, 0, 0};
  const double eta[8] = {0, 0.5, 0, -0.5, 0, 0, 0, 0};
  const double xixi[8] = {1, 0, 1, 0, 0, 0, 0, 0};
  const double etaeta[8] = {0, 1, 0, 1, 0, 0, 0, 0};
  const double xieta[8] = {0, 0, 0, 0, 0.25, -0.25, 0.25, -0.25};
  for (int m = 0; m < 8; ++m) {
    EXPECT_NEAR((st->positions[m] - expected_pos[m]).norm(), 0.0, 1e-14) << m;
    EXPECT_NEAR(st->weights[m][kDXi], xi[m], 1e-12) << m;
    EXPECT_NEAR(st->weights[m][kDEta], eta[m], 1e-12) << m;
    EXPECT_NEAR(st->weights[m][kDXiXi], xixi[m], 1e-12) << m;
    EXPECT_NEAR(st->weights[m][kDEtaEta], etaeta[m], 1e-12) << m;
    EXPECT_NEAR(st->weights[m][kDXiEta], xieta[m], 1e-12) << m;
  }
  EXPECT_NEAR(st->center[kDXiXi], -2.0, 1e-12);
  EXPECT_NEAR(st->center[kDEtaEta], -2.0, 1e-12);
  EXPECT_NEAR(st->center[kDXiEta], 0.0, 1e-12);
}

TEST(KnuppStencilTest, SpecialValencesPickTheRightModel) {
  struct Case {
    std::vector<uint8_t> fan;
    StencilModel model;
  };
  const std::vector<Case> cases = {
      {{3, 3, 3}, StencilModel::kIsotropic},       // k=3 triangles: isotropic fallback
      {{3, 3, 3, 3}, StencilModel::kNoCrossTerm},  // k=4 triangles: no cross information
      {{4, 4, 4}, StencilModel::kFullQuadratic},   // k=3 quads: hexagon of points
      {{4, 3, 3}, StencilModel::kNoCrossTerm},     // 4 points cannot fit 5 derivatives
      {{4, 4, 3, 3}, StencilModel::kFullQuadratic},  // mixed k=4
      {{4, 3, 4, 3}, StencilModel::kFullQuadratic},
      {{4, 4, 4, 4, 4}, StencilModel::kFullQuadratic},
      {{3, 3, 3, 3, 4}, StencilModel::kFullQuadratic},
  };
  for (const Case& c : cases) {
    absl::StatusOr<ReferenceStencil> st = ComputeReferenceStencil(c.fan);
    ASSERT_TRUE(st.ok()) << st.status();
    EXPECT_EQ(st->model, c.model) << "fan size " << c.fan.size();
  }
}

TEST(KnuppStencilTest, ExactForLinearMapsAndForQuadraticsWhenFull) {
  const std::vector<std::vector<uint8_t>> fans = {
      {3, 3, 3},    {3, 3, 3, 3},    {4, 4, 4},       {4, 3, 3},       {4, 4, 3, 3},
      {4, 3, 4, 3}, {4, 4, 4, 4},    {4, 4, 4, 4, 4}, {3, 3, 3, 3, 4}, {3, 4, 3, 4, 3, 4},
      {3, 3, 3, 3, 3, 3, 3}};
  for (const auto& fan : fans) {
    absl::StatusOr<ReferenceStencil> st = ComputeReferenceStencil(fan);
    ASSERT_TRUE(st.ok()) << st.status();
    // Linear: f = 3 + 2ξ − 5η.
    DerivativeWeights d = Apply(*st, 3.0, [](const Vec2& r) { return 3 + 2 * r.x() - 5 * r.y(); });
    EXPECT_NEAR(d[kDXi], 2.0, 1e-12);
    EXPECT_NEAR(d[kDEta], -5.0, 1e-12);
    for (int k = 2; k < 5; ++k) EXPECT_NEAR(d[k], 0.0, 1e-12);
    // Quadratic f = 1 + ξ + 2η + 1.5ξ² − 0.7ξη + 0.4η²: f_ξξ = 3, f_ξη = −0.7, f_ηη = 0.8.
    const auto quad = [](const Vec2& r) {
      return 1 + r.x() + 2 * r.y() + 1.5 * r.x() * r.x() - 0.7 * r.x() * r.y() +
             0.4 * r.y() * r.y();
    };
    d = Apply(*st, 1.0, quad);
    if (st->model == StencilModel::kFullQuadratic) {
      EXPECT_NEAR(d[kDXi], 1.0, 1e-11);
      EXPECT_NEAR(d[kDEta], 2.0, 1e-11);
      EXPECT_NEAR(d[kDXiXi], 3.0, 1e-11);
      EXPECT_NEAR(d[kDXiEta], -0.7, 1e-11);
      EXPECT_NEAR(d[kDEtaEta], 0.8, 1e-11);
    } else {
      // Reduced models still give the Laplacian of a quadratic exactly on these symmetric fans.
      EXPECT_NEAR(d[kDXiXi] + d[kDEtaEta], 3.8, 1e-11);
      EXPECT_EQ(d[kDXiEta], 0.0);
    }
  }
}

TEST(KnuppStencilTest, RejectsBadFans) {
  EXPECT_FALSE(ComputeReferenceStencil(std::vector<uint8_t>{3}).ok());
  EXPECT_FALSE(ComputeReferenceStencil(std::vector<uint8_t>{3, 5, 3}).ok());
}

TEST(KnuppStencilTest, CacheReturnsOneStencilPerTopology) {
  ReferenceStencilCache cache;
  const std::vector<uint8_t> a = {4, 4, 4, 4}, b = {3, 3, 3, 3, 3, 3};
  absl::StatusOr<const ReferenceStencil*> p1 = cache.Get(a);
  absl::StatusOr<const ReferenceStencil*> p2 = cache.Get(b);
  absl::StatusOr<const ReferenceStencil*> p3 = cache.Get(a);
  ASSERT_TRUE(p1.ok() && p2.ok() && p3.ok());
  EXPECT_EQ(*p1, *p3);
  EXPECT_NE(*p1, *p2);
  EXPECT_EQ(cache.size(), 2u);
}

TEST(KnuppStencilTest, BuildNodeFanOrdersCounterClockwise) {
  // Node 0 at the centre of a 2×2 quad block: nodes 1..8 around it.
  //  7 6 5
  //  8 0 4      E=4, N=6, W=8, S=2
  //  1 2 3
  const std::vector<std::array<int32_t, 4>> elements = {
      {0, 4, 5, 6}, {8, 0, 6, 7}, {1, 2, 0, 8}, {2, 3, 4, 0}};
  const std::vector<int32_t> adjacent = {3, 1, 0, 2};
  absl::StatusOr<NodeFan> fan = BuildNodeFan(0, elements, adjacent);
  ASSERT_TRUE(fan.ok()) << fan.status();
  EXPECT_EQ(fan->elements, (std::vector<int32_t>{0, 1, 2, 3}));  // starts at smallest index
  EXPECT_EQ(fan->points, (std::vector<int32_t>{4, 6, 8, 2, 5, 7, 1, 3}));
  EXPECT_EQ(fan->sizes, (std::vector<uint8_t>{4, 4, 4, 4}));

  // Dropping one element opens the fan: an error naming the node.
  const std::vector<int32_t> open = {0, 1, 2};
  absl::StatusOr<NodeFan> bad = BuildNodeFan(0, elements, open);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("node 0"), std::string::npos);
}

}  // namespace
}  // namespace shellsmooth
