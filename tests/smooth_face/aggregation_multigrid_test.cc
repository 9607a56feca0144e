#include "core/smooth/aggregation_multigrid.h"

#include <Eigen/IterativeLinearSolvers>
#include <Eigen/Sparse>
#include <algorithm>
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "core/smooth/face_prepared.h"
#include "core/smooth/face_smoother.h"
#include "core/smooth/knupp_principles.h"
#include "tests/smooth_face/face_patches.h"

namespace shellsmooth {
namespace {

using SpMat = Eigen::SparseMatrix<double>;

// 5-point Poisson matrix on an n × n interior grid, with a mildly anisotropic, varying coefficient
// and a convection term (nonsymmetric), Dirichlet boundary.
SpMat Poisson(int n) {
  std::vector<Eigen::Triplet<double>> t;
  auto id = [n](int i, int j) { return j * n + i; };
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) {
      const double kx = 1.0 + 0.5 * std::sin(0.1 * i), ky = 1.0, c = 0.2;
      t.emplace_back(id(i, j), id(i, j), 2.0 * kx + 2.0 * ky);
      if (i > 0) t.emplace_back(id(i, j), id(i - 1, j), -kx - c);
      if (i + 1 < n) t.emplace_back(id(i, j), id(i + 1, j), -kx + c);
      if (j > 0) t.emplace_back(id(i, j), id(i, j - 1), -ky);
      if (j + 1 < n) t.emplace_back(id(i, j), id(i, j + 1), -ky);
    }
  }
  SpMat a(n * n, n * n);
  a.setFromTriplets(t.begin(), t.end());
  a.makeCompressed();
  return a;
}

// The coupled (2 unknowns per free node) frozen-T Knupp system of the default principle at the
// patch's current positions, assembled as SmoothFace's global scheme does; rhs from the fixed
// nodes.
struct KnuppSystem {
  SpMat a;
  Eigen::VectorXd rhs;
};

KnuppSystem AssembleKnupp(const FacePatch& patch) {
  FaceSmoothOptions o;
  o.scheme = FaceSmoothScheme::kGlobalSystem;
  absl::StatusOr<face_smoothing::Prepared> prep = face_smoothing::Prepare(patch, o);
  EXPECT_TRUE(prep.ok()) << prep.status();
  const face_smoothing::Prepared& p = *prep;
  const int32_t n = static_cast<int32_t>(p.free.size());
  auto x = [&](int32_t i) { return Vec2((patch.uv[i] - p.origin) / p.reference_length); };
  std::vector<Eigen::Triplet<double>> t;
  KnuppSystem s;
  s.rhs = Eigen::VectorXd::Zero(2 * n);
  for (int32_t k = 0; k < n; ++k) {
    const DerivativeWeights& c = p.st_center[k];
    Vec2 xa = c[kDXi] * x(p.free[k]), xb = c[kDEta] * x(p.free[k]);
    for (int32_t j = p.st_offset[k]; j < p.st_offset[k + 1]; ++j) {
      xa += p.st_weights[j][kDXi] * x(p.st_nodes[j]);
      xb += p.st_weights[j][kDEta] * x(p.st_nodes[j]);
    }
    const KnuppTMatrices tm = ComputeKnuppTMatrices(xa, xb, o.weights);
    auto block = [&](const DerivativeWeights& w) -> Eigen::Matrix2d {
      return tm.t11 * w[kDXiXi] + tm.t12 * w[kDXiEta] + tm.t22 * w[kDEtaEta];
    };
    auto add = [&](int32_t col, const Eigen::Matrix2d& b) {
      for (int r = 0; r < 2; ++r) {
        for (int cc = 0; cc < 2; ++cc) t.emplace_back(2 * k + r, 2 * col + cc, b(r, cc));
      }
    };
    add(k, block(c));
    for (int32_t j = p.st_offset[k]; j < p.st_offset[k + 1]; ++j) {
      const int32_t m = p.st_nodes[j];
      if (p.slot[m] >= 0) {
        add(p.slot[m], block(p.st_weights[j]));
      } else {
        s.rhs.segment<2>(2 * k) -= block(p.st_weights[j]) * x(m);
      }
    }
  }
  s.a.resize(2 * n, 2 * n);
  s.a.setFromTriplets(t.begin(), t.end());
  s.a.makeCompressed();
  return s;
}

FacePatch PerturbedMixedGrid(int cells) {
  FacePatch p = testing::MakeGrid(testing::Uniform(cells, 1.0), testing::Uniform(cells, 1.0),
                                  [](int i, int j) { return (i + 3 * j) % 5 == 0; });
  testing::Perturb(p, 0.25);
  return p;
}

constexpr double kTolerance = 1e-10;

// BiCGSTAB iterations to kTolerance from x = 0; fails the test if it does not converge.
int MultigridIterations(const SpMat& a, const Eigen::VectorXd& b, int block_size) {
  AggregationMultigrid mg(AggregationMultigridOptions{.block_size = block_size});
  const absl::Status st = mg.Compute(a);
  EXPECT_TRUE(st.ok()) << st;
  EXPECT_GE(mg.levels(), 2);
  Eigen::BiCGSTAB<SpMat, MultigridPreconditioner> it;
  it.preconditioner().set(&mg);
  it.setTolerance(kTolerance);
  it.setMaxIterations(500);
  it.compute(a);
  const Eigen::VectorXd x = it.solve(b);
  EXPECT_EQ(it.info(), Eigen::Success);
  EXPECT_LE((a * x - b).norm(), 1.01 * kTolerance * b.norm());
  return static_cast<int>(it.iterations());
}

int JacobiIterations(const SpMat& a, const Eigen::VectorXd& b) {
  Eigen::BiCGSTAB<SpMat, Eigen::DiagonalPreconditioner<double>> it;
  it.setTolerance(kTolerance);
  it.setMaxIterations(5000);
  it.compute(a);
  const Eigen::VectorXd x = it.solve(b);
  EXPECT_EQ(it.info(), Eigen::Success);
  return static_cast<int>(it.iterations());
}

// Iterations bound that multigrid meets on all three sizes; Jacobi needs more than three times
// it on the largest (its count grows as √n).
constexpr int kMaxMultigridIterations = 15;

TEST(FaceMultigrid, PoissonIterationsBoundedIndependentOfSize) {
  std::vector<int> mg_its;
  for (int n : {32, 64, 128}) {
    const SpMat a = Poisson(n);
    Eigen::VectorXd b(a.rows());
    for (int k = 0; k < b.size(); ++k) b[k] = std::cos(0.37 * k) + 0.5;
    mg_its.push_back(MultigridIterations(a, b, 1));
    const int jacobi = JacobiIterations(a, b);
    SCOPED_TRACE(n);
    EXPECT_LE(mg_its.back(), kMaxMultigridIterations);
    if (n == 128) {
      EXPECT_GT(jacobi, 3 * kMaxMultigridIterations);
    }
  }
  EXPECT_LE(mg_its[2], mg_its[0] + 6) << "iterations grow with the size";
}

TEST(FaceMultigrid, KnuppSystemIterationsBoundedIndependentOfSize) {
  std::vector<int> mg_its;
  for (int cells : {30, 60, 120}) {
    const KnuppSystem s = AssembleKnupp(PerturbedMixedGrid(cells));
    mg_its.push_back(MultigridIterations(s.a, s.rhs, 2));
    const int jacobi = JacobiIterations(s.a, s.rhs);
    SCOPED_TRACE(cells);
    EXPECT_LE(mg_its.back(), kMaxMultigridIterations);
    if (cells == 120) {
      EXPECT_GT(jacobi, 3 * kMaxMultigridIterations);
    }
  }
  EXPECT_LE(mg_its[2], mg_its[0] + 6) << "iterations grow with the size";
}

TEST(FaceMultigrid, ReusesAggregatesForTheSamePattern) {
  KnuppSystem s = AssembleKnupp(PerturbedMixedGrid(40));
  AggregationMultigrid mg(AggregationMultigridOptions{.block_size = 2});
  ASSERT_TRUE(mg.Compute(s.a).ok());
  EXPECT_FALSE(mg.pattern_reused());
  const int levels = mg.levels();
  EXPECT_GE(levels, 3);
  EXPECT_LT(mg.operator_complexity(), 2.5);
  for (int l = 1; l < levels; ++l) EXPECT_LT(mg.unknowns(l), mg.unknowns(l - 1) / 3);
  // New values, same pattern: the hierarchy is refreshed, not rebuilt, and still converges.
  for (int k = 0; k < s.a.nonZeros(); ++k) s.a.valuePtr()[k] *= 1.0 + 0.01 * std::sin(k);
  ASSERT_TRUE(mg.Compute(s.a).ok());
  EXPECT_TRUE(mg.pattern_reused());
  EXPECT_EQ(mg.levels(), levels);
  Eigen::BiCGSTAB<SpMat, MultigridPreconditioner> it;
  it.preconditioner().set(&mg);
  it.setTolerance(kTolerance);
  it.compute(s.a);
  const Eigen::VectorXd x = it.solve(s.rhs);
  EXPECT_EQ(it.info(), Eigen::Success);
  EXPECT_LE(it.iterations(), kMaxMultigridIterations);
  // A different pattern: rebuilt.
  const KnuppSystem other = AssembleKnupp(PerturbedMixedGrid(41));
  ASSERT_TRUE(mg.Compute(other.a).ok());
  EXPECT_FALSE(mg.pattern_reused());
}

TEST(FaceMultigrid, SmallSystemIsSolvedExactlyOnOneLevel) {
  const SpMat a = Poisson(10);
  AggregationMultigrid mg;
  ASSERT_TRUE(mg.Compute(a).ok());
  EXPECT_EQ(mg.levels(), 1);
  const Eigen::VectorXd b = Eigen::VectorXd::LinSpaced(a.rows(), -1.0, 2.0);
  Eigen::VectorXd x;
  mg.Apply(b, x);
  EXPECT_LE((a * x - b).norm(), 1e-12 * b.norm());
}

TEST(FaceMultigrid, RejectsBadInput) {
  AggregationMultigrid mg(AggregationMultigridOptions{.block_size = 2});
  SpMat odd = Poisson(5);  // 25 unknowns: not a multiple of 2
  absl::Status st = mg.Compute(odd);
  EXPECT_EQ(st.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(st.message().find("block"), std::string::npos) << st;
  SpMat rect(4, 6);
  EXPECT_EQ(mg.Compute(rect).code(), absl::StatusCode::kInvalidArgument);
  SpMat nan = Poisson(4);
  nan.valuePtr()[3] = std::nan("");
  EXPECT_EQ(mg.Compute(nan).code(), absl::StatusCode::kInvalidArgument);
  AggregationMultigrid multilevel(
      AggregationMultigridOptions{.block_size = 2, .coarsest_unknowns = 2});
  SpMat singular = Poisson(4);
  singular.coeffRef(0, 0) = 0.0;  // zero diagonal block (block_size 2: rows 0 and 1)
  singular.coeffRef(0, 1) = 0.0;
  singular.coeffRef(1, 0) = 0.0;
  st = multilevel.Compute(singular);
  EXPECT_EQ(st.code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_NE(st.message().find("node 0"), std::string::npos) << st;
  // Without a successful Compute, Apply is the identity.
  const Eigen::VectorXd b = Eigen::VectorXd::Ones(16);
  Eigen::VectorXd x;
  multilevel.Apply(b, x);
  EXPECT_EQ(x, b);
  AggregationMultigrid bad(AggregationMultigridOptions{.block_size = 0});
  EXPECT_EQ(bad.Compute(Poisson(4)).code(), absl::StatusCode::kInvalidArgument);
}

// SmoothFace's global scheme gives the same positions with the multigrid preconditioner as with
// Jacobi (both solve each Picard system to 1e-11).
TEST(FaceMultigrid, SmoothFaceSameResultAsJacobi) {
  const FacePatch input = PerturbedMixedGrid(50);
  FaceSmoothOptions o;
  o.scheme = FaceSmoothScheme::kGlobalSystem;
  o.picard_iterations = 4;
  o.tolerance = 0.0;
  FacePatch with_mg = input, with_jacobi = input;
  o.multigrid_min_unknowns = 0;
  ASSERT_TRUE(SmoothFace(with_mg, o).ok());
  o.multigrid_min_unknowns = -1;
  ASSERT_TRUE(SmoothFace(with_jacobi, o).ok());
  double max_diff = 0.0, max_move = 0.0;
  for (size_t i = 0; i < input.uv.size(); ++i) {
    max_diff = std::max(max_diff, (with_mg.uv[i] - with_jacobi.uv[i]).norm());
    max_move = std::max(max_move, (with_mg.uv[i] - input.uv[i]).norm());
  }
  EXPECT_GT(max_move, 0.05);
  EXPECT_LT(max_diff, 1e-7);
  EXPECT_TRUE(testing::AllValid(with_mg));
}

}  // namespace
}  // namespace shellsmooth
