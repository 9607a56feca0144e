#include "core/smooth/face_smoother.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "tests/smooth_face/face_patches.h"

namespace shellsmooth {
namespace {

using testing::AllValid;
using testing::MakeGrid;
using testing::MakeTriangleLattice;
using testing::Perturb;
using testing::Uniform;

constexpr FaceSmoothScheme kSchemes[] = {FaceSmoothScheme::kLocalGaussSeidel,
                                         FaceSmoothScheme::kGlobalSystem};

std::string SchemeName(FaceSmoothScheme s) {
  return s == FaceSmoothScheme::kLocalGaussSeidel ? "local" : "global";
}

KnuppWeights LengthOnly() { return {1.0, 0.0, 0.0, 0.0, 0.0}; }

// Options that run the scheme to (near) full convergence.
FaceSmoothOptions Converging(FaceSmoothScheme scheme, KnuppWeights w) {
  FaceSmoothOptions o;
  o.scheme = scheme;
  o.weights = w;
  o.tolerance = 1e-13;
  o.iterative_tolerance = 1e-13;  // linear solves to round-off too (the default is 1e-11)
  o.picard_iterations = scheme == FaceSmoothScheme::kLocalGaussSeidel ? 5000 : 50;
  return o;
}

double MaxDistance(const std::vector<Vec2>& a, const std::vector<Vec2>& b) {
  double d = 0.0;
  for (size_t i = 0; i < a.size(); ++i) d = std::max(d, (a[i] - b[i]).norm());
  return d;
}

double MinTriangleAngleDeg(const FacePatch& p) {
  double best = 180.0;
  for (const auto& el : p.elements) {
    for (int c = 0; c < 3; ++c) {
      const Vec2 u = p.uv[el[(c + 1) % 3]] - p.uv[el[c]];
      const Vec2 v = p.uv[el[(c + 2) % 3]] - p.uv[el[c]];
      best = std::min(best, std::acos(u.dot(v) / (u.norm() * v.norm())) * 180.0 /
                                std::numbers::pi);
    }
  }
  return best;
}

// A mixed patch: 12×12 unit grid, every third quad split into triangles, perturbed interior
// and a wavy (fixed) boundary so that the smoothed mesh is not a trivial grid.
FacePatch MixedPatch() {
  FacePatch p = MakeGrid(Uniform(12, 1.0), Uniform(12, 1.0),
                         [](int i, int j) { return (i + 2 * j) % 3 == 0; });
  for (size_t i = 0; i < p.uv.size(); ++i) {
    if (p.fixed[i]) p.uv[i].y() += 0.3 * std::sin(0.7 * p.uv[i].x()) * (p.uv[i].y() > 6 ? 1 : -1);
  }
  Perturb(p, 0.25);
  return p;
}

TEST(FaceSmootherTest, PerturbedQuadGridReturnsToRegularGrid) {
  for (FaceSmoothScheme scheme : kSchemes) {
    const FacePatch regular = MakeGrid(Uniform(10, 2.0), Uniform(10, 2.0));
    FacePatch p = regular;
    Perturb(p, 0.6);  // 30 % of the spacing
    ASSERT_TRUE(AllValid(p));
    absl::StatusOr<FaceSmoothResult> r = SmoothFace(p, Converging(scheme, LengthOnly()));
    ASSERT_TRUE(r.ok()) << r.status();
    EXPECT_EQ(r->stop, FaceSmoothStop::kConverged) << SchemeName(scheme);
    EXPECT_LT(MaxDistance(p.uv, regular.uv), 1e-6 * 2.0) << SchemeName(scheme);
    EXPECT_EQ(r->free_nodes, 81);
    EXPECT_EQ(r->moved_nodes, 81);
    EXPECT_EQ(r->stencil_topologies, 1);
    EXPECT_TRUE(AllValid(p));
  }
}

TEST(FaceSmootherTest, DefaultWeightsKeepTheRegularGridAndConverge) {
  // The regular grid solves every principle's equations (x_ξ ⟂ x_η, all second derivatives 0).
  for (FaceSmoothScheme scheme : kSchemes) {
    const FacePatch regular = MakeGrid(Uniform(8, 1.0), Uniform(8, 1.0));
    FacePatch p = regular;
    Perturb(p, 0.2);
    FaceSmoothOptions o = Converging(scheme, KnuppWeights{});
    absl::StatusOr<FaceSmoothResult> r = SmoothFace(p, o);
    ASSERT_TRUE(r.ok()) << r.status();
    EXPECT_EQ(r->stop, FaceSmoothStop::kConverged) << SchemeName(scheme);
    EXPECT_LT(MaxDistance(p.uv, regular.uv), 1e-6) << SchemeName(scheme);
  }
}

TEST(FaceSmootherTest, TrianglePatchRelaxesToEquilateral) {
  for (FaceSmoothScheme scheme : kSchemes) {
    const FacePatch lattice = MakeTriangleLattice(5);
    FacePatch p = lattice;
    Perturb(p, 0.25);
    ASSERT_TRUE(AllValid(p));
    const double before = MinTriangleAngleDeg(p);
    absl::StatusOr<FaceSmoothResult> r = SmoothFace(p, Converging(scheme, LengthOnly()));
    ASSERT_TRUE(r.ok()) << r.status();
    EXPECT_LT(before, 45.0);
    EXPECT_GT(MinTriangleAngleDeg(p), 60.0 - 1e-5) << SchemeName(scheme);
    EXPECT_LT(MaxDistance(p.uv, lattice.uv), 1e-6) << SchemeName(scheme);
  }
}

TEST(FaceSmootherTest, WinslowKeepsStronglyGradedPatchValid) {
  // x uniform, y geometric with ratio 1.35 (first row 200× thinner than the last).
  std::vector<double> ys = {0.0};
  double h = 0.01;
  for (int j = 0; j < 18; ++j, h *= 1.35) ys.push_back(ys.back() + h);
  for (FaceSmoothScheme scheme : kSchemes) {
    FacePatch p = MakeGrid(Uniform(12, 0.2), ys);
    // Perturb each free node by 30 % of its own row spacing so the input stays valid.
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(-0.3, 0.3);
    const int nx1 = 13;
    for (size_t i = 0; i < p.uv.size(); ++i) {
      const int j = static_cast<int>(i) / nx1;
      const double du = u(rng), dv = u(rng);
      if (p.fixed[i]) continue;
      const double hy = std::min(ys[j] - ys[j - 1], ys[j + 1] - ys[j]);
      p.uv[i] += Vec2(du * 0.2, dv * hy);
    }
    ASSERT_TRUE(AllValid(p));
    FaceSmoothOptions o;
    o.scheme = scheme;
    o.weights = {0.0, 0.0, 0.0, 1.0, 0.0};
    o.picard_iterations = 30;
    absl::StatusOr<FaceSmoothResult> r = SmoothFace(p, o);
    ASSERT_TRUE(r.ok()) << r.status();
    EXPECT_TRUE(AllValid(p)) << SchemeName(scheme);
    EXPECT_GT(r->moved_nodes, 0);
    EXPECT_GT(r->iterations, 0);
    // Grid lines stay untangled: along every column y increases, along every row x does.
    for (int j = 1; j < static_cast<int>(ys.size()); ++j) {
      for (int i = 1; i < nx1; ++i) {
        EXPECT_GT(p.uv[j * nx1 + i].y(), p.uv[(j - 1) * nx1 + i].y());
        EXPECT_GT(p.uv[j * nx1 + i].x(), p.uv[j * nx1 + i - 1].x());
      }
    }
  }
}

TEST(FaceSmootherTest, BothSchemesAgreeOnTheLinearLengthProblem) {
  FacePatch local = MixedPatch();
  FacePatch global = local;
  ASSERT_TRUE(AllValid(local));
  absl::StatusOr<FaceSmoothResult> rl =
      SmoothFace(local, Converging(FaceSmoothScheme::kLocalGaussSeidel, LengthOnly()));
  absl::StatusOr<FaceSmoothResult> rg =
      SmoothFace(global, Converging(FaceSmoothScheme::kGlobalSystem, LengthOnly()));
  ASSERT_TRUE(rl.ok()) << rl.status();
  ASSERT_TRUE(rg.ok()) << rg.status();
  EXPECT_EQ(rl->stop, FaceSmoothStop::kConverged);
  EXPECT_EQ(rg->stop, FaceSmoothStop::kConverged);
  EXPECT_LE(rg->iterations, 2);  // linear problem: one solve, one confirming iteration
  EXPECT_GE(rl->stencil_topologies, 3);
  EXPECT_LT(MaxDistance(local.uv, global.uv), 1e-8);
  EXPECT_TRUE(AllValid(local));
  EXPECT_TRUE(AllValid(global));
}

TEST(FaceSmootherTest, BothSchemesAgreeOnTheCoupledProblemAtConvergence) {
  // Default weights (Length + Area + Orthogonality, 2×2-coupled): the schemes solve the same
  // nonlinear equations, so their Picard fixed points coincide.
  FacePatch local = MixedPatch();
  FacePatch global = local;
  FaceSmoothOptions ol = Converging(FaceSmoothScheme::kLocalGaussSeidel, KnuppWeights{});
  FaceSmoothOptions og = Converging(FaceSmoothScheme::kGlobalSystem, KnuppWeights{});
  absl::StatusOr<FaceSmoothResult> rl = SmoothFace(local, ol);
  absl::StatusOr<FaceSmoothResult> rg = SmoothFace(global, og);
  ASSERT_TRUE(rl.ok() && rg.ok());
  EXPECT_EQ(rl->stop, FaceSmoothStop::kConverged);
  EXPECT_EQ(rg->stop, FaceSmoothStop::kConverged);
  EXPECT_LT(MaxDistance(local.uv, global.uv), 1e-8);
}

// Σ over interior grid nodes of g12² (central differences) on an (nx+1)-wide grid patch.
double SumG12Squared(const FacePatch& p, int nx1) {
  double s = 0.0;
  for (size_t k = 0; k < p.uv.size(); ++k) {
    if (p.fixed[k]) continue;
    const Vec2 a = (p.uv[k + 1] - p.uv[k - 1]) / 2.0;
    const Vec2 b = (p.uv[k + nx1] - p.uv[k - nx1]) / 2.0;
    s += a.dot(b) * a.dot(b);
  }
  return s;
}

double QuadAreaRatio(const FacePatch& p) {
  double lo = 1e300, hi = 0.0;
  for (const auto& el : p.elements) {
    double area = 0.0;
    for (int c = 0; c < 4; ++c) {
      const Vec2& u = p.uv[el[c]];
      const Vec2& v = p.uv[el[(c + 1) % 4]];
      area += 0.5 * (u.x() * v.y() - u.y() * v.x());
    }
    lo = std::min(lo, area);
    hi = std::max(hi, area);
  }
  return hi / lo;
}

TEST(FaceSmootherTest, EachPrincipleImprovesWhatItMeasures) {
  for (FaceSmoothScheme scheme : kSchemes) {
    // Orthogonality on a sheared, bent domain: Σ g12² falls as its weight grows.
    FacePatch sheared = MakeGrid(Uniform(10, 1.0), Uniform(10, 1.0));
    for (Vec2& q : sheared.uv) {
      q.x() += 0.6 * q.y();
      q.y() += 0.015 * q.x() * q.x();
    }
    double previous = 1e300;
    for (double w : {0.0, 0.2, 0.5, 2.0}) {
      FacePatch p = sheared;
      FaceSmoothOptions o = Converging(scheme, {1.0, 0.0, w, 0.0, 0.0});
      o.picard_iterations = scheme == FaceSmoothScheme::kGlobalSystem ? 50 : 400;
      o.tolerance = 1e-9;
      ASSERT_TRUE(SmoothFace(p, o).ok());
      const double g12 = SumG12Squared(p, 11);
      EXPECT_LT(g12, previous) << SchemeName(scheme) << " orthogonality weight " << w;
      previous = g12;
      EXPECT_TRUE(AllValid(p));
    }
    // Area on a patch graded in x: the largest/smallest element area ratio falls.
    std::vector<double> xs = {0.0};
    double h = 0.2;
    for (int i = 0; i < 10; ++i, h *= 1.3) xs.push_back(xs.back() + h);
    const FacePatch graded = MakeGrid(xs, Uniform(10, 1.0));
    previous = 1e300;
    for (double w : {0.0, 0.2, 0.5}) {
      FacePatch p = graded;
      FaceSmoothOptions o = Converging(scheme, {1.0, w, 0.0, 0.0, 0.0});
      o.picard_iterations = scheme == FaceSmoothScheme::kGlobalSystem ? 50 : 400;
      o.tolerance = 1e-9;
      ASSERT_TRUE(SmoothFace(p, o).ok());
      const double ratio = QuadAreaRatio(p);
      EXPECT_LT(ratio, previous) << SchemeName(scheme) << " area weight " << w;
      previous = ratio;
      EXPECT_TRUE(AllValid(p));
    }
  }
}

TEST(FaceSmootherTest, ScaleInvariant) {
  for (FaceSmoothScheme scheme : kSchemes) {
    FacePatch p = MixedPatch();
    FacePatch big = p;
    for (Vec2& q : big.uv) q *= 1000.0;
    FaceSmoothOptions o;  // default (coupled) weights, mean-edge reference length
    o.scheme = scheme;
    o.picard_iterations = 6;
    absl::StatusOr<FaceSmoothResult> r1 = SmoothFace(p, o);
    absl::StatusOr<FaceSmoothResult> r2 = SmoothFace(big, o);
    ASSERT_TRUE(r1.ok() && r2.ok());
    EXPECT_EQ(r1->iterations, r2->iterations);
    EXPECT_NEAR(r2->max_move, 1000.0 * r1->max_move, 1e-9 * 1000.0 * r1->max_move);
    double err = 0.0;
    for (size_t i = 0; i < p.uv.size(); ++i) {
      err = std::max(err, (big.uv[i] / 1000.0 - p.uv[i]).norm());
    }
    EXPECT_LT(err, 1e-9) << SchemeName(scheme);  // patch size ~12, spacing 1
    EXPECT_GT(r1->moved_nodes, 100);
  }
}

// A quad with two edges on one straight boundary curve (uv taken from casting_ribs_large, face
// 118): its corner at the middle boundary node has zero signed area up to rounding: positive
// in model units, exactly zero in the parametrisation of the model scaled by 1000. The fixed-aware
// check skips that corner (it cannot change), so the element is valid at every scale.
TEST(FaceSmootherTest, CornerOfThreeFixedNodesDoesNotDecideValidity) {
  const std::vector<Vec2> uv = {{78.667484746199207, 307.75055707357654},
                                {78.667484746199207, 315.5879023025318},
                                {78.667484746199193, 324.00236648098632},
                                {77.874326473319968, 315.91389056155526}};
  const std::array<int32_t, 4> quad = {0, 1, 2, 3};
  const std::vector<uint8_t> fixed = {1, 1, 1, 0};
  // The same nodes in the parametrisation of the model scaled by 1000 (as computed there).
  const std::vector<Vec2> scaled = {{78667.484746199174, 307750.557073579},
                                    {78667.484746199174, 315587.90230253438},
                                    {78667.484746199174, 324002.36648098892},
                                    {77874.326473319947, 315913.89056155772}};
  // The plain check is decided by rounding (this is what made the local scheme differ by
  // 1.07e-4 of the diagonal between the model and its 1000× copy).
  EXPECT_TRUE(IsElementValidInUv(uv, quad));
  EXPECT_FALSE(IsElementValidInUv(scaled, quad));
  EXPECT_TRUE(IsElementValidInUv(uv, quad, fixed));
  EXPECT_TRUE(IsElementValidInUv(scaled, quad, fixed));
  // A corner with a free node is still tested: move the free node across the boundary.
  std::vector<Vec2> folded = uv;
  folded[3].x() = 79.5;
  EXPECT_FALSE(IsElementValidInUv(folded, quad, fixed));
  // Every node fixed: nothing can change, nothing is tested.
  EXPECT_TRUE(IsElementValidInUv(folded, quad, std::vector<uint8_t>{1, 1, 1, 1}));
  EXPECT_FALSE(IsElementValidInUv(folded, quad, std::vector<uint8_t>{}));
}

TEST(FaceSmootherTest, FixedNodesNeverMove) {
  for (FaceSmoothScheme scheme : kSchemes) {
    FacePatch p = MixedPatch();
    // Also fix a few interior nodes.
    for (int i : {40, 41, 77, 100}) p.fixed[i] = 1;
    const FacePatch before = p;
    FaceSmoothOptions o;
    o.scheme = scheme;
    absl::StatusOr<FaceSmoothResult> r = SmoothFace(p, o);
    ASSERT_TRUE(r.ok()) << r.status();
    for (size_t i = 0; i < p.uv.size(); ++i) {
      if (p.fixed[i]) {
        EXPECT_EQ(p.uv[i], before.uv[i]) << "node " << i;
      }
    }
    EXPECT_GT(r->moved_nodes, 0);
    EXPECT_TRUE(AllValid(p));
  }
}

// One free node inside a thin L-shaped ring of six fixed nodes. The Laplacian target (the
// average of the ring) lies outside the L, so an unconstrained solve inverts elements.
FacePatch LShapedFan() {
  FacePatch p;
  p.uv = {{-0.75, -0.75}, {-1, -1}, {9, -1}, {9, -0.5}, {-0.5, -0.5}, {-0.5, 9}, {-1, 9}};
  p.fixed = {0, 1, 1, 1, 1, 1, 1};
  for (int m = 1; m <= 6; ++m) p.elements.push_back({0, m, m % 6 + 1, -1});
  return p;
}

TEST(FaceSmootherTest, ValidInValidOutWhenTheUnconstrainedSolutionInverts) {
  {
    FacePatch p = LShapedFan();
    ASSERT_TRUE(AllValid(p));
    Vec2 avg = Vec2::Zero();
    for (int m = 1; m <= 6; ++m) avg += p.uv[m] / 6.0;
    p.uv[0] = avg;
    ASSERT_FALSE(AllValid(p)) << "the construction must invert without the check";
  }
  for (FaceSmoothScheme scheme : kSchemes) {
    FacePatch p = LShapedFan();
    FaceSmoothOptions o;
    o.scheme = scheme;
    o.weights = LengthOnly();
    o.picard_iterations = 1;
    absl::StatusOr<FaceSmoothResult> r = SmoothFace(p, o);
    ASSERT_TRUE(r.ok()) << r.status();
    EXPECT_TRUE(AllValid(p)) << SchemeName(scheme);
    EXPECT_GT(r->shortened_moves + r->rejected_moves, 0) << SchemeName(scheme);
    // The step toward (2.5, 2.5) was halved to 1/16: the node stays inside the L's corner.
    EXPECT_NEAR(p.uv[0].x(), -0.75 + 3.25 / 16, 1e-12) << SchemeName(scheme);
    EXPECT_NEAR(p.uv[0].y(), -0.75 + 3.25 / 16, 1e-12) << SchemeName(scheme);
  }
  // With no halvings allowed the move is refused outright and nothing changes.
  for (FaceSmoothScheme scheme : kSchemes) {
    FacePatch p = LShapedFan();
    FaceSmoothOptions o;
    o.scheme = scheme;
    o.max_step_halvings = 0;
    o.picard_iterations = 3;
    absl::StatusOr<FaceSmoothResult> r = SmoothFace(p, o);
    ASSERT_TRUE(r.ok()) << r.status();
    EXPECT_EQ(p.uv[0], Vec2(-0.75, -0.75)) << SchemeName(scheme);
    EXPECT_EQ(r->rejected_moves, 1) << SchemeName(scheme);
    EXPECT_EQ(r->moved_nodes, 0);
    EXPECT_EQ(r->iterations, 1);
    EXPECT_EQ(r->stop, FaceSmoothStop::kConverged);  // nothing could move: max_move = 0
  }
}

// A C-shaped annular sector (320°, radii 1..3) meshed by 6 × 6 coarse quads. Length smoothing
// pulls the nodes toward the concave inner rim: the unconstrained solve folds elements there.
FacePatch CShapedSector() {
  FacePatch p = MakeGrid(Uniform(6, 1.0), Uniform(6, 1.0));
  for (Vec2& q : p.uv) {
    const double th = q.x() / 6.0 * 320.0 * std::numbers::pi / 180.0;
    const double r = 1.0 + 2.0 * q.y() / 6.0;
    q = Vec2(r * std::cos(th), r * std::sin(th));
  }
  for (auto& el : p.elements) std::swap(el[1], el[3]);  // (θ, r) → (u, v) reverses orientation
  return p;
}

TEST(FaceSmootherTest, GlobalBacktrackingOnConcaveSector) {
  for (FaceSmoothScheme scheme : kSchemes) {
    for (KnuppWeights w : {LengthOnly(), KnuppWeights{}}) {
      FacePatch p = CShapedSector();
      ASSERT_TRUE(AllValid(p));
      FaceSmoothOptions o;
      o.scheme = scheme;
      o.weights = w;
      o.picard_iterations = 1;
      absl::StatusOr<FaceSmoothResult> r = SmoothFace(p, o);
      ASSERT_TRUE(r.ok()) << r.status();
      EXPECT_TRUE(AllValid(p)) << SchemeName(scheme);
      // Backtracking only triggers on an element the unconstrained step would invert.
      EXPECT_GT(r->shortened_moves + r->rejected_moves, 0) << SchemeName(scheme);
      EXPECT_GT(r->moved_nodes, 0);
      // Many more iterations: still valid.
      o.picard_iterations = 20;
      r = SmoothFace(p, o);
      ASSERT_TRUE(r.ok()) << r.status();
      EXPECT_TRUE(AllValid(p)) << SchemeName(scheme);
    }
  }
}

TEST(FaceSmootherTest, LayersRestrictTheMovedSet) {
  for (FaceSmoothScheme scheme : kSchemes) {
    FacePatch p = MakeGrid(Uniform(20, 1.0), Uniform(20, 1.0));
    Perturb(p, 0.3);
    const FacePatch before = p;
    FaceSmoothOptions o;
    o.scheme = scheme;
    o.free_layers = 2;
    absl::StatusOr<FaceSmoothResult> r = SmoothFace(p, o);
    ASSERT_TRUE(r.ok()) << r.status();
    // Layers 1 and 2 of a 21×21 grid: rings of 19² − 17² = 72 and 17² − 15² = 64 nodes.
    EXPECT_EQ(r->free_nodes, 72 + 64);
    int moved_inner = 0, moved_ring = 0;
    for (int j = 0; j <= 20; ++j) {
      for (int i = 0; i <= 20; ++i) {
        const int layer = std::min({i, j, 20 - i, 20 - j});
        const bool moved = p.uv[j * 21 + i] != before.uv[j * 21 + i];
        if (layer > 2) moved_inner += moved ? 1 : 0;
        if (layer == 1 || layer == 2) moved_ring += moved ? 1 : 0;
      }
    }
    EXPECT_EQ(moved_inner, 0) << SchemeName(scheme);
    EXPECT_EQ(moved_ring, r->moved_nodes);
    EXPECT_GT(moved_ring, 100);
    EXPECT_TRUE(AllValid(p));

    FacePatch none = before;
    o.free_layers = 0;
    r = SmoothFace(none, o);
    ASSERT_TRUE(r.ok());
    EXPECT_EQ(r->stop, FaceSmoothStop::kNoFreeNodes);
    EXPECT_EQ(none.uv, before.uv);

    // Distance 2.5 along element edges. Perturbed axis edges are >= 1 - 2*0.3 = 0.4 long, so
    // a node of layer >= 7 is more than 2.8 from every fixed node; every edge is shorter than
    // 1.71, so all layer-1 nodes are within reach.
    FacePatch dist = before;
    o.free_layers = -1;
    o.free_distance = 2.5;
    r = SmoothFace(dist, o);
    ASSERT_TRUE(r.ok());
    for (size_t i = 0; i < dist.uv.size(); ++i) {
      const int ii = static_cast<int>(i) % 21, jj = static_cast<int>(i) / 21;
      const int layer = std::min({ii, jj, 20 - ii, 20 - jj});
      if (layer >= 7) {
        EXPECT_EQ(dist.uv[i], before.uv[i]) << "node " << i;
      }
    }
    EXPECT_GE(r->free_nodes, 72);
    EXPECT_TRUE(AllValid(dist));
    EXPECT_LT(r->free_nodes, 19 * 19);
  }
}

TEST(FaceSmootherTest, ValenceFiveNodeReturnsToCentre) {
  for (FaceSmoothScheme scheme : kSchemes) {
    FacePatch p;
    p.uv.push_back({0.3, -0.2});
    p.fixed.push_back(0);
    for (int m = 0; m < 5; ++m) {
      const double th = 0.4 + 2 * std::numbers::pi * m / 5;
      p.uv.emplace_back(std::cos(th), std::sin(th));
      p.fixed.push_back(1);
    }
    for (int m = 1; m <= 5; ++m) p.elements.push_back({0, m, m % 5 + 1, -1});
    absl::StatusOr<FaceSmoothResult> r = SmoothFace(p, Converging(scheme, KnuppWeights{}));
    ASSERT_TRUE(r.ok()) << r.status();
    EXPECT_LT(p.uv[0].norm(), 1e-8) << SchemeName(scheme);
    EXPECT_EQ(r->stop, FaceSmoothStop::kConverged);
  }
}

TEST(FaceSmootherTest, ValenceThreeNodesTriangleAndQuadFans) {
  for (FaceSmoothScheme scheme : kSchemes) {
    // Three triangles: the free node goes to the centroid of the ring (isotropic stencil).
    FacePatch tri;
    tri.uv = {{0.5, 0.1}, {0, 0}, {2, 0}, {1, 3}};
    tri.fixed = {0, 1, 1, 1};
    tri.elements = {{0, 1, 2, -1}, {0, 2, 3, -1}, {0, 3, 1, -1}};
    absl::StatusOr<FaceSmoothResult> r = SmoothFace(tri, Converging(scheme, KnuppWeights{}));
    ASSERT_TRUE(r.ok()) << r.status();
    EXPECT_LT((tri.uv[0] - Vec2(1.0, 1.0)).norm(), 1e-8) << SchemeName(scheme);

    // Three quads around a node: a hexagon; the regular configuration is the solution.
    FacePatch quad;
    quad.uv.push_back({0.2, 0.15});
    quad.fixed.push_back(0);
    for (int m = 0; m < 6; ++m) {
      const double th = std::numbers::pi / 3 * m;
      quad.uv.emplace_back(2.0 * std::cos(th), 2.0 * std::sin(th));
      quad.fixed.push_back(1);
    }
    // Edge neighbours 1, 3, 5; opposite corners 2, 4, 6.
    quad.elements = {{0, 1, 2, 3}, {0, 3, 4, 5}, {0, 5, 6, 1}};
    r = SmoothFace(quad, Converging(scheme, KnuppWeights{}));
    ASSERT_TRUE(r.ok()) << r.status();
    EXPECT_LT(quad.uv[0].norm(), 1e-8) << SchemeName(scheme);
    EXPECT_TRUE(AllValid(quad));
  }
}

TEST(FaceSmootherTest, ExtraValidityCallbackIsRespected) {
  for (FaceSmoothScheme scheme : kSchemes) {
    FacePatch p = MakeGrid(Uniform(6, 1.0), Uniform(6, 1.0));
    Perturb(p, 0.3);
    const FacePatch before = p;
    int calls = 0;
    // Refuses any element one of whose nodes left its input position.
    const ElementValidityFn unchanged = [&](int32_t e) {
      ++calls;
      const auto& el = p.elements[e];
      for (int c = 0; c < 4; ++c) {
        if (p.uv[el[c]] != before.uv[el[c]]) return false;
      }
      return true;
    };
    FaceSmoothOptions o;
    o.scheme = scheme;
    o.picard_iterations = 2;
    absl::StatusOr<FaceSmoothResult> r = SmoothFace(p, o, unchanged);
    ASSERT_TRUE(r.ok()) << r.status();
    EXPECT_GT(calls, 0);
    EXPECT_EQ(p.uv, before.uv) << SchemeName(scheme);
    EXPECT_EQ(r->moved_nodes, 0);
    // Every free node's move is refused; nothing moved, so the first iteration converges.
    EXPECT_EQ(r->rejected_moves, 25) << SchemeName(scheme);
    EXPECT_EQ(r->iterations, 1);
  }
}

TEST(FaceSmootherTest, CancelledBeforeTheFirstIteration) {
  FacePatch p = MakeGrid(Uniform(4, 1.0), Uniform(4, 1.0));
  Perturb(p, 0.2);
  const FacePatch before = p;
  CancellationToken token;
  token.Cancel();
  absl::StatusOr<FaceSmoothResult> r = SmoothFace(p, FaceSmoothOptions{}, {}, &token);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->stop, FaceSmoothStop::kCancelled);
  EXPECT_EQ(r->iterations, 0);
  EXPECT_EQ(p.uv, before.uv);
}

TEST(FaceSmootherTest, BadInputIsAnErrorNamingTheCulprit) {
  FacePatch p = MakeGrid(Uniform(3, 1.0), Uniform(3, 1.0));
  {
    FacePatch q = p;
    q.elements[2][1] = 99;
    absl::StatusOr<FaceSmoothResult> r = SmoothFace(q, FaceSmoothOptions{});
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.status().code(), absl::StatusCode::kInvalidArgument);
    EXPECT_NE(r.status().message().find("element 2"), std::string::npos);
  }
  {
    FacePatch q = p;
    q.fixed[1] = 0;  // a boundary node left free: its fan is open
    const FacePatch before = q;
    absl::StatusOr<FaceSmoothResult> r = SmoothFace(q, FaceSmoothOptions{});
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.status().code(), absl::StatusCode::kFailedPrecondition);
    EXPECT_NE(r.status().message().find("node 1"), std::string::npos);
    EXPECT_EQ(q.uv, before.uv);
  }
  {
    FacePatch q = p;
    q.fixed.pop_back();
    EXPECT_FALSE(SmoothFace(q, FaceSmoothOptions{}).ok());
  }
  {
    FaceSmoothOptions o;
    o.weights = {0.0, 0.01, 0.01, 0.0, 0.0};
    EXPECT_FALSE(SmoothFace(p, o).ok());
    o = FaceSmoothOptions{};
    o.scheme = FaceSmoothScheme::kGlobalSystem;
    o.relaxation = 1.5;
    EXPECT_FALSE(SmoothFace(p, o).ok());
  }
  {
    FacePatch q = p;
    q.uv[5].x() = std::nan("");
    EXPECT_FALSE(SmoothFace(q, FaceSmoothOptions{}).ok());
  }
}

TEST(FaceSmootherTest, IterativeSolverMatchesDirectSolver) {
  FacePatch direct = MixedPatch();
  FacePatch iterative = direct;
  FaceSmoothOptions o;
  o.scheme = FaceSmoothScheme::kGlobalSystem;
  o.picard_iterations = 4;
  o.tolerance = 0.0;
  ASSERT_TRUE(SmoothFace(direct, o).ok());
  o.direct_solver_max_nonzeros = 0;  // force BiCGSTAB
  o.iterative_tolerance = 1e-13;
  ASSERT_TRUE(SmoothFace(iterative, o).ok());
  EXPECT_LT(MaxDistance(direct.uv, iterative.uv), 1e-8);
}

}  // namespace
}  // namespace shellsmooth
