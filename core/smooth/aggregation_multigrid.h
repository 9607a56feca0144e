// Smoothed-aggregation algebraic multigrid (AMG) V-cycle, used as the preconditioner of the face
// stage's BiCGSTAB solves (docs/algorithms.md §2.5; measurements in docs/benchmarks.md "Scale").
//
// Contract:
// - Input: a square sparse matrix A of dimension n = block_size × #nodes whose unknowns are
//   ordered node by node (block_size = 2 for the coupled u/v Knupp system, 1 for the scalar one),
//   with non-singular block_size × block_size diagonal blocks. A may be nonsymmetric.
// - Compute(A) builds the hierarchy: nodes grouped into aggregates of strongly connected
//   neighbours (Vaněk's three passes on the node graph), tentative prolongator = one constant per
//   aggregate and unknown component, smoothed once by damped Jacobi, coarse operators
//   Pᵀ A P (Galerkin), down to at most `coarsest_unknowns`, solved by dense LU there.
//   A later Compute with the same sparsity pattern (the next Picard iteration: the stencils do
//   not change, only the frozen T matrices) refreshes the finest level only — its matrix and
//   the smoother's diagonal blocks — and keeps the coarse levels built from the first matrix:
//   BiCGSTAB still solves the new system to its tolerance (the V-cycle only has to approximate
//   A⁻¹), and the setup, about five solves' worth, is paid once per pattern. A new pattern
//   rebuilds everything.
// - Apply(b, x) is one V-cycle from x = 0: one forward block Gauss–Seidel sweep before the coarse
//   correction and one backward sweep after it (a fixed linear operator, as BiCGSTAB needs).
//   Applying it costs O(nnz(A)) and, for the 2D mesh Laplacian-like systems of the face stage,
//   BiCGSTAB needs a number of iterations nearly independent of n.
// - Not thread-safe: Apply uses per-level scratch vectors. One instance per solve.
#pragma once

#include <Eigen/Core>
#include <Eigen/Dense>
#include <Eigen/Sparse>
#include <cstdint>
#include <vector>

#include "absl/status/status.h"

namespace shellsmooth {

struct AggregationMultigridOptions {
  int block_size = 1;             // unknowns per node, >= 1; A's dimension is a multiple of it
  double strength = 0.08;         // node j strongly connected to i if ‖A_ij‖ > strength·√(‖A_ii‖‖A_jj‖)
  int coarsest_unknowns = 400;    // stop coarsening at or below this many unknowns, >= 1
  int max_levels = 25;            // hierarchy depth cap, >= 1
  double jacobi_damping = 4.0 / 3.0;  // prolongator smoothing ω = damping / ρ(D⁻¹A)
};

class AggregationMultigrid {
 public:
  using Csr = Eigen::SparseMatrix<double, Eigen::RowMajor, int>;

  explicit AggregationMultigrid(AggregationMultigridOptions options = {}) : o_(options) {}

  // Builds (or, same pattern as the previous call, refreshes the finest level of) the hierarchy
  // for `a`.
  // InvalidArgument: bad options, non-square `a`, dimension not a multiple of block_size, or a
  // non-finite entry; FailedPrecondition: a singular diagonal block or coarsest matrix, or
  // coarsening that stalls above the dense limit (3000 unknowns). After an error the instance
  // holds no hierarchy (Apply is the identity) and the next Compute rebuilds.
  absl::Status Compute(const Eigen::SparseMatrix<double>& a);

  // x = one V-cycle applied to b. Without a successful Compute, or for b.size() != n: x = b.
  void Apply(Eigen::Ref<const Eigen::VectorXd> b, Eigen::VectorXd& x) const;

  int levels() const { return static_cast<int>(levels_.size()); }
  // Unknowns on level l (0 = the finest).
  int64_t unknowns(int l) const { return levels_[l].a.rows(); }
  // Σ nnz over levels / nnz of the finest level.
  double operator_complexity() const;
  bool pattern_reused() const { return reused_; }  // the last Compute kept the coarse levels

 private:
  struct Level {
    Csr a;                            // operator of this level
    std::vector<double> diag_inv;     // per node: inverse of the diagonal block, row major
    std::vector<int32_t> aggregate;   // per node: its aggregate (= coarse node), if not coarsest
    Csr p;                            // prolongator to this level from the next coarser one
    Csr r;                            // restriction = pᵀ
    mutable Eigen::VectorXd x, b, res;  // scratch of Apply
  };

  absl::Status Build(const Eigen::SparseMatrix<double>& a);
  absl::Status InvertDiagonal(Level& level, size_t l) const;
  void Aggregate(Level& level) const;
  // One block Gauss–Seidel update of block row i of level.x (level.b the right-hand side).
  void RelaxBlock(const Level& level, int32_t i) const;
  // Block Gauss–Seidel sweeps over the level's block rows, ascending / descending.
  void SmoothForward(const Level& level) const;
  void SmoothBackward(const Level& level) const;
  void Cycle(size_t l) const;

  AggregationMultigridOptions o_;
  std::vector<Level> levels_;
  Eigen::PartialPivLU<Eigen::MatrixXd> coarsest_lu_;
  bool reused_ = false;
  bool ready_ = false;
};

// Eigen preconditioner adaptor (the interface of Eigen::DiagonalPreconditioner) applying a
// hierarchy that the caller built with AggregationMultigrid::Compute for the same matrix:
// compute / analyzePattern / factorize do nothing, so the hierarchy is shared by every column
// and kept over Picard iterations. set(nullptr) or no set: the identity.
class MultigridPreconditioner {
 public:
  MultigridPreconditioner() = default;
  template <typename MatType>
  explicit MultigridPreconditioner(const MatType&) {}

  void set(const AggregationMultigrid* mg) { mg_ = mg; }

  template <typename MatType>
  MultigridPreconditioner& analyzePattern(const MatType&) { return *this; }
  template <typename MatType>
  MultigridPreconditioner& factorize(const MatType&) { return *this; }
  template <typename MatType>
  MultigridPreconditioner& compute(const MatType&) { return *this; }

  template <typename Rhs>
  Eigen::VectorXd solve(const Eigen::MatrixBase<Rhs>& b) const {
    if (mg_ == nullptr) return b;
    Eigen::VectorXd out;
    mg_->Apply(b, out);
    return out;
  }
  Eigen::ComputationInfo info() const { return Eigen::Success; }

 private:
  const AggregationMultigrid* mg_ = nullptr;
};

}  // namespace shellsmooth
