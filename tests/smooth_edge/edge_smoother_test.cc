// Tests of the tangent-constrained Laplacian edge smoother (core/smooth/edge_smoother.h).
#include "core/smooth/edge_smoother.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>
#include <vector>

namespace shellsmooth {
namespace {

constexpr double kPi = std::numbers::pi;

// A small mesh graph built in code: positions + undirected element edges -> CSR.
struct TestMesh {
  std::vector<Vec3> xyz;
  std::vector<std::vector<int32_t>> nbrs;
  std::vector<int32_t> offsets;
  std::vector<int32_t> indices;

  int32_t Add(const Vec3& p) {
    xyz.push_back(p);
    nbrs.emplace_back();
    return static_cast<int32_t>(xyz.size()) - 1;
  }
  void Edge(int32_t a, int32_t b) {
    nbrs[static_cast<size_t>(a)].push_back(b);
    nbrs[static_cast<size_t>(b)].push_back(a);
  }
  NodeAdjacency Csr() {
    offsets.assign(1, 0);
    indices.clear();
    for (const auto& list : nbrs) {
      indices.insert(indices.end(), list.begin(), list.end());
      offsets.push_back(static_cast<int32_t>(indices.size()));
    }
    return NodeAdjacency{offsets, indices};
  }
  int32_t size() const { return static_cast<int32_t>(xyz.size()); }
};

// Writes a result's chain positions into the global position array.
void Apply(const std::vector<EdgeChain>& chains, const EdgeSmoothResult& result,
           std::vector<Vec3>& xyz) {
  for (size_t c = 0; c < chains.size(); ++c) {
    for (size_t k = 0; k < result.chains[c].xyz.size(); ++k) {
      xyz[static_cast<size_t>(chains[c].nodes[k])] = result.chains[c].xyz[k];
    }
  }
}

double MaxMove(const EdgeSmoothResult& result) {
  double m = 0.0;
  for (const auto& c : result.chains) m = std::max(m, c.max_move);
  return m;
}

// Closest point on a polyline (test helper, brute force).
Vec3 ClosestOnPolyline(const std::vector<Vec3>& poly, const Vec3& x) {
  Vec3 best = poly.front();
  double best_d = std::numeric_limits<double>::infinity();
  for (size_t k = 0; k + 1 < poly.size(); ++k) {
    const Vec3 d = poly[k + 1] - poly[k];
    const double tau = std::clamp((x - poly[k]).dot(d) / d.squaredNorm(), 0.0, 1.0);
    const Vec3 q = poly[k] + tau * d;
    const double dist = (x - q).squaredNorm();
    if (dist < best_d) {
      best_d = dist;
      best = q;
    }
  }
  return best;
}

// Straight chain along x with the given node abscissae; chain = all nodes in order.
TestMesh LineMesh(const std::vector<double>& xs) {
  TestMesh mesh;
  for (double x : xs) mesh.Add(Vec3(x, 0.0, 0.0));
  for (int32_t k = 0; k + 1 < mesh.size(); ++k) mesh.Edge(k, k + 1);
  return mesh;
}

EdgeChain WholeChain(const TestMesh& mesh, int32_t count) {
  EdgeChain chain;
  for (int32_t k = 0; k < count; ++k) chain.nodes.push_back(k);
  (void)mesh;
  return chain;
}

// Ladder: chain A (y = 0) and chain B (y = 1), rungs A_k–B_k, face nodes F_k at y = −1 joined
// to A_k (fixed neighbours), slightly perturbed in 3D. Chains share no node.
struct Ladder {
  TestMesh mesh;
  std::vector<EdgeChain> chains;
};
Ladder MakeLadder(int n, uint32_t seed) {
  Ladder l;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> jitter(-0.3, 0.3);
  std::vector<int32_t> a, b, f;
  for (int k = 0; k < n; ++k) {
    const double x = k + (k > 0 && k + 1 < n ? jitter(rng) : 0.0);
    a.push_back(l.mesh.Add(Vec3(x, 0.02 * jitter(rng), 0.05 * std::sin(0.7 * k))));
  }
  for (int k = 0; k < n; ++k) {
    const double x = k + (k > 0 && k + 1 < n ? jitter(rng) : 0.0);
    b.push_back(l.mesh.Add(Vec3(x, 1.0 + 0.02 * jitter(rng), 0.05 * std::cos(0.5 * k))));
  }
  for (int k = 0; k < n; ++k) f.push_back(l.mesh.Add(Vec3(k + jitter(rng), -1.0, 0.1)));
  for (int k = 0; k + 1 < n; ++k) {
    l.mesh.Edge(a[static_cast<size_t>(k)], a[static_cast<size_t>(k) + 1]);
    l.mesh.Edge(b[static_cast<size_t>(k)], b[static_cast<size_t>(k) + 1]);
    l.mesh.Edge(f[static_cast<size_t>(k)], f[static_cast<size_t>(k) + 1]);
  }
  for (int k = 0; k < n; ++k) {
    l.mesh.Edge(a[static_cast<size_t>(k)], b[static_cast<size_t>(k)]);
    l.mesh.Edge(a[static_cast<size_t>(k)], f[static_cast<size_t>(k)]);
  }
  l.chains.push_back(EdgeChain{a, false});
  l.chains.push_back(EdgeChain{b, false});
  return l;
}

class SchemeTest : public ::testing::TestWithParam<EdgeSmoothScheme> {};

// Uneven spacing on a straight curve equalises over outer iterations (driver loop emulated,
// projection = dropping y and z).
TEST_P(SchemeTest, StraightLineEqualisesSpacing) {
  const std::vector<double> xs = {0.0, 0.1, 0.5, 0.6, 2.0, 2.2, 4.5, 5.0, 7.5, 8.0, 10.0};
  TestMesh mesh = LineMesh(xs);
  std::vector<EdgeChain> chains = {WholeChain(mesh, mesh.size())};
  EdgeSmoothOptions opt;
  opt.scheme = GetParam();
  opt.neighbours = EdgeNeighbours::kChainOnly;
  opt.weights = EdgeWeights::kUniform;
  opt.gauss_seidel_sweeps = 5;
  auto smoother = EdgeSmoother::Create(chains, {}, mesh.size(), mesh.xyz, {}, opt);
  ASSERT_TRUE(smoother.ok()) << smoother.status();
  std::vector<Vec3> xyz = mesh.xyz;
  int iterations = 0;
  for (; iterations < 2000; ++iterations) {
    auto r = smoother->Smooth(xyz);
    ASSERT_TRUE(r.ok()) << r.status();
    EXPECT_EQ(r->chains[0].fixed.front(), 1);
    EXPECT_EQ(r->chains[0].fixed.back(), 1);
    Apply(chains, *r, xyz);
    for (Vec3& p : xyz) p.tail<2>().setZero();  // projection onto the line
    if (MaxMove(*r) < 1e-12) break;
  }
  EXPECT_LT(iterations, 2000);
  const double h = 10.0 / (static_cast<double>(xs.size()) - 1.0);
  for (size_t k = 0; k + 1 < xs.size(); ++k) {
    EXPECT_NEAR(xyz[k + 1].x() - xyz[k].x(), h, 1e-9) << "edge " << k;
  }
  EXPECT_EQ(xyz.front().x(), 0.0);
  EXPECT_EQ(xyz.back().x(), 10.0);
}

// Nodes on a circular arc, smoothed and projected onto a fine polyline of the arc: the arc
// lengths equalise and the nodes stay on the arc.
TEST_P(SchemeTest, CircularArcEqualisesArcLength) {
  const double radius = 3.0;
  const double arc = 2.0 * kPi / 3.0;
  std::vector<Vec3> fine;
  const int fine_segments = 4000;
  for (int k = 0; k <= fine_segments; ++k) {
    const double phi = arc * k / fine_segments;
    fine.emplace_back(radius * std::cos(phi), radius * std::sin(phi), 0.0);
  }
  const std::vector<double> phis = {0.0, 0.05, 0.1, 0.5, 0.55, 1.2, 1.3, 1.9, arc};
  TestMesh mesh;
  for (double phi : phis) mesh.Add(Vec3(radius * std::cos(phi), radius * std::sin(phi), 0.0));
  for (int32_t k = 0; k + 1 < mesh.size(); ++k) mesh.Edge(k, k + 1);
  std::vector<EdgeChain> chains = {WholeChain(mesh, mesh.size())};
  EdgeSmoothOptions opt;
  opt.scheme = GetParam();
  opt.neighbours = EdgeNeighbours::kChainOnly;
  opt.weights = EdgeWeights::kUniform;
  opt.gauss_seidel_sweeps = 5;
  auto smoother = EdgeSmoother::Create(chains, mesh.Csr(), mesh.size(), mesh.xyz, {}, opt);
  ASSERT_TRUE(smoother.ok()) << smoother.status();
  std::vector<Vec3> xyz = mesh.xyz;
  int iterations = 0;
  for (; iterations < 3000; ++iterations) {
    auto r = smoother->Smooth(xyz);
    ASSERT_TRUE(r.ok()) << r.status();
    ASSERT_EQ(r->stats.fixed_angle, 0);
    Apply(chains, *r, xyz);
    for (Vec3& p : xyz) p = ClosestOnPolyline(fine, p);
    if (MaxMove(*r) < 1e-11) break;
  }
  EXPECT_LT(iterations, 3000);
  const double sagitta = radius * (1.0 - std::cos(0.5 * arc / fine_segments));
  const double step = arc / (static_cast<double>(phis.size()) - 1.0);
  for (size_t k = 0; k < xyz.size(); ++k) {
    EXPECT_NEAR(xyz[k].norm(), radius, sagitta + 1e-12) << "node " << k;
    EXPECT_NEAR(std::atan2(xyz[k].y(), xyz[k].x()), step * static_cast<double>(k), 1e-5)
        << "node " << k;
  }
}

// θ_max rule: a node where the chain turns to a 60° angle prev–node–next stays put; a node at
// 100° moves.
TEST_P(SchemeTest, ThetaMaxHoldsSharpCorner) {
  const Vec3 corner(2.0, 0.0, 0.0);
  const Vec3 leg = Vec3(std::cos(kPi - kPi / 3.0), std::sin(kPi - kPi / 3.0), 0.0);  // 60°
  TestMesh mesh;
  mesh.Add(Vec3(0.0, 0.0, 0.0));
  mesh.Add(Vec3(0.3, 0.0, 0.0));
  mesh.Add(corner);
  mesh.Add(corner + 0.4 * leg);
  mesh.Add(corner + 2.0 * leg);
  for (int32_t k = 0; k + 1 < mesh.size(); ++k) mesh.Edge(k, k + 1);
  std::vector<EdgeChain> chains = {WholeChain(mesh, mesh.size())};
  EdgeSmoothOptions opt;
  opt.scheme = GetParam();
  opt.neighbours = EdgeNeighbours::kChainOnly;
  auto r = SmoothEdgeChains(chains, mesh.Csr(), mesh.xyz, opt);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(r->stats.fixed_angle, 1);
  EXPECT_EQ(r->chains[0].fixed[2], 1);
  EXPECT_EQ(r->chains[0].xyz[2], corner);
  EXPECT_GT((r->chains[0].xyz[1] - mesh.xyz[1]).norm(), 0.1);

  // Same chain opened to 100°: the middle node is free and moves.
  const Vec3 leg100 =
      Vec3(std::cos(kPi - 100.0 * kPi / 180.0), std::sin(kPi - 100.0 * kPi / 180.0), 0.0);
  mesh.xyz[3] = corner + 0.4 * leg100;
  mesh.xyz[4] = corner + 2.0 * leg100;
  mesh.xyz[2] = corner + Vec3(-0.5, 0.0, 0.0);
  r = SmoothEdgeChains(chains, mesh.Csr(), mesh.xyz, opt);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(r->stats.fixed_angle, 0);
  EXPECT_EQ(r->chains[0].fixed[2], 0);
  EXPECT_GT((r->chains[0].xyz[2] - mesh.xyz[2]).norm(), 1e-3);
}

// min_edge_length: a move that would shorten an element edge below the limit is shortened.
TEST_P(SchemeTest, MinEdgeLengthHonoured) {
  TestMesh mesh = LineMesh({0.0, 0.2, 2.0, 3.0});
  std::vector<EdgeChain> chains = {WholeChain(mesh, mesh.size())};
  EdgeSmoothOptions opt;
  opt.scheme = GetParam();
  opt.neighbours = EdgeNeighbours::kChainOnly;
  opt.weights = EdgeWeights::kUniform;
  opt.beta = 0.0;
  opt.min_edge_length = 1.2;
  auto r = SmoothEdgeChains(chains, mesh.Csr(), mesh.xyz, opt);
  ASSERT_TRUE(r.ok()) << r.status();
  const auto& x = r->chains[0].xyz;
  // Unconstrained, node 1 would go to 1.0 and node 2 stay at 2.0 (edge 1–2: 1.8 -> 1.0); the
  // checks keep every edge that got shorter at or above 1.2.
  for (size_t k = 0; k + 1 < x.size(); ++k) {
    const double before = mesh.xyz[k + 1].x() - mesh.xyz[k].x();
    const double after = x[k + 1].x() - x[k].x();
    if (after < before) {
      EXPECT_GE(after, 1.2 - 1e-12) << "edge " << k;
    }
  }
  EXPECT_GT(x[1].x(), 0.2);  // still moved
  EXPECT_GE(r->stats.shortened_moves, 1);
  // Relative move of node 1 = |move| / mean(0.2, 1.8); it is the chain's largest.
  EXPECT_NEAR(r->chains[0].max_move_rel, (x[1].x() - 0.2) / 1.0, 1e-12);
}

// The validity callback refuses moves: a node that may not move keeps its position; a node
// limited to a half line stops inside it.
TEST_P(SchemeTest, ValidityCallbackRefusesMove) {
  TestMesh mesh = LineMesh({0.0, 0.5, 0.6, 0.7, 2.0, 5.0});
  std::vector<EdgeChain> chains = {WholeChain(mesh, mesh.size())};
  EdgeSmoothOptions opt;
  opt.scheme = GetParam();
  opt.neighbours = EdgeNeighbours::kChainOnly;
  opt.weights = EdgeWeights::kUniform;
  const Vec3 frozen = mesh.xyz[2];
  opt.validity = [frozen](int32_t node, const Vec3& candidate, std::span<const Vec3>) {
    if (node == 2) return candidate == frozen;
    if (node == 4) return candidate.x() <= 2.5;
    return true;
  };
  auto r = SmoothEdgeChains(chains, mesh.Csr(), mesh.xyz, opt);
  ASSERT_TRUE(r.ok()) << r.status();
  const auto& x = r->chains[0].xyz;
  EXPECT_EQ(x[2], frozen);
  EXPECT_LE(x[4].x(), 2.5);
  EXPECT_GT(x[4].x(), 2.0);
  EXPECT_GE(r->stats.refused_moves, 1);
  EXPECT_GE(r->stats.shortened_moves, 1);
  EXPECT_GT(x[3].x(), 0.7);  // others still move
}

// A check that couples two moving nodes (edge 2–3 may not exceed 0.6): each node's move alone
// passes, both together fail — the final state must pass every node's check.
TEST_P(SchemeTest, ValidityCouplingTwoMovingNodes) {
  TestMesh mesh = LineMesh({0.0, 1.0, 2.0, 2.3, 3.3, 4.3});
  std::vector<EdgeChain> chains = {WholeChain(mesh, mesh.size())};
  EdgeSmoothOptions opt;
  opt.scheme = GetParam();
  opt.neighbours = EdgeNeighbours::kChainOnly;
  opt.weights = EdgeWeights::kUniform;
  auto edge23_ok = [](int32_t node, const Vec3& candidate, std::span<const Vec3> xyz) {
    if (node == 2) return (xyz[3] - candidate).norm() <= 0.6;
    if (node == 3) return (candidate - xyz[2]).norm() <= 0.6;
    return true;
  };
  opt.validity = edge23_ok;
  auto r = SmoothEdgeChains(chains, mesh.Csr(), mesh.xyz, opt);
  ASSERT_TRUE(r.ok()) << r.status();
  std::vector<Vec3> final_xyz = mesh.xyz;
  Apply(chains, *r, final_xyz);
  EXPECT_LE((final_xyz[3] - final_xyz[2]).norm(), 0.6 + 1e-12);
  for (int32_t k = 0; k < mesh.size(); ++k) {
    EXPECT_TRUE(edge23_ok(k, final_xyz[static_cast<size_t>(k)], final_xyz)) << "node " << k;
  }
  EXPECT_GT((final_xyz[3] - final_xyz[2]).norm(), 0.3);  // the edge still grew
  EXPECT_EQ(r->stats.unresolved_nodes, 0);
}

// Closed loop without any fixed node: solvable (β > 0) and equalises over iterations.
TEST_P(SchemeTest, ClosedLoopWithoutFixedNode) {
  const double radius = 2.0;
  std::vector<double> phis;
  for (int k = 0; k < 12; ++k) phis.push_back(2.0 * kPi * k / 12.0 + 0.15 * std::sin(3.0 * k));
  TestMesh mesh;
  for (double phi : phis) mesh.Add(Vec3(radius * std::cos(phi), radius * std::sin(phi), 1.0));
  for (int32_t k = 0; k < mesh.size(); ++k) mesh.Edge(k, (k + 1) % mesh.size());
  EdgeChain loop = WholeChain(mesh, mesh.size());
  loop.closed = true;
  loop.nodes.push_back(0);  // repeated first node is accepted
  std::vector<EdgeChain> chains = {loop};
  EdgeSmoothOptions opt;
  opt.scheme = GetParam();
  opt.weights = EdgeWeights::kUniform;
  opt.gauss_seidel_sweeps = 5;
  auto smoother = EdgeSmoother::Create(chains, mesh.Csr(), mesh.size(), mesh.xyz, {}, opt);
  ASSERT_TRUE(smoother.ok()) << smoother.status();
  ASSERT_EQ(smoother->chains()[0].nodes.size(), 12u);
  chains = smoother->chains();
  std::vector<Vec3> xyz = mesh.xyz;
  for (int it = 0; it < 3000; ++it) {
    auto r = smoother->Smooth(xyz);
    ASSERT_TRUE(r.ok()) << r.status();
    ASSERT_EQ(r->stats.free_nodes, 12);
    Apply(chains, *r, xyz);
    for (Vec3& p : xyz) {  // projection onto the exact circle
      const Vec3 c(0.0, 0.0, 1.0);
      p = c + radius * (p - c).normalized();
    }
    if (MaxMove(*r) < 1e-12) break;
  }
  for (int32_t k = 0; k < mesh.size(); ++k) {
    const Vec3& p = xyz[static_cast<size_t>(k)];
    const Vec3& q = xyz[static_cast<size_t>((k + 1) % mesh.size())];
    EXPECT_NEAR((q - p).norm(), 2.0 * radius * std::sin(kPi / 12.0), 1e-8) << "edge " << k;
  }
}

INSTANTIATE_TEST_SUITE_P(Schemes, SchemeTest,
                         ::testing::Values(EdgeSmoothScheme::kLocalGaussSeidel,
                                           EdgeSmoothScheme::kGlobalSystem),
                         [](const auto& test_param) {
                           return test_param.param == EdgeSmoothScheme::kGlobalSystem ? "Global"
                                                                                      : "Local";
                         });

// With α = 1/ℓ_initial² and chain-only neighbours the 1D fixed point has edge lengths
// proportional to ℓ_initial² (documented property: these weights do not equalise spacing).
TEST(EdgeSmoother, InverseSquareWeightsFixedPoint) {
  const std::vector<double> xs = {0.0, 1.0, 1.5, 3.0, 3.5, 5.0};
  TestMesh mesh = LineMesh(xs);
  std::vector<EdgeChain> chains = {WholeChain(mesh, mesh.size())};
  EdgeSmoothOptions opt;
  opt.neighbours = EdgeNeighbours::kChainOnly;
  auto smoother = EdgeSmoother::Create(chains, {}, mesh.size(), mesh.xyz, {}, opt);
  ASSERT_TRUE(smoother.ok()) << smoother.status();
  std::vector<Vec3> xyz = mesh.xyz;
  for (int it = 0; it < 200; ++it) {
    auto r = smoother->Smooth(xyz);
    ASSERT_TRUE(r.ok()) << r.status();
    Apply(chains, *r, xyz);
    if (MaxMove(*r) < 1e-13) break;
  }
  double ratio0 = 0.0;
  for (size_t k = 0; k + 1 < xs.size(); ++k) {
    const double l0 = xs[k + 1] - xs[k];
    const double ratio = (xyz[k + 1].x() - xyz[k].x()) / (l0 * l0);
    if (k == 0) ratio0 = ratio;
    EXPECT_NEAR(ratio, ratio0, 1e-9 * ratio0) << "edge " << k;
  }
}

// Capped weights: a chain along x (spacing 1) with an ordinary element layer below (face nodes
// one spacing away) smooths exactly as with α = 1; a fan apex joined to most chain nodes by long
// edges almost parallel to the chain (a sliver's fan triangles) pulls every one of them toward it
// with α = 1, but hardly at all with the capped weights.
TEST(EdgeSmoother, CappedWeightsIgnoreAFanApexKeepOrdinaryNeighbours) {
  // Chain positions after one converged smoothing call; apex: add the far node.
  const auto smooth = [](EdgeSmoothScheme scheme, EdgeWeights weights, bool apex) {
    TestMesh mesh = LineMesh({0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0, 10.0});
    std::vector<EdgeChain> chains = {WholeChain(mesh, mesh.size())};
    for (int32_t k = 0; k <= 10; ++k) {
      // Face nodes slightly off their chain node's abscissa, so the layer does pull.
      const int32_t f = mesh.Add(Vec3(k + 0.3 * std::sin(1.7 * k), -1.0, 0.0));
      mesh.Edge(k, f);
      if (k > 0) mesh.Edge(f - 1, f);
    }
    if (apex) {
      const int32_t far = mesh.Add(Vec3(14.0, 0.3, 0.0));
      for (int32_t k = 1; k <= 9; ++k) mesh.Edge(k, far);
    }
    EdgeSmoothOptions opt;
    opt.scheme = scheme;
    opt.gauss_seidel_sweeps = 500;
    opt.gauss_seidel_rel_tolerance = 1e-15;
    opt.weights = weights;
    auto r = SmoothEdgeChains(chains, mesh.Csr(), mesh.xyz, opt);
    EXPECT_TRUE(r.ok()) << r.status();
    return r.ok() ? r->chains[0].xyz : std::vector<Vec3>{};
  };
  const auto largest_difference = [](const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
    double d = 0.0;
    for (size_t k = 0; k < a.size() && k < b.size(); ++k) d = std::max(d, (a[k] - b[k]).norm());
    return d;
  };
  for (EdgeSmoothScheme scheme :
       {EdgeSmoothScheme::kGlobalSystem, EdgeSmoothScheme::kLocalGaussSeidel}) {
    const auto uniform = smooth(scheme, EdgeWeights::kUniform, false);
    const auto capped = smooth(scheme, EdgeWeights::kCappedInverseSquare, false);
    ASSERT_EQ(capped.size(), 11u);
    const auto start = LineMesh({0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0, 10.0}).xyz;
    EXPECT_GT(largest_difference(uniform, start), 0.05);    // the layer moves the chain ...
    EXPECT_LT(largest_difference(uniform, capped), 1e-12);  // ... alike: every α is 1
    const double dragged_uniform =
        largest_difference(smooth(scheme, EdgeWeights::kUniform, true), uniform);
    const double dragged_capped =
        largest_difference(smooth(scheme, EdgeWeights::kCappedInverseSquare, true), capped);
    EXPECT_GT(dragged_uniform, 2.0) << "α = 1: the far node drags the chain by spacings";
    EXPECT_LT(dragged_capped, 0.3);  // measured 5.5 and 0.26
    EXPECT_LT(dragged_capped, dragged_uniform / 10.0);
    std::printf("[ %s ] far node drags the chain by %.3f (α = 1) / %.3f (capped)\n",
                scheme == EdgeSmoothScheme::kGlobalSystem ? "global" : "local", dragged_uniform,
                dragged_capped);
  }
}

// Global solve equals converged Gauss–Seidel (two coupled chains + fixed face neighbours).
TEST(EdgeSmoother, GlobalEqualsConvergedGaussSeidel) {
  Ladder l = MakeLadder(12, 7);
  EdgeSmoothOptions opt;
  opt.scheme = EdgeSmoothScheme::kGlobalSystem;
  auto global = SmoothEdgeChains(l.chains, l.mesh.Csr(), l.mesh.xyz, opt);
  ASSERT_TRUE(global.ok()) << global.status();
  EXPECT_EQ(global->stats.solver, EdgeLinearSolver::kSuperLu);
  EXPECT_EQ(global->stats.free_nodes, 20);
  EXPECT_LT(global->stats.solver_residual, 1e-13);
  opt.scheme = EdgeSmoothScheme::kLocalGaussSeidel;
  opt.gauss_seidel_sweeps = 100000;
  opt.gauss_seidel_rel_tolerance = 1e-15;
  auto local = SmoothEdgeChains(l.chains, l.mesh.Csr(), l.mesh.xyz, opt);
  ASSERT_TRUE(local.ok()) << local.status();
  EXPECT_LT(local->stats.gauss_seidel_sweeps, 100000);
  double max_move = 0.0;
  for (size_t c = 0; c < 2; ++c) {
    max_move = std::max(max_move, global->chains[c].max_move);
    for (size_t k = 0; k < l.chains[c].nodes.size(); ++k) {
      EXPECT_LT((global->chains[c].xyz[k] - local->chains[c].xyz[k]).norm(), 1e-9)
          << "chain " << c << " node " << k;
    }
  }
  EXPECT_GT(max_move, 0.05);  // a real move, not a trivial agreement
}

// face_follow changes the step, not the fixed point: iterate plain calls (face nodes held, the
// positions of one call feeding the next) to the fixed point; there a call with face_follow
// moves nothing either, while from the start it takes larger steps at nodes with face
// neighbours.
TEST(EdgeSmoother, FaceFollowKeepsTheFixedPoint) {
  for (EdgeSmoothScheme scheme :
       {EdgeSmoothScheme::kGlobalSystem, EdgeSmoothScheme::kLocalGaussSeidel}) {
    Ladder l = MakeLadder(12, 5);
    EdgeSmoothOptions plain;
    plain.scheme = scheme;
    plain.gauss_seidel_sweeps = 100000;
    plain.gauss_seidel_rel_tolerance = 1e-15;
    plain.beta = 0.0;  // a fixed point of repeated calls needs no pull towards x0
    EdgeSmoothOptions follow = plain;
    follow.face_follow = 0.5;
    auto first_plain = SmoothEdgeChains(l.chains, l.mesh.Csr(), l.mesh.xyz, plain);
    auto first_follow = SmoothEdgeChains(l.chains, l.mesh.Csr(), l.mesh.xyz, follow);
    ASSERT_TRUE(first_plain.ok() && first_follow.ok());
    // Chain a (index 0) has face neighbours: its steps grow; at least one differs clearly.
    double grown = 0.0;
    for (size_t k = 1; k + 1 < l.chains[0].nodes.size(); ++k) {
      const Vec3 x0 = l.mesh.xyz[static_cast<size_t>(l.chains[0].nodes[k])];
      grown = std::max(grown, (first_follow->chains[0].xyz[k] - x0).norm() -
                                  (first_plain->chains[0].xyz[k] - x0).norm());
    }
    EXPECT_GT(grown, 1e-3);
    std::vector<Vec3> xyz = l.mesh.xyz;
    double move = 1.0;
    for (int it = 0; it < 2000 && move > 1e-13; ++it) {
      auto r = SmoothEdgeChains(l.chains, l.mesh.Csr(), xyz, plain);
      ASSERT_TRUE(r.ok()) << r.status();
      move = MaxMove(*r);
      for (size_t c = 0; c < l.chains.size(); ++c) {
        for (size_t k = 0; k < l.chains[c].nodes.size(); ++k) {
          xyz[static_cast<size_t>(l.chains[c].nodes[k])] = r->chains[c].xyz[k];
        }
      }
    }
    ASSERT_LE(move, 1e-13);
    auto at_fixed_point = SmoothEdgeChains(l.chains, l.mesh.Csr(), xyz, follow);
    ASSERT_TRUE(at_fixed_point.ok());
    EXPECT_LT(MaxMove(*at_fixed_point), 1e-11);
  }
}

// Over-relaxed Gauss–Seidel converges to the same positions as plain Gauss–Seidel, in fewer
// sweeps.
TEST(EdgeSmoother, GaussSeidelRelaxationSameResultFewerSweeps) {
  Ladder l = MakeLadder(30, 3);
  EdgeSmoothOptions opt;
  opt.scheme = EdgeSmoothScheme::kLocalGaussSeidel;
  opt.gauss_seidel_sweeps = 100000;
  opt.gauss_seidel_rel_tolerance = 1e-14;
  auto plain = SmoothEdgeChains(l.chains, l.mesh.Csr(), l.mesh.xyz, opt);
  opt.gauss_seidel_relaxation = 1.5;
  auto sor = SmoothEdgeChains(l.chains, l.mesh.Csr(), l.mesh.xyz, opt);
  ASSERT_TRUE(plain.ok() && sor.ok());
  for (size_t c = 0; c < l.chains.size(); ++c) {
    for (size_t k = 0; k < l.chains[c].nodes.size(); ++k) {
      EXPECT_LT((plain->chains[c].xyz[k] - sor->chains[c].xyz[k]).norm(), 1e-10);
    }
  }
  EXPECT_LT(sor->stats.gauss_seidel_sweeps, plain->stats.gauss_seidel_sweeps);
  opt.gauss_seidel_relaxation = 2.0;
  EXPECT_FALSE(SmoothEdgeChains(l.chains, l.mesh.Csr(), l.mesh.xyz, opt).ok());
}

// Results do not change when the model is scaled by 1000 (and moved).
TEST(EdgeSmoother, ScaleInvariance) {
  for (EdgeSmoothScheme scheme :
       {EdgeSmoothScheme::kGlobalSystem, EdgeSmoothScheme::kLocalGaussSeidel}) {
    for (EdgeWeights weights :
         {EdgeWeights::kInverseInitialLengthSquared, EdgeWeights::kCappedInverseSquare}) {
      Ladder l = MakeLadder(10, 11);
      EdgeSmoothOptions opt;
      opt.scheme = scheme;
      opt.weights = weights;
      opt.gauss_seidel_sweeps = 3;
      auto a = SmoothEdgeChains(l.chains, l.mesh.Csr(), l.mesh.xyz, opt);
      ASSERT_TRUE(a.ok()) << a.status();
      const Vec3 shift(12.5, -3.0, 7.0);
      std::vector<Vec3> scaled = l.mesh.xyz;
      for (Vec3& p : scaled) p = 1000.0 * p + shift;
      auto b = SmoothEdgeChains(l.chains, l.mesh.Csr(), scaled, opt);
      ASSERT_TRUE(b.ok()) << b.status();
      for (size_t c = 0; c < 2; ++c) {
        EXPECT_NEAR(b->chains[c].max_move, 1000.0 * a->chains[c].max_move,
                    1e-9 * 1000.0 * a->chains[c].max_move);
        for (size_t k = 0; k < l.chains[c].nodes.size(); ++k) {
          const Vec3 expect = 1000.0 * a->chains[c].xyz[k] + shift;
          EXPECT_LT((b->chains[c].xyz[k] - expect).norm(), 1e-9 * 1000.0)
              << "chain " << c << " node " << k;
        }
      }
    }
  }
}

// The null-space n×n solve equals the full KKT (5n) system of the stacked Eq. (8) + (3), (4).
TEST(EdgeSmoother, NullSpaceMatchesFullKkt) {
  Ladder l = MakeLadder(6, 3);
  NodeAdjacency adj = l.mesh.Csr();
  EdgeSmoothOptions opt;
  opt.scheme = EdgeSmoothScheme::kGlobalSystem;
  opt.beta = 0.01;
  auto r = SmoothEdgeChains(l.chains, adj, l.mesh.xyz, opt);
  ASSERT_TRUE(r.ok()) << r.status();
  // Free nodes: chain interiors (all straight enough).
  std::vector<int32_t> free_nodes;
  std::vector<int32_t> unknown(l.mesh.xyz.size(), -1);
  std::vector<Vec3> t;
  for (const EdgeChain& c : l.chains) {
    for (size_t k = 1; k + 1 < c.nodes.size(); ++k) {
      unknown[static_cast<size_t>(c.nodes[k])] = static_cast<int32_t>(free_nodes.size());
      free_nodes.push_back(c.nodes[k]);
      t.push_back((l.mesh.xyz[static_cast<size_t>(c.nodes[k + 1])] -
                   l.mesh.xyz[static_cast<size_t>(c.nodes[k - 1])])
                      .normalized());
    }
  }
  ASSERT_EQ(r->stats.free_nodes, static_cast<int32_t>(free_nodes.size()));
  const int n = static_cast<int>(free_nodes.size());
  Eigen::MatrixXd kkt = Eigen::MatrixXd::Zero(5 * n, 5 * n);
  Eigen::VectorXd rhs = Eigen::VectorXd::Zero(5 * n);
  for (int i = 0; i < n; ++i) {
    const size_t node = static_cast<size_t>(free_nodes[static_cast<size_t>(i)]);
    const Vec3& x0 = l.mesh.xyz[node];
    double sum_alpha = 0.0;
    Vec3 r_i = Vec3::Zero();
    for (int32_t j : l.mesh.nbrs[node]) {
      const Vec3& xj = l.mesh.xyz[static_cast<size_t>(j)];
      const double alpha = 1.0 / (xj - x0).squaredNorm();
      sum_alpha += alpha;
      const int32_t u = unknown[static_cast<size_t>(j)];
      if (u >= 0) {
        kkt.block<3, 3>(3 * i, 3 * u) -= alpha * Eigen::Matrix3d::Identity();
      } else {
        r_i += alpha * xj;
      }
    }
    const double beta = opt.beta * sum_alpha;
    kkt.block<3, 3>(3 * i, 3 * i) += (sum_alpha + beta) * Eigen::Matrix3d::Identity();
    r_i += beta * x0;
    rhs.segment<3>(3 * i) = r_i;
    // Frame n1, n2 ⟂ t (docs/algorithms.md §3.2).
    const Vec3& ti = t[static_cast<size_t>(i)];
    int axis = 0;
    ti.cwiseAbs().minCoeff(&axis);
    const Vec3 n1 = ti.cross(Vec3::Unit(axis)).normalized();
    const Vec3 n2 = ti.cross(n1);
    Eigen::Matrix<double, 3, 2> frame;
    frame << n1, n2;
    kkt.block<3, 2>(3 * i, 3 * n + 2 * i) = frame;
    kkt.block<2, 3>(3 * n + 2 * i, 3 * i) = frame.transpose();
    rhs.segment<2>(3 * n + 2 * i) = frame.transpose() * x0;
  }
  const Eigen::VectorXd sol = kkt.fullPivLu().solve(rhs);
  ASSERT_LT((kkt * sol - rhs).norm(), 1e-10 * rhs.norm());
  std::vector<Vec3> got = l.mesh.xyz;
  Apply(l.chains, *r, got);
  for (int i = 0; i < n; ++i) {
    const size_t node = static_cast<size_t>(free_nodes[static_cast<size_t>(i)]);
    EXPECT_LT((got[node] - sol.segment<3>(3 * i)).norm(), 1e-10) << "free node " << i;
  }
}

// Second call with an unchanged free set reuses the pattern and SuperLU's ordering, and gives
// the same answer as a fresh factorisation.
TEST(EdgeSmoother, PatternReuseMatchesFreshFactorisation) {
  Ladder l = MakeLadder(15, 5);
  NodeAdjacency adj = l.mesh.Csr();
  EdgeSmoothOptions opt;
  auto smoother = EdgeSmoother::Create(l.chains, adj, l.mesh.size(), l.mesh.xyz, {}, opt);
  ASSERT_TRUE(smoother.ok()) << smoother.status();
  auto first = smoother->Smooth(l.mesh.xyz);
  ASSERT_TRUE(first.ok()) << first.status();
  EXPECT_FALSE(first->stats.pattern_reused);
  std::vector<Vec3> x1 = l.mesh.xyz;
  Apply(l.chains, *first, x1);
  auto second = smoother->Smooth(x1);
  ASSERT_TRUE(second.ok()) << second.status();
  EXPECT_TRUE(second->stats.pattern_reused);
  EXPECT_LT(second->stats.solver_residual, 1e-13);
  auto fresh_smoother = EdgeSmoother::Create(l.chains, adj, l.mesh.size(), l.mesh.xyz, {}, opt);
  ASSERT_TRUE(fresh_smoother.ok());
  auto fresh = fresh_smoother->Smooth(x1);
  ASSERT_TRUE(fresh.ok());
  EXPECT_FALSE(fresh->stats.pattern_reused);
  for (size_t c = 0; c < 2; ++c) {
    for (size_t k = 0; k < l.chains[c].nodes.size(); ++k) {
      EXPECT_LT((second->chains[c].xyz[k] - fresh->chains[c].xyz[k]).norm(), 1e-12);
    }
  }
  // A changed free set (a locked node through inactive chain B) rebuilds the pattern.
  const std::vector<uint8_t> active = {1, 0};
  auto third = smoother->Smooth(x1, active);
  ASSERT_TRUE(third.ok());
  EXPECT_FALSE(third->stats.pattern_reused);
  EXPECT_EQ(third->chains[1].max_move, 0.0);
  EXPECT_GT(third->chains[0].max_move, 0.0);
}

// The other back ends (LDLᵀ; CG for a symmetric graph, BiCGSTAB otherwise) match SuperLU.
TEST(EdgeSmoother, IterativeSolversMatchDirect) {
  Ladder l = MakeLadder(20, 9);
  for (bool symmetric : {true, false}) {
    if (!symmetric) {
      // Drop B_5 -> A_5 from B_5's list only: the neighbour graph becomes non-symmetric.
      const int32_t a5 = l.chains[0].nodes[5];
      auto& list = l.mesh.nbrs[static_cast<size_t>(l.chains[1].nodes[5])];
      list.erase(std::find(list.begin(), list.end(), a5));
    }
    NodeAdjacency adj = l.mesh.Csr();
    EdgeSmoothOptions opt;
    auto direct = SmoothEdgeChains(l.chains, adj, l.mesh.xyz, opt);
    ASSERT_TRUE(direct.ok()) << direct.status();
    EXPECT_EQ(direct->stats.solver, EdgeLinearSolver::kSuperLu);
    opt.direct_solver = EdgeDirectSolver::kSimplicialLdlt;
    auto ldlt = SmoothEdgeChains(l.chains, adj, l.mesh.xyz, opt);
    ASSERT_TRUE(ldlt.ok()) << ldlt.status();
    // LDLᵀ only for a symmetric graph; SuperLU otherwise.
    EXPECT_EQ(ldlt->stats.solver,
              symmetric ? EdgeLinearSolver::kSimplicialLdlt : EdgeLinearSolver::kSuperLu);
    opt.direct_solver_max_nonzeros = 0;
    auto iterative = SmoothEdgeChains(l.chains, adj, l.mesh.xyz, opt);
    ASSERT_TRUE(iterative.ok()) << iterative.status();
    EXPECT_EQ(iterative->stats.solver,
              symmetric ? EdgeLinearSolver::kConjugateGradient : EdgeLinearSolver::kBiCgStab);
    EXPECT_GT(iterative->stats.solver_iterations, 0);
    for (size_t c = 0; c < 2; ++c) {
      for (size_t k = 0; k < l.chains[c].nodes.size(); ++k) {
        EXPECT_LT((direct->chains[c].xyz[k] - iterative->chains[c].xyz[k]).norm(), 1e-9);
        EXPECT_LT((direct->chains[c].xyz[k] - ldlt->chains[c].xyz[k]).norm(), 1e-12);
      }
    }
  }
}

// Locked nodes and nodes on two chains are fixed and do not move.
TEST(EdgeSmoother, CallerAndSharedNodesFixed) {
  TestMesh mesh = LineMesh({0.0, 0.1, 0.3, 2.0, 2.1, 4.0, 4.1, 6.0});
  // Chain 0 = nodes 0..5, chain 1 = nodes 4..7: node 4 on both (interior of chain 0).
  std::vector<EdgeChain> chains = {EdgeChain{{0, 1, 2, 3, 4, 5}, false},
                                   EdgeChain{{4, 5, 6, 7}, false}};
  // Node 5 is on both chains too (end of chain 0, interior of chain 1).
  std::vector<uint8_t> locked(static_cast<size_t>(mesh.size()), 0);
  locked[2] = 1;
  EdgeSmoothOptions opt;
  opt.neighbours = EdgeNeighbours::kChainOnly;
  auto smoother = EdgeSmoother::Create(chains, mesh.Csr(), mesh.size(), mesh.xyz, locked, opt);
  ASSERT_TRUE(smoother.ok()) << smoother.status();
  auto r = smoother->Smooth(mesh.xyz);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(r->chains[0].xyz[2], mesh.xyz[2]);
  EXPECT_EQ(r->chains[0].xyz[4], mesh.xyz[4]);
  EXPECT_EQ(r->chains[0].xyz[5], mesh.xyz[5]);
  EXPECT_EQ(r->chains[1].xyz[1], mesh.xyz[5]);
  EXPECT_EQ(r->chains[0].fixed[2], 1);
  EXPECT_EQ(r->stats.fixed_end, 4);     // nodes 0 and 5 of chain 0, 4 and 7 of chain 1
  EXPECT_EQ(r->stats.fixed_caller, 3);  // locked node 2; node 4 in chain 0, node 5 in chain 1
  EXPECT_EQ(r->stats.free_nodes, 3);    // nodes 1, 3 (chain 0) and 6 (chain 1)
  EXPECT_GT((r->chains[0].xyz[1] - mesh.xyz[1]).norm(), 0.0);
}

// A node that has come to coincide with a chain neighbour has no tangent: it is fixed.
TEST(EdgeSmoother, UndefinedTangentFixesNode) {
  TestMesh mesh = LineMesh({0.0, 1.0, 2.0, 3.0, 4.0});
  std::vector<EdgeChain> chains = {WholeChain(mesh, mesh.size())};
  EdgeSmoothOptions opt;
  opt.neighbours = EdgeNeighbours::kChainOnly;
  auto smoother = EdgeSmoother::Create(chains, {}, mesh.size(), mesh.xyz, {}, opt);
  ASSERT_TRUE(smoother.ok()) << smoother.status();
  std::vector<Vec3> xyz = mesh.xyz;
  xyz[2] = xyz[1];
  auto r = smoother->Smooth(xyz);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(r->stats.fixed_tangent, 2);  // node 1 (next coincides) and node 2 (prev coincides)
  EXPECT_EQ(r->chains[0].xyz[1], xyz[1]);
  EXPECT_EQ(r->chains[0].xyz[2], xyz[2]);
  EXPECT_EQ(r->stats.free_nodes, 1);
  // Wrong number of activity flags.
  const std::vector<uint8_t> flags = {1, 1};
  EXPECT_EQ(smoother->Smooth(xyz, flags).status().code(), absl::StatusCode::kInvalidArgument);
}

TEST(EdgeSmoother, BadInputIsAnError) {
  TestMesh mesh = LineMesh({0.0, 1.0, 2.0, 3.0});
  NodeAdjacency adj = mesh.Csr();
  EdgeSmoothOptions opt;
  // Node out of range.
  auto r =
      SmoothEdgeChains(std::vector<EdgeChain>{EdgeChain{{0, 1, 9}, false}}, adj, mesh.xyz, opt);
  EXPECT_EQ(r.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(r.status().message().find("node 9"), std::string::npos) << r.status();
  // Consecutive chain nodes without an element edge.
  r = SmoothEdgeChains(std::vector<EdgeChain>{EdgeChain{{0, 2, 3}, false}}, adj, mesh.xyz, opt);
  EXPECT_EQ(r.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(r.status().message().find("element edge"), std::string::npos) << r.status();
  // Malformed CSR.
  std::vector<int32_t> bad_offsets = {0, 1, 2};
  r = SmoothEdgeChains(std::vector<EdgeChain>{EdgeChain{{0, 1, 2}, false}},
                       NodeAdjacency{bad_offsets, mesh.indices}, mesh.xyz, opt);
  EXPECT_EQ(r.status().code(), absl::StatusCode::kInvalidArgument);
  // Coincident initial positions (α undefined).
  std::vector<Vec3> coincident = mesh.xyz;
  coincident[2] = coincident[1];
  r = SmoothEdgeChains(std::vector<EdgeChain>{EdgeChain{{0, 1, 2, 3}, false}}, adj, coincident,
                       opt);
  EXPECT_EQ(r.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(r.status().message().find("coincides"), std::string::npos) << r.status();
  // Non-finite current positions.
  auto smoother =
      EdgeSmoother::Create({EdgeChain{{0, 1, 2, 3}, false}}, adj, mesh.size(), mesh.xyz, {}, opt);
  ASSERT_TRUE(smoother.ok());
  std::vector<Vec3> nan_xyz = mesh.xyz;
  nan_xyz[1].x() = std::numeric_limits<double>::quiet_NaN();
  auto s = smoother->Smooth(nan_xyz);
  EXPECT_EQ(s.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(s.status().message().find("mesh node 1"), std::string::npos) << s.status();
  // Wrong sizes and bad options.
  EXPECT_FALSE(smoother->Smooth(std::span<const Vec3>(mesh.xyz).first(2)).ok());
  opt.beta = -1.0;
  EXPECT_FALSE(
      SmoothEdgeChains(std::vector<EdgeChain>{EdgeChain{{0, 1, 2}, false}}, adj, mesh.xyz, opt)
          .ok());
  opt.beta = 0.0005;
  opt.weights = EdgeWeights::kCappedInverseSquare;
  opt.capped_length_ratio = 0.0;
  auto capped =
      SmoothEdgeChains(std::vector<EdgeChain>{EdgeChain{{0, 1, 2}, false}}, adj, mesh.xyz, opt);
  EXPECT_EQ(capped.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(capped.status().message().find("capped_length_ratio"), std::string::npos)
      << capped.status();
}

}  // namespace
}  // namespace shellsmooth
