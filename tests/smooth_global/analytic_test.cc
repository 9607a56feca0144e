// Driver-level analytic tests of global smoothing: small meshes and
// faceted B-reps built in code (MshDocument → BuildBrep / BuildShellMesh → PrepareGeometry →
// SmoothMesh) whose smoothed result is known in closed form:
// - nodes on a straight curve equalise their spacing;
// - nodes on a circular arc (the boundary of a quarter-cylinder strip, a fine polyline)
//   equalise their arc length and stay on the arc;
// - a perturbed structured quad patch on a plane returns to the grid;
// - the θ_max rule holds a sharp corner (a 60° turn of a curve that is not a B-rep vertex);
// - the local and global schemes agree on a linear (planar) case;
// - a curve node's move counts against its spacing along the curve;
// - a fan apex above the face-node valence limit is held (the limit off: it moves).
//
// Every model is one four-sided surface (points 1..4, curves 1: bottom 1→2, 2: right 2→3,
// 3: top 3→4, 4: left 4→1), a structured grid of gx × gy cells mapped into 3D by a function.
// The geometry is that grid triangulated; the mesh is an nx × ny quad grid whose nodes sit on
// nodes of the geometry grid (so they lie exactly on the facets and on the curve polylines),
// chosen by a function (perturbations are offsets in geometry grid steps).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <numbers>
#include <utility>
#include <vector>

#include "core/brep/brep_builder.h"
#include "core/geometry/prepared_geometry.h"
#include "core/mesh/mesh_builder.h"
#include "core/pipeline/smooth_mesh.h"
#include "gtest/gtest.h"
#include "tests/model_builder/msh_fixtures.h"

namespace shellsmooth {
namespace {

using testing::AddGrid;
using testing::DocBuilder;
using testing::FourSidedDocument;
using testing::FourSidedGrid;
using testing::Grid;
using testing::GridLine;
using testing::kPoint;

using GridMap = std::function<Vec3(int, int)>;            // geometry grid node → xyz
using NodePlace = std::function<std::pair<int, int>(int, int)>;  // mesh (i, j) → grid (I, J)

struct Model {
  std::shared_ptr<const PreparedGeometry> geometry;
  ShellMesh mesh;
  int nx = 0, ny = 0;
  // Mesh node index of grid node (i, j).
  int32_t Node(int i, int j) const {
    return mesh.node_index.at(static_cast<int64_t>(1 + i + j * (nx + 1)));
  }
};

// Geometry: gx × gy grid of `map`, triangulated. Mesh: nx × ny quads, node (i, j) at grid
// node place(i, j).
Model BuildModel(int gx, int gy, const GridMap& map, int nx, int ny, const NodePlace& place) {
  Model m;
  m.nx = nx;
  m.ny = ny;
  auto brep = BuildBrep(FourSidedDocument(FourSidedGrid(gx, gy, map), false), "geometry");
  EXPECT_TRUE(brep.ok()) << brep.status();
  if (!brep.ok()) return m;
  auto geometry = PrepareGeometry(std::move(*brep));
  EXPECT_TRUE(geometry.ok()) << geometry.status();
  if (!geometry.ok()) return m;
  m.geometry = *geometry;
  const Grid mesh_grid = FourSidedGrid(nx, ny, [&](int i, int j) {
    const auto [I, J] = place(i, j);
    return map(I, J);
  });
  auto mesh = BuildShellMesh(FourSidedDocument(mesh_grid, true), "mesh");
  EXPECT_TRUE(mesh.ok()) << mesh.status();
  if (mesh.ok()) m.mesh = std::move(*mesh);
  return m;
}

SmoothOptions TightOptions(SmoothScheme scheme) {
  SmoothOptions o;
  o.global.scheme = scheme;
  o.global.hermite_lift = false;
  o.global.convergence = 1e-4;
  o.global.iterations = 60;
  o.global.face_picard_iterations = 20;
  return o;
}

// Planar map of the unit square, grid spacing 1/gx × 1/gy.
GridMap Plane(int gx, int gy) {
  return [gx, gy](int I, int J) { return Vec3(double(I) / gx, double(J) / gy, 0.0); };
}

TEST(GlobalSmoothingAnalytic, StraightCurveEqualisesSpacing) {
  // A strip of 8 × 1 quads (no interior nodes): the bottom curve's nodes are bunched towards
  // its start, the top curve's are uniform. The fixed point is uniform spacing on both.
  constexpr int kN = 8, kRefine = 8;
  const int shifts[kN + 1] = {0, -3, -5, -6, -6, -5, -3, -2, 0};
  Model m = BuildModel(kN * kRefine, 1, Plane(kN * kRefine, 1), kN, 1, [&](int i, int j) {
    return std::pair<int, int>{i * kRefine + (j == 0 ? shifts[i] : 0), j};
  });
  ASSERT_FALSE(::testing::Test::HasFailure());
  for (SmoothScheme scheme : {SmoothScheme::kLocal, SmoothScheme::kGlobal}) {
    auto r = SmoothMesh(m.mesh, m.geometry, TightOptions(scheme));
    ASSERT_TRUE(r.ok()) << r.status();
    const double h = 1.0 / kN;
    double worst_before = 0.0, worst = 0.0;
    for (int i = 0; i < kN; ++i) {
      const int32_t a = m.Node(i, 0), b = m.Node(i + 1, 0);
      worst_before = std::max(worst_before, std::abs((m.mesh.xyz[b] - m.mesh.xyz[a]).norm() - h));
      worst = std::max(worst, std::abs((r->mesh.xyz[b] - r->mesh.xyz[a]).norm() - h));
      EXPECT_NEAR(r->mesh.xyz[a].y(), 0.0, 1e-12) << "left the straight curve";
    }
    EXPECT_GT(worst_before, 0.3 * h);
    EXPECT_LT(worst, 0.01 * h) << (scheme == SmoothScheme::kLocal ? "local" : "global");
    EXPECT_EQ(r->stop_reason, "converged");
  }
}

TEST(GlobalSmoothingAnalytic, CircularArcEqualisesArcLengthAndStaysOnTheArc) {
  // Quarter cylinder of radius 1, height 0.5: x = cos φ, y = sin φ, φ = π/2 · I / gx. The
  // bottom curve is the arc, a polyline of 96 segments; 8 mesh segments, bunched.
  constexpr int kN = 8, kRefine = 12, kGx = kN * kRefine;
  constexpr double kHeight = 0.5;
  const GridMap map = [](int I, int J) {
    const double phi = 0.5 * std::numbers::pi * I / kGx;
    return Vec3(std::cos(phi), std::sin(phi), kHeight * J);
  };
  const int shifts[kN + 1] = {0, 4, 7, 8, 8, 7, 5, 3, 0};
  Model m = BuildModel(kGx, 1, map, kN, 1, [&](int i, int j) {
    return std::pair<int, int>{i * kRefine + (j == 0 ? shifts[i] : 0), j};
  });
  ASSERT_FALSE(::testing::Test::HasFailure());
  const double dphi = 0.5 * std::numbers::pi / kN;  // equal arc angle of the result
  // The polyline's chords lie inside the circle by at most the sagitta 1 - cos(δ/2).
  const double sagitta = 1.0 - std::cos(0.25 * std::numbers::pi / kGx);
  for (SmoothScheme scheme : {SmoothScheme::kLocal, SmoothScheme::kGlobal}) {
    auto r = SmoothMesh(m.mesh, m.geometry, TightOptions(scheme));
    ASSERT_TRUE(r.ok()) << r.status();
    double worst_before = 0.0, worst = 0.0;
    auto angle = [](const Vec3& p) { return std::atan2(p.y(), p.x()); };
    for (int i = 0; i < kN; ++i) {
      const int32_t a = m.Node(i, 0), b = m.Node(i + 1, 0);
      worst_before = std::max(
          worst_before, std::abs(angle(m.mesh.xyz[b]) - angle(m.mesh.xyz[a]) - dphi));
      worst = std::max(worst, std::abs(angle(r->mesh.xyz[b]) - angle(r->mesh.xyz[a]) - dphi));
      const Vec3& p = r->mesh.xyz[a];
      EXPECT_NEAR(p.z(), 0.0, 1e-12) << "node " << i << " left the arc's plane";
      const double radius = std::hypot(p.x(), p.y());
      EXPECT_LE(radius, 1.0 + 1e-12) << "node " << i;
      EXPECT_GE(radius, 1.0 - sagitta - 1e-12) << "node " << i << " left the arc";
    }
    EXPECT_GT(worst_before, 0.3 * dphi);
    EXPECT_LT(worst, 0.02 * dphi) << (scheme == SmoothScheme::kLocal ? "local" : "global");
    EXPECT_EQ(r->stop_reason, "converged");
  }
}

// 6 × 6 quads on the unit square, geometry grid 8× finer; interior and curve nodes displaced
// by up to 3 fine steps (< half a mesh cell) in a fixed pseudo-random pattern.
Model PerturbedSquare() {
  constexpr int kN = 6, kRefine = 8, kG = kN * kRefine;
  return BuildModel(kG, kG, Plane(kG, kG), kN, kN, [](int i, int j) {
    const bool on_x = i == 0 || i == kN, on_y = j == 0 || j == kN;
    const int dx = on_x ? 0 : ((i * 7 + j * 3) % 7) - 3;
    const int dy = on_y ? 0 : ((i * 5 + j * 11) % 7) - 3;
    return std::pair<int, int>{i * kRefine + dx, j * kRefine + dy};
  });
}

TEST(GlobalSmoothingAnalytic, PerturbedPlanarPatchReturnsToTheGrid) {
  Model m = PerturbedSquare();
  ASSERT_FALSE(::testing::Test::HasFailure());
  constexpr double h = 1.0 / 6;
  for (SmoothScheme scheme : {SmoothScheme::kLocal, SmoothScheme::kGlobal}) {
    auto r = SmoothMesh(m.mesh, m.geometry, TightOptions(scheme));
    ASSERT_TRUE(r.ok()) << r.status();
    double worst_before = 0.0, worst = 0.0;
    for (int j = 0; j <= 6; ++j) {
      for (int i = 0; i <= 6; ++i) {
        const Vec3 grid(i * h, j * h, 0.0);
        const int32_t v = m.Node(i, j);
        worst_before = std::max(worst_before, (m.mesh.xyz[v] - grid).norm());
        worst = std::max(worst, (r->mesh.xyz[v] - grid).norm());
        EXPECT_NEAR(r->mesh.xyz[v].z(), 0.0, 1e-12);
      }
    }
    EXPECT_GT(worst_before, 0.2 * h);
    EXPECT_LT(worst, 0.01 * h) << (scheme == SmoothScheme::kLocal ? "local" : "global");
    EXPECT_EQ(r->stop_reason, "converged");
    ASSERT_TRUE(r->after.inverted.has_value());
    EXPECT_EQ(*r->after.inverted, 0);
  }
}

TEST(GlobalSmoothingAnalytic, LocalAndGlobalSchemesAgreeOnAPlanarPatch) {
  Model m = PerturbedSquare();
  ASSERT_FALSE(::testing::Test::HasFailure());
  auto local = SmoothMesh(m.mesh, m.geometry, TightOptions(SmoothScheme::kLocal));
  auto global = SmoothMesh(m.mesh, m.geometry, TightOptions(SmoothScheme::kGlobal));
  ASSERT_TRUE(local.ok()) << local.status();
  ASSERT_TRUE(global.ok()) << global.status();
  double worst = 0.0, moved = 0.0;
  for (size_t v = 0; v < m.mesh.xyz.size(); ++v) {
    worst = std::max(worst, (local->mesh.xyz[v] - global->mesh.xyz[v]).norm());
    moved = std::max(moved, (local->mesh.xyz[v] - m.mesh.xyz[v]).norm());
  }
  EXPECT_GT(moved, 0.05);     // both really moved the nodes ...
  EXPECT_LT(worst, 1e-3 / 6);  // ... to the same place (1e-3 of the element size)
}

// A long strip of 16 × 2 quads whose bottom curve and middle row are bunched towards the start:
// the curve's nodes are held back by the middle row each edge stage (block Gauss–Seidel), the
// slow coupled mode that edge_extrapolation accelerates. Both must reach the same fixed point.
// α = 1: with the default capped weights the strip's long bunched edges weigh less and the
// plain iteration converges in 9–15 iterations, too few for a tail to accelerate.
TEST(GlobalSmoothingAnalytic, EdgeExtrapolationKeepsTheFixedPointInFewerIterations) {
  constexpr int kN = 16, kRefine = 8;
  Model m = BuildModel(kN * kRefine, 2, Plane(kN * kRefine, 2), kN, 2, [&](int i, int j) {
    const bool fixed = i == 0 || i == kN || j == 2;
    const int bunch = static_cast<int>(3.0 * std::sin(std::numbers::pi * i / kN) + 0.5);
    const int shift = fixed ? 0 : -bunch * (j == 0 ? 2 : 1);
    return std::pair<int, int>{i * kRefine + shift, j};
  });
  ASSERT_FALSE(::testing::Test::HasFailure());
  for (SmoothScheme scheme : {SmoothScheme::kLocal, SmoothScheme::kGlobal}) {
    SmoothOptions plain = TightOptions(scheme);
    plain.global.iterations = 400;  // the plain iteration's tail is long at 1e-4
    plain.global.edge_extrapolation = 0.0;
    plain.global.edge_weights = EdgeWeights::kUniform;
    SmoothOptions fast = plain;
    fast.global.edge_extrapolation = 4.0;
    auto a = SmoothMesh(m.mesh, m.geometry, plain);
    auto b = SmoothMesh(m.mesh, m.geometry, fast);
    ASSERT_TRUE(a.ok()) << a.status();
    ASSERT_TRUE(b.ok()) << b.status();
    const char* name = scheme == SmoothScheme::kLocal ? "local" : "global";
    EXPECT_EQ(a->stop_reason, "converged") << name;
    EXPECT_EQ(b->stop_reason, "converged") << name;
    double worst = 0.0, moved = 0.0;
    for (size_t v = 0; v < m.mesh.xyz.size(); ++v) {
      worst = std::max(worst, (a->mesh.xyz[v] - b->mesh.xyz[v]).norm());
      moved = std::max(moved, (a->mesh.xyz[v] - m.mesh.xyz[v]).norm());
    }
    EXPECT_GT(moved, 0.5 / kN) << name;  // the nodes really slid ...
    // ... to the same place, up to the plain run's unfinished tail (converged = moves below
    // 1e-4 h per iteration at a contraction near 0.95 leaves ~2e-3 h).
    EXPECT_LT(worst, 5e-3 / kN) << name;
    EXPECT_LT(b->iterations.size(), a->iterations.size()) << name;
    std::printf("[ %s ] iterations plain %zu, extrapolated %zu, largest difference %.3g h\n", name,
                a->iterations.size(), b->iterations.size(), worst * kN);
  }
}

// A vertical ribbon over an L-shaped base polyline with a 60° turn at x = 0 (the corner is a
// node of the curve, not a B-rep vertex): base (-1 + s, 0) for s ≤ 1, then
// (-0.5 t, 0.866 t) for the second leg; height 0.5. Mesh: 4 + 4 segments along the base,
// corner node (4, 0); the nodes of the first leg are bunched so that a free corner node would
// slide.
TEST(GlobalSmoothingAnalytic, ThetaMaxHoldsASharpCorner) {
  constexpr int kLeg = 4, kRefine = 8, kGx = 2 * kLeg * kRefine;
  const Vec3 second(-0.5, std::sqrt(3.0) / 2, 0.0);  // 60° from the first leg's backward dir
  const GridMap map = [&](int I, int J) {
    const double s = double(I) / (kLeg * kRefine);  // 0..2
    const Vec3 base = s <= 1.0 ? Vec3(-1.0 + s, 0.0, 0.0) : Vec3((s - 1.0) * second);
    return Vec3(base + Vec3(0.0, 0.0, 0.5 * J));
  };
  const int shifts[2 * kLeg + 1] = {0, 5, 6, 6, 0, 0, 0, 0, 0};
  Model m = BuildModel(kGx, 1, map, 2 * kLeg, 1, [&](int i, int j) {
    return std::pair<int, int>{i * kRefine + (j == 0 ? shifts[i] : 0), j};
  });
  ASSERT_FALSE(::testing::Test::HasFailure());
  const int32_t corner = m.Node(kLeg, 0);
  ASSERT_NEAR(m.mesh.xyz[corner].norm(), 0.0, 1e-15);
  for (SmoothScheme scheme : {SmoothScheme::kLocal, SmoothScheme::kGlobal}) {
    SmoothOptions options = TightOptions(scheme);
    auto r = SmoothMesh(m.mesh, m.geometry, options);
    ASSERT_TRUE(r.ok()) << r.status();
    EXPECT_EQ(r->mesh.xyz[corner], m.mesh.xyz[corner]) << "the 60° corner node moved";
    double moved = 0.0;  // the bunched nodes of the first leg did move
    for (int i = 1; i < kLeg; ++i) {
      moved = std::max(moved, (r->mesh.xyz[m.Node(i, 0)] - m.mesh.xyz[m.Node(i, 0)]).norm());
    }
    EXPECT_GT(moved, 0.05);
    // Control: with θ_max below the turn's 60° the corner node is free and moves (only
    // slightly, 7e-6–1e-4 depending on the scheme and edge_extrapolation: sliding off the fold
    // bends the two quads across it, which the distortion floor soon refuses), whereas the rule
    // above keeps it bit-identical.
    options.global.theta_max_deg = 50.0;
    auto free = SmoothMesh(m.mesh, m.geometry, options);
    ASSERT_TRUE(free.ok()) << free.status();
    EXPECT_GT((free->mesh.xyz[corner] - m.mesh.xyz[corner]).norm(), 1e-6)
        << "corner node not released by theta_max = 50°";
  }
}

// The convergence test measures a curve node's move against its spacing along the curve (the
// mean of its two chain edges), not against the mean of all its element edges: on a strip of
// 8 × 1 quads four times as tall as wide the two differ by a factor 2.
TEST(GlobalSmoothingAnalytic, CurveMovesAreMeasuredAgainstTheCurveSpacing) {
  constexpr int kN = 8, kRefine = 8;
  const GridMap tall = [](int I, int J) { return Vec3(double(I) / kRefine, 4.0 * J, 0.0); };
  const int shifts[kN + 1] = {0, 3, 5, 2, 0, -2, -4, -1, 0};
  Model m = BuildModel(kN * kRefine, 1, tall, kN, 1, [&](int i, int j) {
    return std::pair<int, int>{i * kRefine + (j == 0 ? shifts[i] : 0), j};
  });
  ASSERT_FALSE(::testing::Test::HasFailure());
  for (SmoothScheme scheme : {SmoothScheme::kLocal, SmoothScheme::kGlobal}) {
    SCOPED_TRACE(scheme == SmoothScheme::kLocal ? "local" : "global");
    SmoothOptions options = TightOptions(scheme);
    options.global.iterations = 1;  // one edge stage; the strip has no face nodes
    std::vector<ProgressEvent> events;
    auto r = SmoothMesh(m.mesh, m.geometry, options,
                        [&](const ProgressEvent& e) { events.push_back(e); });
    ASSERT_TRUE(r.ok()) << r.status();
    double by_spacing = 0.0, by_element_edges = 0.0;
    for (int j : {0, 1}) {
      for (int i = 1; i < kN; ++i) {
        const Vec3& prev = m.mesh.xyz[m.Node(i - 1, j)];
        const Vec3& at = m.mesh.xyz[m.Node(i, j)];
        const Vec3& next = m.mesh.xyz[m.Node(i + 1, j)];
        const double spacing = 0.5 * ((at - prev).norm() + (next - at).norm());
        const double move = (r->mesh.xyz[m.Node(i, j)] - at).norm();
        by_spacing = std::max(by_spacing, move / spacing);
        const double rung = (m.mesh.xyz[m.Node(i, 1 - j)] - at).norm();
        by_element_edges = std::max(by_element_edges, move / ((2 * spacing + rung) / 3.0));
      }
    }
    const auto it = std::find_if(events.begin(), events.end(),
                                 [](const ProgressEvent& e) { return e.stage == "global"; });
    ASSERT_NE(it, events.end());
    EXPECT_GT(by_spacing, 0.1);
    EXPECT_NEAR(it->max_move_rel, by_spacing, 1e-9 * by_spacing);
    EXPECT_GT(by_spacing, 1.5 * by_element_edges);
  }
}

// A fan apex (GlobalSmoothOptions::max_face_node_valence): the face of the rectangle
// [0, n] × [0, 1] is meshed as one fan of 2n + 2 triangles from a single face node near its left
// end to n + 1 nodes on the bottom and on the top curve. Knupp's functional pulls that node to
// the centroid of its fan (x = n / 2); above the valence limit the face stage holds it.
MshDocument FanDocument(int n, const Vec3& apex) {
  DocBuilder b;
  b.Point(1, Vec3(0, 0, 0));
  b.Point(2, Vec3(n, 0, 0));
  b.Point(3, Vec3(n, 1, 0));
  b.Point(4, Vec3(0, 1, 0));
  b.Curve(1, {1, -2});
  b.Curve(2, {2, -3});
  b.Curve(3, {3, -4});
  b.Curve(4, {4, -1});
  b.Surface(1, {1, 2, 3, 4});
  auto bottom = [](int i) { return int64_t{1} + i; };
  auto top = [](int i) { return int64_t{100} + i; };
  for (int i = 0; i <= n; ++i) {
    const bool end = i == 0 || i == n;
    b.Node(end ? 0 : 1, end ? (i == 0 ? 1 : 2) : 1, bottom(i), Vec3(i, 0, 0));
    b.Node(end ? 0 : 1, end ? (i == 0 ? 4 : 3) : 3, top(i), Vec3(i, 1, 0));
  }
  constexpr int64_t kApex = 1000;
  b.Node(2, 1, kApex, apex);
  std::vector<int64_t> loop;  // counter-clockwise boundary
  for (int i = 0; i <= n; ++i) loop.push_back(bottom(i));
  for (int i = n; i >= 0; --i) loop.push_back(top(i));
  for (size_t k = 0; k < loop.size(); ++k) {
    b.Element(2, 1, testing::kTri, {kApex, loop[k], loop[(k + 1) % loop.size()]});
  }
  for (const auto& [vertex, node] :
       {std::pair{1, bottom(0)}, {2, bottom(n)}, {3, top(n)}, {4, top(0)}}) {
    b.Element(0, vertex, kPoint, {node});
  }
  std::vector<int64_t> bottom_line, top_line;
  for (int i = 0; i <= n; ++i) bottom_line.push_back(bottom(i));
  for (int i = n; i >= 0; --i) top_line.push_back(top(i));
  b.Lines(1, bottom_line);
  b.Lines(2, {bottom(n), top(n)});
  b.Lines(3, top_line);
  b.Lines(4, {top(0), bottom(0)});
  return b.Build();
}

TEST(GlobalSmoothingAnalytic, FanApexAboveTheValenceLimitStaysPut) {
  constexpr int kN = 8;
  const GridMap half_steps = [](int I, int J) { return Vec3(0.5 * I, 0.5 * J, 0.0); };
  auto brep = BuildBrep(FourSidedDocument(FourSidedGrid(2 * kN, 2, half_steps), /*quads=*/false),
                        "geometry");
  ASSERT_TRUE(brep.ok()) << brep.status();
  auto geometry = PrepareGeometry(std::move(*brep));
  ASSERT_TRUE(geometry.ok()) << geometry.status();
  const Vec3 apex(1.0, 0.5, 0.0);
  auto mesh = BuildShellMesh(FanDocument(kN, apex), "mesh");
  ASSERT_TRUE(mesh.ok()) << mesh.status();
  const int32_t a = mesh->node_index.at(1000);
  ASSERT_EQ(2 * kN + 2, 18);  // the apex's elements, above the default limit of 12
  for (SmoothScheme scheme : {SmoothScheme::kLocal, SmoothScheme::kGlobal}) {
    SCOPED_TRACE(scheme == SmoothScheme::kLocal ? "local" : "global");
    SmoothOptions options = TightOptions(scheme);
    auto held = SmoothMesh(*mesh, *geometry, options);
    ASSERT_TRUE(held.ok()) << held.status();
    EXPECT_EQ(held->mesh.xyz[a], apex);
    EXPECT_EQ(held->global.held_face_nodes, 1);
    ASSERT_TRUE(held->after.inverted.has_value());
    EXPECT_EQ(*held->after.inverted, 0);
    // Control: without the limit the apex walks towards its fan's centroid at x = 4.
    options.global.max_face_node_valence = 0;
    auto free = SmoothMesh(*mesh, *geometry, options);
    ASSERT_TRUE(free.ok()) << free.status();
    EXPECT_GT(free->mesh.xyz[a].x(), apex.x() + 1.0) << free->mesh.xyz[a].transpose();
    EXPECT_EQ(free->global.held_face_nodes, 0);
    EXPECT_NEAR(free->mesh.xyz[a].z(), 0.0, 1e-12);
    options.global.max_face_node_valence = -1;
    EXPECT_EQ(SmoothMesh(*mesh, *geometry, options).status().code(),
              absl::StatusCode::kInvalidArgument);
  }
}

}  // namespace
}  // namespace shellsmooth
