// The face principle's size field (FaceSmoothOptions::size_field; docs/algorithms.md §2.6):
// with kInput a graded ring keeps its element sizes where kUniform (Knupp as published) pulls
// them toward the conformal spacing; the control comes from FacePatch::input_uv; a regular grid
// is unaffected; bad input positions are refused.
#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "core/smooth/face_smoother.h"
#include "tests/smooth_face/face_patches.h"

namespace shellsmooth {
namespace {

using testing::MakeGrid;
using testing::Uniform;

constexpr int kSectors = 16;
constexpr int kRings = 12;
constexpr double kRadialRatio = 1.12;  // per ring: 1.12^12 ≈ 3.9, the 4:1 refinement

// O-grid of quads around a hole of radius 1: kSectors nodes per ring, ring k at radius
// 1 + (1.12^k − 1)·δ with the first radial step δ = 0.25: the radial size grows 4:1 toward the
// rim while the tangential one grows with the radius, so the grading is not conformal (not a
// discrete harmonic map, which Length would keep). Hole and rim fixed.
FacePatch MakeGradedRing() {
  FacePatch p;
  for (int k = 0; k <= kRings; ++k) {
    const double r = 1.0 + 0.25 * (std::pow(kRadialRatio, k) - 1.0) / (kRadialRatio - 1.0);
    for (int j = 0; j < kSectors; ++j) {
      const double t = 2.0 * std::numbers::pi * j / kSectors;
      p.uv.emplace_back(r * std::cos(t), r * std::sin(t));
      p.fixed.push_back(k == 0 || k == kRings ? 1 : 0);
    }
  }
  for (int k = 0; k < kRings; ++k) {
    for (int j = 0; j < kSectors; ++j) {
      const int a = k * kSectors + j, b = k * kSectors + (j + 1) % kSectors;
      p.elements.push_back({a, a + kSectors, b + kSectors, b});  // CCW
    }
  }
  return p;
}

// Every free node moved by up to `amp` × its radial spacing (fixed seed).
void Distort(FacePatch& p, double amp) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-amp, amp);
  for (size_t i = 0; i < p.uv.size(); ++i) {
    if (p.fixed[i]) continue;
    const double h = (p.uv[i + kSectors].norm() - p.uv[i - kSectors].norm()) / 2.0;
    const double du = u(rng), dv = u(rng);
    p.uv[i] += h * Vec2(du, dv);
  }
}

double Area(const FacePatch& p, const std::array<int32_t, 4>& e) {
  const int n = e[3] < 0 ? 3 : 4;
  double a = 0.0;
  for (int c = 0; c < n; ++c) {
    const Vec2& u = p.uv[e[c]];
    const Vec2& v = p.uv[e[(c + 1) % n]];
    a += u.x() * v.y() - u.y() * v.x();
  }
  return 0.5 * a;
}

// Fraction of elements whose area in `after` is within [0.8, 1.25] × their area in `before`.
double AreaKept(const FacePatch& before, const FacePatch& after) {
  int kept = 0;
  for (const auto& e : before.elements) {
    const double r = Area(after, e) / Area(before, e);
    if (r >= 0.8 && r <= 1.25) ++kept;
  }
  return static_cast<double>(kept) / static_cast<double>(before.elements.size());
}

FaceSmoothOptions Options(SizeField size_field, FaceSmoothScheme scheme) {
  FaceSmoothOptions o;
  o.size_field = size_field;
  o.scheme = scheme;
  o.picard_iterations = 100;
  o.tolerance = 1e-6;
  return o;
}

class GradedRing : public ::testing::TestWithParam<FaceSmoothScheme> {};

TEST_P(GradedRing, InputKeepsTheGradingUniformFlattensIt) {
  const FacePatch ring = MakeGradedRing();
  FacePatch input = ring, uniform = ring;
  auto r_in = SmoothFace(input, Options(SizeField::kInput, GetParam()));
  auto r_un = SmoothFace(uniform, Options(SizeField::kUniform, GetParam()));
  ASSERT_TRUE(r_in.ok()) << r_in.status();
  ASSERT_TRUE(r_un.ok()) << r_un.status();
  const double kept_in = AreaKept(ring, input), kept_un = AreaKept(ring, uniform);
  std::printf("area kept within 0.8-1.25: input %.3f, uniform %.3f\n", kept_in, kept_un);
  // The smoothing passes of the control (kControlSmoothingPasses) cost part of the grading
  // near the fixed rings (docs/benchmarks.md "Size field"): 0.667 kept against 0.083.
  EXPECT_GE(kept_in, 0.6);
  EXPECT_LT(kept_un, 0.2);
  EXPECT_TRUE(testing::AllValid(input));
}

TEST_P(GradedRing, TheControlComesFromInputUv) {
  // Started from a distorted ring with the clean ring as input_uv, the smoothing reaches the
  // clean ring's own result: the control depends on input_uv only.
  const FacePatch ring = MakeGradedRing();
  FacePatch from_clean = ring, from_distorted = ring;
  Distort(from_distorted, 0.2);
  from_distorted.input_uv = ring.uv;
  ASSERT_TRUE(SmoothFace(from_clean, Options(SizeField::kInput, GetParam())).ok());
  ASSERT_TRUE(SmoothFace(from_distorted, Options(SizeField::kInput, GetParam())).ok());
  for (size_t i = 0; i < ring.uv.size(); ++i) {
    EXPECT_LT((from_clean.uv[i] - from_distorted.uv[i]).norm(), 1e-4) << "node " << i;
  }
}

INSTANTIATE_TEST_SUITE_P(Schemes, GradedRing,
                         ::testing::Values(FaceSmoothScheme::kLocalGaussSeidel,
                                           FaceSmoothScheme::kGlobalSystem));

TEST(SizeField, ARegularGridIsUnaffected) {
  // On a uniform grid the input's residual is zero, so the control is zero: same result.
  FacePatch a = MakeGrid(Uniform(8, 1.0), Uniform(6, 1.0));
  testing::Perturb(a, 0.2);
  a.input_uv = MakeGrid(Uniform(8, 1.0), Uniform(6, 1.0)).uv;
  FacePatch b = a;
  ASSERT_TRUE(SmoothFace(a, Options(SizeField::kInput, FaceSmoothScheme::kGlobalSystem)).ok());
  ASSERT_TRUE(SmoothFace(b, Options(SizeField::kUniform, FaceSmoothScheme::kGlobalSystem)).ok());
  for (size_t i = 0; i < a.uv.size(); ++i) EXPECT_LT((a.uv[i] - b.uv[i]).norm(), 1e-9) << i;
}

TEST(SizeField, UniformIgnoresInputUvAndBadOnesAreRefused) {
  FacePatch a = MakeGradedRing();
  Distort(a, 0.1);
  FacePatch b = a;
  b.input_uv.assign(b.uv.size(), Vec2(1.0, 2.0));
  FaceSmoothOptions o;
  ASSERT_TRUE(SmoothFace(a, o).ok());
  ASSERT_TRUE(SmoothFace(b, o).ok());
  EXPECT_EQ(a.uv, b.uv);

  FacePatch c = MakeGradedRing();
  o.size_field = SizeField::kInput;
  c.input_uv.assign(3, Vec2::Zero());
  auto r = SmoothFace(c, o);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("input positions"), std::string_view::npos) << r.status();
  c.input_uv = c.uv;
  c.input_uv[5].x() = std::nan("");
  r = SmoothFace(c, o);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("node 5 has a non-finite input position"),
            std::string_view::npos)
      << r.status();
}

}  // namespace
}  // namespace shellsmooth
