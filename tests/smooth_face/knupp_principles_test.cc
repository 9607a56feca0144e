#include "core/smooth/knupp_principles.h"

#include <cmath>
#include <functional>
#include <random>

#include <Eigen/Dense>
#include <gtest/gtest.h>

namespace shellsmooth {
namespace {

using Integrand = std::function<double(const Vec2& a, const Vec2& b)>;

// ∂H/∂a and ∂H/∂b by central differences (independent of the docs/algorithms.md §2.2 derivation).
void Gradient(const Integrand& h, const Vec2& a, const Vec2& b, Vec2& p, Vec2& q) {
  constexpr double kStep = 1e-5;
  for (int k = 0; k < 2; ++k) {
    const Vec2 e = Vec2::Unit(k) * kStep;
    p(k) = (h(a + e, b) - h(a - e, b)) / (2 * kStep);
    q(k) = (h(a, b + e) - h(a, b - e)) / (2 * kStep);
  }
}

// Euler–Lagrange expression ∂_ξ(∂H/∂a) + ∂_η(∂H/∂b) at the origin of the quadratic map with
// x_ξ = a0, x_η = b0 and second derivatives xx (ξξ), xy (ξη), yy (ηη).
Vec2 EulerLagrange(const Integrand& h, const Vec2& a0, const Vec2& b0, const Vec2& xx,
                   const Vec2& xy, const Vec2& yy) {
  constexpr double kStep = 1e-4;
  Vec2 p_plus, p_minus, q_plus, q_minus, dummy;
  // Along ξ: a = a0 + xx ξ, b = b0 + xy ξ. Along η: a = a0 + xy η, b = b0 + yy η.
  Gradient(h, a0 + kStep * xx, b0 + kStep * xy, p_plus, dummy);
  Gradient(h, a0 - kStep * xx, b0 - kStep * xy, p_minus, dummy);
  Gradient(h, a0 + kStep * xy, b0 + kStep * yy, dummy, q_plus);
  Gradient(h, a0 - kStep * xy, b0 - kStep * yy, dummy, q_minus);
  return (p_plus - p_minus + q_plus - q_minus) / (2 * kStep);
}

Vec2 TForm(const KnuppTMatrices& t, const Vec2& xx, const Vec2& xy, const Vec2& yy) {
  return t.t11 * xx + t.t12 * xy + t.t22 * yy;
}

double Det(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }

class KnuppPrinciplesTest : public ::testing::Test {
 protected:
  // Random well-shaped point: J > 0, O(1) derivatives.
  void Draw() {
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    do {
      a_ = Vec2(1.0 + 0.4 * u(rng_), 0.4 * u(rng_));
      b_ = Vec2(0.4 * u(rng_), 1.0 + 0.4 * u(rng_));
    } while (Det(a_, b_) < 0.3);
    xx_ = Vec2(u(rng_), u(rng_));
    xy_ = Vec2(u(rng_), u(rng_));
    yy_ = Vec2(u(rng_), u(rng_));
  }
  void ExpectMatches(const Integrand& h, const KnuppWeights& w) {
    for (int trial = 0; trial < 20; ++trial) {
      Draw();
      const Vec2 el = EulerLagrange(h, a_, b_, xx_, xy_, yy_);
      const Vec2 tf = TForm(ComputeKnuppTMatrices(a_, b_, w), xx_, xy_, yy_);
      EXPECT_NEAR((el - tf).norm(), 0.0, 1e-5 * (1.0 + el.norm())) << "trial " << trial;
    }
  }
  std::mt19937 rng_{2024};
  Vec2 a_, b_, xx_, xy_, yy_;
};

TEST_F(KnuppPrinciplesTest, LengthMatchesEulerLagrange) {
  ExpectMatches([](const Vec2& a, const Vec2& b) { return a.dot(a) + b.dot(b); },
                {1.0, 0.0, 0.0, 0.0, 0.0});
}

TEST_F(KnuppPrinciplesTest, AreaMatchesEulerLagrange) {
  ExpectMatches([](const Vec2& a, const Vec2& b) { return Det(a, b) * Det(a, b); },
                {0.0, 1.0, 0.0, 0.0, 0.0});
}

TEST_F(KnuppPrinciplesTest, OrthogonalityMatchesEulerLagrange) {
  ExpectMatches([](const Vec2& a, const Vec2& b) { return a.dot(b) * a.dot(b); },
                {0.0, 0.0, 1.0, 0.0, 0.0});
}

TEST_F(KnuppPrinciplesTest, AreaOrthogonalityMatchesEulerLagrange) {
  ExpectMatches([](const Vec2& a, const Vec2& b) { return a.dot(a) * b.dot(b); },
                {0.0, 0.0, 0.0, 0.0, 1.0});
}

TEST_F(KnuppPrinciplesTest, WeightedSumIsSumOfEulerLagrange) {
  const KnuppWeights w{1.0, 0.3, 0.2, 0.0, 0.1};
  ExpectMatches(
      [&](const Vec2& a, const Vec2& b) {
        return w.length * (a.dot(a) + b.dot(b)) + w.area * Det(a, b) * Det(a, b) +
               w.orthogonality * a.dot(b) * a.dot(b) +
               w.area_orthogonality * a.dot(a) * b.dot(b);
      },
      w);
}

TEST_F(KnuppPrinciplesTest, ScalarWinslowIsTheTrueWinslowUpToItsSpdFactor) {
  // H = trG/√detG. Full Euler–Lagrange = (trG/4) · M · (scalar form), M = (2/J)(J Jᵀ)⁻¹.
  const Integrand winslow = [](const Vec2& a, const Vec2& b) {
    return (a.dot(a) + b.dot(b)) / Det(a, b);
  };
  for (int trial = 0; trial < 20; ++trial) {
    Draw();
    Eigen::Matrix2d jac;
    jac << a_, b_;
    const Eigen::Matrix2d m = 2.0 / Det(a_, b_) * (jac * jac.transpose()).inverse();
    const Vec2 el = EulerLagrange(winslow, a_, b_, xx_, xy_, yy_);
    const Vec2 scalar =
        TForm(ComputeKnuppTMatrices(a_, b_, {0.0, 0.0, 0.0, 1.0, 0.0}), xx_, xy_, yy_);
    const Vec2 predicted = (a_.dot(a_) + b_.dot(b_)) / 4.0 * m * scalar;
    EXPECT_NEAR((el - predicted).norm(), 0.0, 1e-5 * (1.0 + el.norm())) << "trial " << trial;
  }
  // On an isotropic map the scalar Winslow equals Length; tangled, it falls back to Length.
  const KnuppTMatrices iso = ComputeKnuppTMatrices(Vec2(2, 0), Vec2(0, 2), {0, 0, 0, 1, 0});
  EXPECT_NEAR((iso.t11 - 2.0 * Eigen::Matrix2d::Identity()).norm(), 0.0, 1e-14);
  EXPECT_NEAR(iso.t12.norm(), 0.0, 1e-14);
  const KnuppTMatrices tangled =
      ComputeKnuppTMatrices(Vec2(0, 1), Vec2(1, 0), {0, 0, 0, 1, 0});  // J < 0
  EXPECT_NEAR((tangled.t22 - 2.0 * Eigen::Matrix2d::Identity()).norm(), 0.0, 1e-14);
}

TEST(KnuppPrinciplesCouplingTest, OnlyLengthAndWinslowAreUncoupled) {
  EXPECT_TRUE(IsUncoupled({1.0, 0.0, 0.0, 0.5, 0.0}));
  EXPECT_FALSE(IsUncoupled(KnuppWeights{}));
  EXPECT_FALSE(IsUncoupled({1.0, 0.0, 0.0, 0.0, 0.1}));
}

}  // namespace
}  // namespace shellsmooth
