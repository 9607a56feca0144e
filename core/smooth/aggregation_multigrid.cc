#include "core/smooth/aggregation_multigrid.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <utility>

#include "absl/strings/str_format.h"

namespace shellsmooth {
namespace {

constexpr int kMaxBlockSize = 8;
// Power iterations estimating ρ(D⁻¹A) for the prolongator smoothing (once per pattern).
constexpr int kPowerIterations = 10;
// A level whose aggregation keeps more than this fraction of its nodes ends the hierarchy.
constexpr double kMinCoarsening = 0.85;
// Largest coarsest level factorised densely (else the build fails: coarsening stalled).
constexpr int64_t kMaxDenseUnknowns = 3000;
// Reciprocal condition estimate below which the coarsest LU counts as singular.
constexpr double kSingularRcond = 1e-14;

using Csr = AggregationMultigrid::Csr;

// Inverts the bs × bs row-major block `m` into `inv`; false if singular or not finite.
bool InvertBlock(int bs, const double* m, double* inv) {
  if (bs == 1) {
    if (!(std::abs(m[0]) > 0.0) || !std::isfinite(1.0 / m[0])) return false;
    inv[0] = 1.0 / m[0];
    return true;
  }
  Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> a(m, bs,
                                                                                              bs);
  Eigen::FullPivLU<Eigen::MatrixXd> lu(a);
  if (!lu.isInvertible()) return false;
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> ai = lu.inverse();
  if (!ai.allFinite()) return false;
  std::memcpy(inv, ai.data(), sizeof(double) * bs * bs);
  return true;
}

// C = A·B for row-major A, B (Gustavson: a symbolic pass counting each row's columns, then the
// numeric pass), each row's columns sorted ascending. Written for the hierarchy's products, which
// would otherwise go through Eigen's storage-order conversions.
Csr Multiply(const Csr& a, const Csr& b) {
  const int64_t rows = a.rows(), cols = b.cols();
  const int* ao = a.outerIndexPtr();
  const int* ai = a.innerIndexPtr();
  const double* av = a.valuePtr();
  const int* bo = b.outerIndexPtr();
  const int* bi = b.innerIndexPtr();
  const double* bv = b.valuePtr();
  Csr c(rows, cols);
  std::vector<int64_t> mark(cols, -1);
  int* co = c.outerIndexPtr();
  co[0] = 0;
  for (int64_t r = 0; r < rows; ++r) {
    int count = 0;
    for (int k = ao[r]; k < ao[r + 1]; ++k) {
      for (int q = bo[ai[k]]; q < bo[ai[k] + 1]; ++q) {
        if (mark[bi[q]] != r) {
          mark[bi[q]] = r;
          ++count;
        }
      }
    }
    co[r + 1] = co[r] + count;
  }
  c.resizeNonZeros(co[rows]);
  int* ci = c.innerIndexPtr();
  double* cv = c.valuePtr();
  std::vector<double> acc(cols, 0.0);
  std::fill(mark.begin(), mark.end(), -1);
  for (int64_t r = 0; r < rows; ++r) {
    int* row_cols = ci + co[r];
    int n = 0;
    for (int k = ao[r]; k < ao[r + 1]; ++k) {
      const double x = av[k];
      for (int q = bo[ai[k]]; q < bo[ai[k] + 1]; ++q) {
        const int j = bi[q];
        if (mark[j] != r) {
          mark[j] = r;
          acc[j] = 0.0;
          row_cols[n++] = j;
        }
        acc[j] += x * bv[q];
      }
    }
    std::sort(row_cols, row_cols + n);
    for (int q = 0; q < n; ++q) cv[co[r] + q] = acc[row_cols[q]];
  }
  return c;
}

}  // namespace

double AggregationMultigrid::operator_complexity() const {
  if (levels_.empty() || levels_[0].a.nonZeros() == 0) return 0.0;
  double sum = 0.0;
  for (const Level& l : levels_) sum += static_cast<double>(l.a.nonZeros());
  return sum / static_cast<double>(levels_[0].a.nonZeros());
}

// Vaněk's three passes on the graph of strong node couplings.
void AggregationMultigrid::Aggregate(Level& level) const {
  const int bs = o_.block_size;
  const Csr& a = level.a;
  const int32_t nn = static_cast<int32_t>(a.rows() / bs);
  // ‖A_ij‖_F² per node pair, gathered row block by row block.
  std::vector<double> diag_norm2(nn, 0.0);
  for (int32_t i = 0; i < nn; ++i) {
    for (int c = 0; c < bs; ++c) {
      for (Csr::InnerIterator it(a, i * bs + c); it; ++it) {
        if (it.col() / bs == i) diag_norm2[i] += it.value() * it.value();
      }
    }
  }
  std::vector<int32_t> strong_offset(nn + 1, 0), strong;
  std::vector<double> strong_value;
  std::vector<double> acc(nn, 0.0);
  std::vector<int32_t> mark(nn, -1), touched;
  const double theta2 = o_.strength * o_.strength;
  for (int32_t i = 0; i < nn; ++i) {
    touched.clear();
    for (int c = 0; c < bs; ++c) {
      for (Csr::InnerIterator it(a, i * bs + c); it; ++it) {
        const int32_t j = static_cast<int32_t>(it.col() / bs);
        if (j == i) continue;
        if (mark[j] != i) {
          mark[j] = i;
          touched.push_back(j);
        }
        acc[j] += it.value() * it.value();
      }
    }
    for (int32_t j : touched) {
      const double s2 = acc[j];
      // ‖A_ij‖ > θ √(‖A_ii‖ ‖A_jj‖)  ⇔  ‖A_ij‖² > θ² ‖A_ii‖ ‖A_jj‖ (norms from squares).
      if (s2 * s2 > theta2 * theta2 * diag_norm2[i] * diag_norm2[j] && s2 > 0.0) {
        strong.push_back(j);
        strong_value.push_back(s2);
      }
      acc[j] = 0.0;
    }
    strong_offset[i + 1] = static_cast<int32_t>(strong.size());
  }

  std::vector<int32_t>& agg = level.aggregate;
  agg.assign(nn, -1);
  int32_t count = 0;
  // Pass 1: a node whose strong neighbours are all free seeds an aggregate with them.
  for (int32_t i = 0; i < nn; ++i) {
    if (agg[i] >= 0 || strong_offset[i + 1] == strong_offset[i]) continue;
    bool free = true;
    for (int32_t k = strong_offset[i]; k < strong_offset[i + 1] && free; ++k) {
      free = agg[strong[k]] < 0;
    }
    if (!free) continue;
    agg[i] = count;
    for (int32_t k = strong_offset[i]; k < strong_offset[i + 1]; ++k) agg[strong[k]] = count;
    ++count;
  }
  // Pass 2: a remaining node joins the aggregate of its strongest pass-1 neighbour.
  const std::vector<int32_t> first = agg;
  for (int32_t i = 0; i < nn; ++i) {
    if (agg[i] >= 0) continue;
    double best = -1.0;
    for (int32_t k = strong_offset[i]; k < strong_offset[i + 1]; ++k) {
      if (first[strong[k]] >= 0 && strong_value[k] > best) {
        best = strong_value[k];
        agg[i] = first[strong[k]];
      }
    }
  }
  // Pass 3: the rest form aggregates with their remaining strong neighbours (or alone).
  for (int32_t i = 0; i < nn; ++i) {
    if (agg[i] >= 0) continue;
    agg[i] = count;
    for (int32_t k = strong_offset[i]; k < strong_offset[i + 1]; ++k) {
      if (agg[strong[k]] < 0) agg[strong[k]] = count;
    }
    ++count;
  }
}

absl::Status AggregationMultigrid::InvertDiagonal(Level& lev, size_t l) const {
  const int bs = o_.block_size;
  const int32_t nn = static_cast<int32_t>(lev.a.rows() / bs);
  lev.diag_inv.assign(static_cast<size_t>(nn) * bs * bs, 0.0);
  double block[kMaxBlockSize * kMaxBlockSize];
  for (int32_t i = 0; i < nn; ++i) {
    std::fill(block, block + bs * bs, 0.0);
    for (int c = 0; c < bs; ++c) {
      for (Csr::InnerIterator it(lev.a, i * bs + c); it; ++it) {
        const int64_t col = it.col();
        if (col / bs == i) block[c * bs + (col - i * bs)] = it.value();
      }
    }
    if (!InvertBlock(bs, block, &lev.diag_inv[static_cast<size_t>(i) * bs * bs])) {
      return absl::FailedPreconditionError(absl::StrFormat(
          "multigrid: diagonal block of node %d on level %d is singular", i, l));
    }
  }
  return absl::OkStatus();
}

absl::Status AggregationMultigrid::Compute(const Eigen::SparseMatrix<double>& a) {
  absl::Status status = Build(a);
  if (!status.ok()) {
    // A half-built hierarchy must not be taken for a reusable one.
    levels_.clear();
    ready_ = false;
  }
  return status;
}

absl::Status AggregationMultigrid::Build(const Eigen::SparseMatrix<double>& a) {
  const int bs = o_.block_size;
  if (bs < 1 || bs > kMaxBlockSize) {
    return absl::InvalidArgumentError(
        absl::StrFormat("multigrid block_size %d is outside [1, %d]", bs, kMaxBlockSize));
  }
  if (!(o_.strength >= 0.0 && o_.strength < 1.0) || o_.coarsest_unknowns < 1 ||
      o_.max_levels < 1 || !(o_.jacobi_damping > 0.0 && o_.jacobi_damping < 2.0)) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "multigrid options out of range: strength %g (in [0, 1)), coarsest_unknowns %d (>= 1), "
        "max_levels %d (>= 1), jacobi_damping %g (in (0, 2))",
        o_.strength, o_.coarsest_unknowns, o_.max_levels, o_.jacobi_damping));
  }
  if (a.rows() != a.cols() || a.rows() == 0 || a.rows() % bs != 0) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "multigrid matrix is %d x %d; it must be square, non-empty and a multiple of the block "
        "size %d",
        a.rows(), a.cols(), bs));
  }
  Csr fine = a;
  fine.makeCompressed();
  for (int64_t k = 0; k < fine.nonZeros(); ++k) {
    if (!std::isfinite(fine.valuePtr()[k])) {
      return absl::InvalidArgumentError("multigrid matrix has a non-finite entry");
    }
  }
  const Csr* previous = levels_.empty() ? nullptr : &levels_[0].a;
  const bool same =
      ready_ && previous->rows() == fine.rows() && previous->nonZeros() == fine.nonZeros() &&
      std::equal(fine.outerIndexPtr(), fine.outerIndexPtr() + fine.rows() + 1,
                 previous->outerIndexPtr()) &&
      std::equal(fine.innerIndexPtr(), fine.innerIndexPtr() + fine.nonZeros(),
                 previous->innerIndexPtr());
  reused_ = same;
  ready_ = false;
  if (same) {
    // Refresh the finest level only (its smoother and, for a one-level hierarchy, the LU).
    levels_[0].a = std::move(fine);
    if (levels_.size() == 1) {
      coarsest_lu_.compute(Eigen::MatrixXd(levels_[0].a));
      if (!(coarsest_lu_.rcond() > kSingularRcond)) {
        return absl::FailedPreconditionError(absl::StrFormat(
            "multigrid coarsest matrix (%d unknowns, level 0) is singular", levels_[0].a.rows()));
      }
    } else if (absl::Status st = InvertDiagonal(levels_[0], 0); !st.ok()) {
      return st;
    }
    ready_ = true;
    return absl::OkStatus();
  }
  levels_.clear();
  levels_.reserve(o_.max_levels);
  levels_.emplace_back();
  levels_[0].a = std::move(fine);

  for (size_t l = 0;; ++l) {
    const int64_t unknowns = levels_[l].a.rows();
    bool coarsest =
        unknowns <= o_.coarsest_unknowns || static_cast<int>(l) + 1 >= o_.max_levels;
    int32_t coarse_nodes = 0;
    if (!coarsest) {
      Aggregate(levels_[l]);
      for (int32_t g : levels_[l].aggregate) coarse_nodes = std::max(coarse_nodes, g + 1);
      if (static_cast<double>(coarse_nodes) * bs > kMinCoarsening * unknowns) {
        coarsest = true;  // the couplings are too weak to coarsen further
      }
    }
    Level& lev = levels_[l];
    lev.x.setZero(unknowns);
    lev.b.setZero(unknowns);
    lev.res.setZero(unknowns);
    if (coarsest) {
      if (unknowns > kMaxDenseUnknowns) {
        return absl::FailedPreconditionError(absl::StrFormat(
            "multigrid coarsening stalled at %d unknowns on level %d (couplings too weak)",
            unknowns, l));
      }
      lev.aggregate.clear();
      coarsest_lu_.compute(Eigen::MatrixXd(lev.a));
      if (!(coarsest_lu_.rcond() > kSingularRcond)) {
        return absl::FailedPreconditionError(absl::StrFormat(
            "multigrid coarsest matrix (%d unknowns, level %d) is singular", unknowns, l));
      }
      levels_.resize(l + 1);
      break;
    }
    const int32_t nn = static_cast<int32_t>(unknowns / bs);
    if (absl::Status st = InvertDiagonal(lev, l); !st.ok()) return st;
    std::vector<Eigen::Triplet<double>> dinv_triplets;
    dinv_triplets.reserve(lev.diag_inv.size());
    for (int32_t i = 0; i < nn; ++i) {
      const double* inv = &lev.diag_inv[static_cast<size_t>(i) * bs * bs];
      for (int r = 0; r < bs; ++r) {
        for (int c = 0; c < bs; ++c) {
          dinv_triplets.emplace_back(i * bs + r, i * bs + c, inv[r * bs + c]);
        }
      }
    }
    Csr dinv(unknowns, unknowns);
    double omega = 0.0;
    dinv.setFromTriplets(dinv_triplets.begin(), dinv_triplets.end());
    // ω = damping / ρ(D⁻¹A), ρ by power iteration.
    {
      Eigen::VectorXd v(unknowns), w(unknowns);
      uint64_t seed = 0x9e3779b97f4a7c15ULL;
      for (int64_t k = 0; k < unknowns; ++k) {
        seed = seed * 6364136223846793005ULL + 1442695040888963407ULL;
        v[k] = 0.5 + static_cast<double>(seed >> 11) / static_cast<double>(1ULL << 53);
      }
      double rho = 1.0;
      for (int it = 0; it < kPowerIterations; ++it) {
        const double vn = v.norm();
        if (!(vn > 0.0)) break;
        v /= vn;
        w.noalias() = lev.a * v;
        v.noalias() = dinv * w;
        rho = v.norm();
      }
      omega = rho > 0.0 && std::isfinite(rho) ? o_.jacobi_damping / rho : 0.0;
    }
    // Tentative prolongator: 1/√|aggregate| per node and component.
    std::vector<int32_t> size(coarse_nodes, 0);
    for (int32_t g : lev.aggregate) ++size[g];
    std::vector<Eigen::Triplet<double>> pt;
    pt.reserve(unknowns);
    for (int32_t i = 0; i < nn; ++i) {
      const int32_t g = lev.aggregate[i];
      const double v = 1.0 / std::sqrt(static_cast<double>(size[g]));
      for (int c = 0; c < bs; ++c) pt.emplace_back(i * bs + c, g * bs + c, v);
    }
    Csr tentative(unknowns, static_cast<int64_t>(coarse_nodes) * bs);
    tentative.setFromTriplets(pt.begin(), pt.end());
    // P = (I − ω D⁻¹A) P_tent; R = Pᵀ; A_c = R A P.
    const Csr dap = Multiply(dinv, Multiply(lev.a, tentative));
    lev.p = tentative - omega * dap;
    lev.r = lev.p.transpose();
    Csr ac = Multiply(lev.r, Multiply(lev.a, lev.p));
    levels_.emplace_back();
    levels_[l + 1].a = std::move(ac);
  }
  ready_ = true;
  return absl::OkStatus();
}

void AggregationMultigrid::RelaxBlock(const Level& level, int32_t i) const {
  const int bs = o_.block_size;
  const Csr& a = level.a;
  const int* outer = a.outerIndexPtr();
  const int* inner = a.innerIndexPtr();
  const double* val = a.valuePtr();
  double* x = level.x.data();
  const double* b = level.b.data();
  double s[kMaxBlockSize];
  for (int c = 0; c < bs; ++c) {
    const int row = i * bs + c;
    double sum = b[row];
    for (int k = outer[row]; k < outer[row + 1]; ++k) sum -= val[k] * x[inner[k]];
    s[c] = sum;
  }
  const double* inv = &level.diag_inv[static_cast<size_t>(i) * bs * bs];
  for (int r = 0; r < bs; ++r) {
    double d = 0.0;
    for (int c = 0; c < bs; ++c) d += inv[r * bs + c] * s[c];
    x[i * bs + r] += d;
  }
}

void AggregationMultigrid::SmoothForward(const Level& level) const {
  const int32_t nn = static_cast<int32_t>(level.a.rows() / o_.block_size);
  for (int32_t i = 0; i < nn; ++i) RelaxBlock(level, i);
}

void AggregationMultigrid::SmoothBackward(const Level& level) const {
  const int32_t nn = static_cast<int32_t>(level.a.rows() / o_.block_size);
  for (int32_t i = nn - 1; i >= 0; --i) RelaxBlock(level, i);
}

void AggregationMultigrid::Cycle(size_t l) const {
  const Level& lev = levels_[l];
  if (l + 1 == levels_.size()) {
    lev.x = coarsest_lu_.solve(lev.b);
    return;
  }
  const Level& next = levels_[l + 1];
  lev.x.setZero();
  SmoothForward(lev);
  lev.res.noalias() = lev.a * lev.x;
  lev.res = lev.b - lev.res;
  next.b.noalias() = lev.r * lev.res;
  Cycle(l + 1);
  lev.x.noalias() += lev.p * next.x;
  SmoothBackward(lev);
}

void AggregationMultigrid::Apply(Eigen::Ref<const Eigen::VectorXd> b, Eigen::VectorXd& x) const {
  if (!ready_ || b.size() != levels_[0].a.rows()) {
    x = b;  // not computed (or a mismatched size): the identity, as documented
    return;
  }
  levels_[0].b = b;
  Cycle(0);
  x = levels_[0].x;
}

}  // namespace shellsmooth
