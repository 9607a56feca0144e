// The edge stage's global scheme (core/smooth/edge_smoother.h): the null-space system over all
// free chain nodes (docs/algorithms.md §3.3), its sparsity pattern and value-slot map kept
// between calls while the free set is unchanged, and its direct or iterative solve.
#include "core/smooth/edge_smoother_pass.h"

// GCC 12 reports a false -Wnull-dereference inside Eigen's sparse Ref (reached from the
// iterative solvers' compute()); the diagnostic location is in these headers.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wnull-dereference"
#include <Eigen/IterativeLinearSolvers>
#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>
#include <Eigen/SuperLUSupport>
#pragma GCC diagnostic pop
#include <algorithm>
#include <chrono>
#include <vector>

#include "absl/status/status.h"

namespace shellsmooth {
namespace {

using SpMat = Eigen::SparseMatrix<double>;  // column major, int indices

// Eigen's SuperLU wrapper re-runs the whole factorisation in factorize() (its analyzePattern()
// is empty and factorize() resets the SuperLU options to DOFACT with COLAMD). Factorize() below
// is Eigen's factorize() with two changes:
//  * options for a symmetric positive definite matrix with symmetric pattern (SuperLU user
//    guide §2.5 "symmetric mode"): ordering on the pattern of AᵀA + … → MMD on A + Aᵀ, and a
//    small diagonal pivot threshold so the diagonal is preferred as pivot;
//  * reuse_ordering = true sets Fact = SamePattern: SuperLU keeps the column permutation (in
//    m_q) and the column elimination tree (m_sluEtree) of the previous factorisation and only
//    redoes the numeric LU. Precondition: the previous factorisation on this object was of a
//    matrix of the same size and sparsity pattern.
class ReusableSuperLu : public Eigen::SuperLU<SpMat> {
 public:
  void Factorize(const SpMat& a, bool reuse_ordering, bool symmetric) {
    if (!reuse_ordering) analyzePattern(a);
    initFactorization(a);  // default options; keeps m_q / m_sluEtree when the size is unchanged
    m_sluOptions.Fact = reuse_ordering ? SamePattern : DOFACT;
    if (symmetric) {
      m_sluOptions.ColPerm = MMD_AT_PLUS_A;
      m_sluOptions.SymmetricMode = YES;
      m_sluOptions.DiagPivotThresh = 0.001;
    } else {
      m_sluOptions.ColPerm = COLAMD;
    }
    int info = 0;
    double recip_pivot_growth = 0.0;
    double rcond = 0.0;
    double ferr = 0.0;
    double berr = 0.0;
    StatInit(&m_sluStat);
    Eigen::SuperLU_gssvx(&m_sluOptions, &m_sluA, m_q.data(), m_p.data(), m_sluEtree.data(),
                         &m_sluEqued, m_sluRscale.data(), m_sluCscale.data(), &m_sluL, &m_sluU,
                         nullptr, 0, &m_sluB, &m_sluX, &recip_pivot_growth, &rcond, &ferr, &berr,
                         &m_sluStat, &info, 0.0);
    StatFree(&m_sluStat);
    m_extractedDataAreDirty = true;
    m_info = info == 0 ? Eigen::Success : Eigen::NumericalIssue;
    m_factorizationIsOk = true;
  }
};

}  // namespace

struct EdgeSmoother::SolverCache {
  std::vector<int32_t> free_slots;  // pattern key: the free slots of the previous global solve
  SpMat matrix;
  std::vector<int32_t> diag_entry;     // per row: index into matrix.valuePtr()
  std::vector<int32_t> nbr_entry;      // per (row, neighbour) in nbr order: index or -1 (fixed)
  std::vector<int32_t> row_nbr_begin;  // per row: start in nbr_entry
  ReusableSuperLu superlu;
  bool superlu_factored = false;
  Eigen::SimplicialLDLT<SpMat> ldlt;
  bool ldlt_analysed = false;
};

EdgeSmoother::EdgeSmoother() : cache_(std::make_unique<SolverCache>()) {}
EdgeSmoother::EdgeSmoother(EdgeSmoother&&) noexcept = default;
EdgeSmoother& EdgeSmoother::operator=(EdgeSmoother&&) noexcept = default;
EdgeSmoother::~EdgeSmoother() = default;

absl::Status EdgeSmoother::SolveGlobal(Pass& pass) {
  EdgeSmoothStats& stats = *pass.stats;
  const std::vector<int32_t>& free_slots = pass.free_slots;
  const int32_t rows = static_cast<int32_t>(free_slots.size());
  pass.unknown_of_node.assign(static_cast<size_t>(num_nodes_), -1);
  for (int32_t r = 0; r < rows; ++r) {
    pass.unknown_of_node[static_cast<size_t>(
        slot_node_[static_cast<size_t>(free_slots[static_cast<size_t>(r)])])] = r;
  }
  SolverCache& cache = *cache_;
  stats.pattern_reused = cache.free_slots == free_slots && cache.matrix.rows() == rows;
  if (!stats.pattern_reused) AssemblePattern(pass);
  FillValues(pass);
  stats.nonzeros = cache.matrix.nonZeros();
  stats.t_setup_s = SecondsSince(pass.phase_start);
  pass.phase_start = std::chrono::steady_clock::now();
  if (absl::Status solved = SolveSystem(pass); !solved.ok()) return solved;
  if (!pass.sol.allFinite()) {
    return absl::InternalError("edge smoothing: the global edge system gave non-finite moves");
  }
  stats.t_solve_s = SecondsSince(pass.phase_start);
  pass.phase_start = std::chrono::steady_clock::now();
  const double rhs_norm = pass.rhs.norm();
  stats.solver_residual =
      rhs_norm > 0.0 ? (pass.rhs - cache.matrix * pass.sol).norm() / rhs_norm : 0.0;
  Backtrack(pass);
  stats.t_checks_s = SecondsSince(pass.phase_start);
  return absl::OkStatus();
}

// The sparsity pattern of the free set (diagonal + free neighbours) and, per row, the value
// slot of the diagonal and of every neighbour (-1 for a fixed one); the factorisations restart.
void EdgeSmoother::AssemblePattern(const Pass& pass) {
  const std::vector<int32_t>& free_slots = pass.free_slots;
  const std::vector<int32_t>& unknown_of_node = pass.unknown_of_node;
  const int32_t rows = static_cast<int32_t>(free_slots.size());
  SolverCache& cache = *cache_;
  std::vector<Eigen::Triplet<double>> triplets;
  for (int32_t r = 0; r < rows; ++r) {
    const size_t si = static_cast<size_t>(free_slots[static_cast<size_t>(r)]);
    triplets.emplace_back(r, r, 1.0);
    for (int32_t k = nbr_offset_[si]; k < nbr_offset_[si + 1]; ++k) {
      const int32_t u = unknown_of_node[static_cast<size_t>(nbr_node_[static_cast<size_t>(k)])];
      if (u >= 0) triplets.emplace_back(r, u, 1.0);
    }
  }
  cache.matrix = SpMat(rows, rows);
  cache.matrix.setFromTriplets(triplets.begin(), triplets.end());
  cache.matrix.makeCompressed();
  auto entry = [&cache](int32_t row, int32_t col) {
    const int* inner = cache.matrix.innerIndexPtr();
    const int* begin = inner + cache.matrix.outerIndexPtr()[col];
    const int* end = inner + cache.matrix.outerIndexPtr()[col + 1];
    return static_cast<int32_t>(std::lower_bound(begin, end, row) - inner);
  };
  cache.diag_entry.assign(static_cast<size_t>(rows), -1);
  cache.row_nbr_begin.assign(static_cast<size_t>(rows) + 1, 0);
  cache.nbr_entry.clear();
  for (int32_t r = 0; r < rows; ++r) {
    const size_t si = static_cast<size_t>(free_slots[static_cast<size_t>(r)]);
    cache.diag_entry[static_cast<size_t>(r)] = entry(r, r);
    cache.row_nbr_begin[static_cast<size_t>(r)] = static_cast<int32_t>(cache.nbr_entry.size());
    for (int32_t k = nbr_offset_[si]; k < nbr_offset_[si + 1]; ++k) {
      const int32_t u = unknown_of_node[static_cast<size_t>(nbr_node_[static_cast<size_t>(k)])];
      cache.nbr_entry.push_back(u >= 0 ? entry(r, u) : -1);
    }
  }
  cache.row_nbr_begin[static_cast<size_t>(rows)] = static_cast<int32_t>(cache.nbr_entry.size());
  cache.free_slots = free_slots;
  cache.superlu_factored = false;
  cache.ldlt_analysed = false;
}

// Values and right-hand side. Off-diagonal slots are accumulated (+=) so a value is right even
// if two neighbour entries were to share one slot.
void EdgeSmoother::FillValues(Pass& pass) {
  const EdgeSmoothOptions& opt = options_;
  const std::vector<int32_t>& free_slots = pass.free_slots;
  const std::vector<int32_t>& unknown_of_node = pass.unknown_of_node;
  const std::span<const Vec3> xyz = pass.xyz;
  const std::vector<Vec3>& tangent = pass.tangent;
  const int32_t rows = static_cast<int32_t>(free_slots.size());
  SolverCache& cache = *cache_;
  SpMat& matrix = cache.matrix;
  double* values = matrix.valuePtr();
  std::fill(values, values + matrix.nonZeros(), 0.0);
  pass.rhs.resize(rows);
  Eigen::VectorXd& rhs = pass.rhs;
  for (int32_t r = 0; r < rows; ++r) {
    const size_t si = static_cast<size_t>(free_slots[static_cast<size_t>(r)]);
    const Vec3& x0 = xyz[static_cast<size_t>(slot_node_[si])];
    const Vec3& t = tangent[si];
    double sum_alpha = 0.0;
    double sum_diag = 0.0;
    double b = 0.0;
    int32_t e = cache.row_nbr_begin[static_cast<size_t>(r)];
    for (int32_t k = nbr_offset_[si]; k < nbr_offset_[si + 1]; ++k, ++e) {
      const size_t j = static_cast<size_t>(nbr_node_[static_cast<size_t>(k)]);
      const double alpha = nbr_alpha_[static_cast<size_t>(k)];
      sum_alpha += alpha;
      sum_diag += nbr_diag_[static_cast<size_t>(k)];
      b += alpha * t.dot(xyz[j] - x0);
      const int32_t entry = cache.nbr_entry[static_cast<size_t>(e)];
      if (entry >= 0) {
        const int32_t u = unknown_of_node[j];
        values[entry] -=
            alpha * t.dot(tangent[static_cast<size_t>(free_slots[static_cast<size_t>(u)])]);
      }
    }
    values[cache.diag_entry[static_cast<size_t>(r)]] += sum_diag + opt.beta * sum_alpha;
    rhs[r] = b;
  }
}

// Direct solver below direct_solver_max_nonzeros (LDLᵀ when chosen and symmetric, else
// SuperLU), CG (symmetric) or BiCGSTAB above.
absl::Status EdgeSmoother::SolveSystem(Pass& pass) {
  const EdgeSmoothOptions& opt = options_;
  EdgeSmoothStats& stats = *pass.stats;
  SolverCache& cache = *cache_;
  SpMat& matrix = cache.matrix;
  const Eigen::VectorXd& rhs = pass.rhs;
  Eigen::VectorXd& sol = pass.sol;
  const bool direct = stats.nonzeros < opt.direct_solver_max_nonzeros;
  if (direct && opt.direct_solver == EdgeDirectSolver::kSimplicialLdlt && laplacian_symmetric_) {
    stats.solver = EdgeLinearSolver::kSimplicialLdlt;
    if (!cache.ldlt_analysed) {
      cache.ldlt.analyzePattern(matrix);
      cache.ldlt_analysed = true;
    }
    cache.ldlt.factorize(matrix);
    if (cache.ldlt.info() != Eigen::Success) {
      cache.ldlt_analysed = false;
      return absl::InternalError(
          "edge smoothing: LDLT factorisation of the global edge system failed (singular; "
          "beta = 0 with a chain that has no fixed node?)");
    }
    sol = cache.ldlt.solve(rhs);
  } else if (direct) {
    stats.solver = EdgeLinearSolver::kSuperLu;
    cache.superlu.Factorize(matrix, cache.superlu_factored, laplacian_symmetric_);
    if (cache.superlu.info() != Eigen::Success) {
      cache.superlu_factored = false;
      return absl::InternalError(
          "edge smoothing: SuperLU factorisation of the global edge system failed (singular; "
          "beta = 0 with a chain that has no fixed node?)");
    }
    cache.superlu_factored = true;
    sol = cache.superlu.solve(rhs);
  } else if (laplacian_symmetric_) {
    stats.solver = EdgeLinearSolver::kConjugateGradient;
    Eigen::ConjugateGradient<SpMat, Eigen::Lower | Eigen::Upper> cg;
    cg.setTolerance(opt.iterative_tolerance);
    cg.setMaxIterations(opt.iterative_max_iterations);
    cg.compute(matrix);
    sol = cg.solve(rhs);
    stats.solver_iterations = static_cast<int32_t>(cg.iterations());
  } else {
    stats.solver = EdgeLinearSolver::kBiCgStab;
    Eigen::BiCGSTAB<SpMat> bicg;
    bicg.setTolerance(opt.iterative_tolerance);
    bicg.setMaxIterations(opt.iterative_max_iterations);
    bicg.compute(matrix);
    sol = bicg.solve(rhs);
    stats.solver_iterations = static_cast<int32_t>(bicg.iterations());
  }
  return absl::OkStatus();
}

}  // namespace shellsmooth
