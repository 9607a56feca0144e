#include "core/smooth/face_smoother.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>
#include <utility>

#include <Eigen/Dense>
#include <Eigen/IterativeLinearSolvers>
#include <Eigen/Sparse>
#include <Eigen/SparseLU>

#include "absl/status/status.h"
#include "absl/strings/str_format.h"
#include "core/smooth/knupp_principles.h"
#include "core/smooth/knupp_stencil.h"

namespace shellsmooth {
namespace {

using Mat2 = Eigen::Matrix2d;

// A 2×2 block whose determinant is below this fraction of its squared norm is treated as
// singular and the node falls back to the Length principle for that sweep.
constexpr double kSingularBlock = 1e-12;

double Cross(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }

// Everything SmoothFace derives from the patch before it moves anything.
struct Prepared {
  std::vector<int32_t> free;       // free node ids, ascending
  std::vector<int32_t> slot;       // node → index in `free`, or -1
  std::vector<int32_t> st_offset;  // per free slot: range in st_nodes / st_weights
  std::vector<int32_t> st_nodes;
  std::vector<DerivativeWeights> st_weights;
  std::vector<DerivativeWeights> st_center;  // per free slot
  std::vector<int32_t> ne_offset;  // node → adjacent elements (CSR)
  std::vector<int32_t> ne_elements;
  std::vector<int32_t> active_elements;  // elements with at least one free node
  std::vector<double> local_size;  // per node: mean incident edge length, model units
  double reference_length = 1.0;
  Vec2 origin = Vec2::Zero();
  int topologies = 0;
};

absl::Status ValidateInput(const FacePatch& patch, const FaceSmoothOptions& o) {
  const size_t nv = patch.uv.size();
  if (patch.fixed.size() != nv) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "face patch has %d uv positions but %d fixed flags", nv, patch.fixed.size()));
  }
  for (size_t i = 0; i < nv; ++i) {
    if (!patch.uv[i].allFinite()) {
      return absl::InvalidArgumentError(
          absl::StrFormat("face patch node %d has a non-finite uv position", i));
    }
  }
  for (size_t e = 0; e < patch.elements.size(); ++e) {
    const std::array<int32_t, 4>& el = patch.elements[e];
    const int n = el[3] < 0 ? 3 : 4;
    if (el[3] < -1) {
      return absl::InvalidArgumentError(absl::StrFormat(
          "face patch element %d: 4th node index %d (use -1 for a triangle)", e, el[3]));
    }
    for (int c = 0; c < n; ++c) {
      if (el[c] < 0 || static_cast<size_t>(el[c]) >= nv) {
        return absl::InvalidArgumentError(absl::StrFormat(
            "face patch element %d: node index %d out of range [0, %d)", e, el[c], nv));
      }
      for (int d = 0; d < c; ++d) {
        if (el[c] == el[d]) {
          return absl::InvalidArgumentError(
              absl::StrFormat("face patch element %d repeats node %d", e, el[c]));
        }
      }
    }
  }
  const KnuppWeights& w = o.weights;
  for (double v : {w.length, w.area, w.orthogonality, w.winslow, w.area_orthogonality}) {
    if (!std::isfinite(v) || v < 0.0) {
      return absl::InvalidArgumentError("face smoothing weights must be finite and >= 0");
    }
  }
  if (w.length + w.winslow + w.area_orthogonality <= 0.0) {
    return absl::InvalidArgumentError(
        "face smoothing needs a positive length, winslow or area_orthogonality weight (area "
        "and orthogonality alone are not elliptic)");
  }
  if (!std::isfinite(o.reference_length)) {
    return absl::InvalidArgumentError("face smoothing reference_length must be finite");
  }
  if (o.picard_iterations < 0) {
    return absl::InvalidArgumentError("face smoothing picard_iterations must be >= 0");
  }
  if (!(o.tolerance >= 0.0)) {
    return absl::InvalidArgumentError("face smoothing tolerance must be >= 0");
  }
  const double max_relaxation = o.scheme == FaceSmoothScheme::kGlobalSystem ? 1.0 : 2.0;
  const bool relaxation_ok = o.scheme == FaceSmoothScheme::kGlobalSystem
                                 ? (o.relaxation > 0.0 && o.relaxation <= 1.0)
                                 : (o.relaxation > 0.0 && o.relaxation < 2.0);
  if (!relaxation_ok) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "face smoothing relaxation %g outside (0, %g%s", o.relaxation, max_relaxation,
        o.scheme == FaceSmoothScheme::kGlobalSystem ? "]" : ")"));
  }
  if (o.free_layers < -1) {
    return absl::InvalidArgumentError("face smoothing free_layers must be >= -1");
  }
  if (!(o.free_distance >= 0.0) || !std::isfinite(o.free_distance)) {
    return absl::InvalidArgumentError("face smoothing free_distance must be finite and >= 0");
  }
  if (o.max_step_halvings < 0 || o.max_step_halvings > 60) {
    return absl::InvalidArgumentError("face smoothing max_step_halvings must be in [0, 60]");
  }
  if (o.iterative_max_iterations < 1 || !(o.iterative_tolerance > 0.0)) {
    return absl::InvalidArgumentError(
        "face smoothing iterative solver needs max iterations >= 1 and tolerance > 0");
  }
  return absl::OkStatus();
}

absl::StatusOr<Prepared> Prepare(const FacePatch& patch, const FaceSmoothOptions& o) {
  const int32_t nv = static_cast<int32_t>(patch.uv.size());
  const int32_t ne = static_cast<int32_t>(patch.elements.size());
  Prepared p;

  // Node → element adjacency.
  p.ne_offset.assign(nv + 1, 0);
  for (const auto& el : patch.elements) {
    for (int c = 0; c < (el[3] < 0 ? 3 : 4); ++c) ++p.ne_offset[el[c] + 1];
  }
  for (int32_t i = 0; i < nv; ++i) p.ne_offset[i + 1] += p.ne_offset[i];
  p.ne_elements.resize(p.ne_offset[nv]);
  {
    std::vector<int32_t> fill(p.ne_offset.begin(), p.ne_offset.end() - 1);
    for (int32_t e = 0; e < ne; ++e) {
      const auto& el = patch.elements[e];
      for (int c = 0; c < (el[3] < 0 ? 3 : 4); ++c) p.ne_elements[fill[el[c]]++] = e;
    }
  }

  // Unique element edges → node adjacency, lengths.
  std::vector<std::pair<int32_t, int32_t>> edges;
  edges.reserve(static_cast<size_t>(ne) * 4);
  for (const auto& el : patch.elements) {
    const int n = el[3] < 0 ? 3 : 4;
    for (int c = 0; c < n; ++c) {
      const int32_t a = el[c], b = el[(c + 1) % n];
      edges.emplace_back(std::min(a, b), std::max(a, b));
    }
  }
  std::sort(edges.begin(), edges.end());
  edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
  std::vector<int32_t> nn_offset(nv + 1, 0), nn(edges.size() * 2);
  std::vector<double> nn_length(edges.size() * 2);
  for (const auto& [a, b] : edges) {
    ++nn_offset[a + 1];
    ++nn_offset[b + 1];
  }
  for (int32_t i = 0; i < nv; ++i) nn_offset[i + 1] += nn_offset[i];
  double length_sum = 0.0;
  {
    std::vector<int32_t> fill(nn_offset.begin(), nn_offset.end() - 1);
    for (const auto& [a, b] : edges) {
      const double len = (patch.uv[a] - patch.uv[b]).norm();
      length_sum += len;
      nn_length[fill[a]] = len;
      nn[fill[a]++] = b;
      nn_length[fill[b]] = len;
      nn[fill[b]++] = a;
    }
  }
  const double mean_edge = edges.empty() ? 0.0 : length_sum / static_cast<double>(edges.size());
  p.reference_length = o.reference_length > 0.0 ? o.reference_length : mean_edge;
  p.local_size.assign(nv, mean_edge);
  for (int32_t i = 0; i < nv; ++i) {
    const int32_t deg = nn_offset[i + 1] - nn_offset[i];
    if (deg == 0) continue;
    double s = 0.0;
    for (int32_t j = nn_offset[i]; j < nn_offset[i + 1]; ++j) s += nn_length[j];
    p.local_size[i] = s / deg;
  }

  // Free set: non-fixed nodes within free_layers BFS layers (and free_distance) of fixed nodes.
  p.slot.assign(nv, -1);
  if (o.free_layers != 0) {
    std::vector<int32_t> layer(nv, -1);
    std::vector<int32_t> queue;
    queue.reserve(nv);
    for (int32_t i = 0; i < nv; ++i) {
      if (patch.fixed[i]) {
        layer[i] = 0;
        queue.push_back(i);
      }
    }
    for (size_t q = 0; q < queue.size(); ++q) {
      const int32_t i = queue[q];
      for (int32_t j = nn_offset[i]; j < nn_offset[i + 1]; ++j) {
        if (layer[nn[j]] < 0) {
          layer[nn[j]] = layer[i] + 1;
          queue.push_back(nn[j]);
        }
      }
    }
    std::vector<double> dist;
    if (o.free_distance > 0.0) {
      // Dijkstra along element edges in uv from all fixed nodes.
      dist.assign(nv, std::numeric_limits<double>::infinity());
      using Item = std::pair<double, int32_t>;
      std::priority_queue<Item, std::vector<Item>, std::greater<>> heap;
      for (int32_t i = 0; i < nv; ++i) {
        if (patch.fixed[i]) {
          dist[i] = 0.0;
          heap.emplace(0.0, i);
        }
      }
      while (!heap.empty()) {
        const auto [d, i] = heap.top();
        heap.pop();
        if (d > dist[i] || d > o.free_distance) continue;
        for (int32_t j = nn_offset[i]; j < nn_offset[i + 1]; ++j) {
          const double nd = d + nn_length[j];
          if (nd < dist[nn[j]]) {
            dist[nn[j]] = nd;
            heap.emplace(nd, nn[j]);
          }
        }
      }
    }
    for (int32_t i = 0; i < nv; ++i) {
      if (patch.fixed[i]) continue;
      if (layer[i] < 0) {
        if (o.free_layers < 0 && o.free_distance <= 0.0) {
          return absl::InvalidArgumentError(absl::StrFormat(
              "face patch node %d is free but not connected to any fixed node (the smoothing "
              "problem would be singular)",
              i));
        }
        continue;
      }
      if (o.free_layers > 0 && layer[i] > o.free_layers) continue;
      if (o.free_distance > 0.0 && !(dist[i] <= o.free_distance)) continue;
      p.slot[i] = static_cast<int32_t>(p.free.size());
      p.free.push_back(i);
    }
  }
  if (!p.free.empty() && !(p.reference_length > 0.0)) {
    return absl::InvalidArgumentError(
        "face patch has zero mean edge length; cannot non-dimensionalise uv");
  }

  // Stencils of the free nodes.
  ReferenceStencilCache cache;
  p.st_offset.assign(1, 0);
  p.st_center.reserve(p.free.size());
  std::vector<uint8_t> element_active(ne, 0);
  for (const int32_t i : p.free) {
    const std::span<const int32_t> adjacent(p.ne_elements.data() + p.ne_offset[i],
                                            p.ne_offset[i + 1] - p.ne_offset[i]);
    for (int32_t e : adjacent) element_active[e] = 1;
    absl::StatusOr<NodeFan> fan = BuildNodeFan(i, patch.elements, adjacent);
    if (!fan.ok()) return fan.status();
    absl::StatusOr<const ReferenceStencil*> stencil = cache.Get(fan->sizes);
    if (!stencil.ok()) {
      return absl::InvalidArgumentError(
          absl::StrFormat("face patch node %d: %s", i, stencil.status().message()));
    }
    for (size_t m = 0; m < fan->points.size(); ++m) {
      p.st_nodes.push_back(fan->points[m]);
      p.st_weights.push_back((*stencil)->weights[m]);
    }
    p.st_center.push_back((*stencil)->center);
    p.st_offset.push_back(static_cast<int32_t>(p.st_nodes.size()));
  }
  p.topologies = static_cast<int>(cache.size());
  for (int32_t e = 0; e < ne; ++e) {
    if (element_active[e]) p.active_elements.push_back(e);
  }

  // Origin for the non-dimensional coordinates: the bounding-box minimum (keeps them O(1)).
  if (nv > 0) {
    p.origin = patch.uv[0];
    for (const Vec2& q : patch.uv) p.origin = p.origin.cwiseMin(q);
  }
  return p;
}

// Largest matrix the LU fallback of a non-converged BiCGSTAB solve factorises.
constexpr int64_t kMaxFallbackNonzeros = 4'000'000;

enum class IterativeOutcome : uint8_t { kConverged, kNotConverged, kFailed };

// Solves A X = B column by column with Jacobi-preconditioned BiCGSTAB started from `guess`
// (the current positions, so the Picard correction is all that must be resolved). On
// kNotConverged `sol` holds the last iterate.
IterativeOutcome SolveIterative(const Eigen::SparseMatrix<double>& a, const Eigen::MatrixXd& rhs,
                                const Eigen::MatrixXd& guess, double tolerance,
                                int max_iterations, Eigen::MatrixXd& sol) {
  if (a.outerIndexPtr() == nullptr || a.rows() == 0) return IterativeOutcome::kFailed;
  Eigen::BiCGSTAB<Eigen::SparseMatrix<double>, Eigen::DiagonalPreconditioner<double>> it;
  it.setTolerance(tolerance);
  it.setMaxIterations(max_iterations);
  it.compute(a);
  if (it.info() != Eigen::Success) return IterativeOutcome::kFailed;
  sol.resize(rhs.rows(), rhs.cols());
  bool converged = true;
  for (int c = 0; c < rhs.cols(); ++c) {
    sol.col(c) = it.solveWithGuess(rhs.col(c), guess.col(c));
    converged = converged && it.info() == Eigen::Success;
  }
  return converged ? IterativeOutcome::kConverged : IterativeOutcome::kNotConverged;
}

// The smoothing state shared by both schemes.
class FaceSmoothRun {
 public:
  FaceSmoothRun(FacePatch& patch, const FaceSmoothOptions& options, const Prepared& prep,
                const ElementValidityFn& extra)
      : patch_(patch), o_(options), p_(prep), extra_(extra) {
    x_.resize(patch.uv.size());
    for (size_t i = 0; i < x_.size(); ++i) x_[i] = ToLocal(patch.uv[i]);
    was_valid_.assign(patch.elements.size(), 0);
    for (int32_t e : p_.active_elements) was_valid_[e] = Valid(e) ? 1 : 0;
    stamp_.assign(patch.elements.size(), 0);
    node_stamp_.assign(patch.uv.size(), 0);
  }

  // One Gauss–Seidel sweep; returns the largest move (model units) and relative move.
  void SweepLocal(FaceSmoothResult& r, double& max_move, double& max_rel);
  // One global solve + backtracking; false if the solver failed (nothing moved).
  bool SolveGlobal(FaceSmoothResult& r, double& max_move, double& max_rel);

 private:
  Vec2 ToLocal(const Vec2& uv) const { return (uv - p_.origin) / p_.reference_length; }
  Vec2 ToUv(const Vec2& x) const { return p_.origin + p_.reference_length * x; }

  bool Valid(int32_t e) const {
    return IsElementValidInUv(patch_.uv, patch_.elements[e], patch_.fixed) &&
           (!extra_ || extra_(e));
  }
  // Every previously valid element around node i is still valid.
  bool AdjacentValid(int32_t i) const {
    for (int32_t j = p_.ne_offset[i]; j < p_.ne_offset[i + 1]; ++j) {
      const int32_t e = p_.ne_elements[j];
      if (was_valid_[e] && !Valid(e)) return false;
    }
    return true;
  }
  // Frozen-T blocks of free slot s: B_m for each stencil point (into blocks_) and B_0.
  Mat2 Blocks(int32_t s);

  FacePatch& patch_;
  const FaceSmoothOptions& o_;
  const Prepared& p_;
  const ElementValidityFn& extra_;
  std::vector<Vec2> x_;            // non-dimensional positions of all nodes
  std::vector<uint8_t> was_valid_;  // element valid at the start of the current step
  std::vector<Mat2> blocks_;       // scratch: B_m of the current node
  std::vector<uint32_t> stamp_;    // scratch de-duplication marks (elements)
  std::vector<uint32_t> node_stamp_;
  // Global scheme, direct solver: sparse LU whose column ordering and symbolic analysis are
  // computed in the first solve of the call and reused (the stencils, hence the sparsity
  // pattern, do not change within a call; only values are refactorised).
  Eigen::SparseLU<Eigen::SparseMatrix<double>, Eigen::COLAMDOrdering<int>> lu_;
  bool lu_analysed_ = false;
  uint32_t stamp_value_ = 0;
};

Mat2 FaceSmoothRun::Blocks(int32_t s) {
  const int32_t i = p_.free[s];
  const int32_t begin = p_.st_offset[s], end = p_.st_offset[s + 1];
  const DerivativeWeights& c = p_.st_center[s];
  Vec2 a = c[kDXi] * x_[i], b = c[kDEta] * x_[i];
  for (int32_t j = begin; j < end; ++j) {
    a += p_.st_weights[j][kDXi] * x_[p_.st_nodes[j]];
    b += p_.st_weights[j][kDEta] * x_[p_.st_nodes[j]];
  }
  KnuppTMatrices t = ComputeKnuppTMatrices(a, b, o_.weights);
  Mat2 b0 = t.t11 * c[kDXiXi] + t.t12 * c[kDXiEta] + t.t22 * c[kDEtaEta];
  if (!(std::abs(b0.determinant()) > kSingularBlock * b0.squaredNorm())) {
    // Generalised stencils with a large cross term can make B_0 singular: use Length.
    t.t11 = t.t22 = 2.0 * Mat2::Identity();
    t.t12.setZero();
    b0 = t.t11 * (c[kDXiXi] + c[kDEtaEta]);
  }
  blocks_.resize(end - begin);
  for (int32_t j = begin; j < end; ++j) {
    const DerivativeWeights& w = p_.st_weights[j];
    blocks_[j - begin] = t.t11 * w[kDXiXi] + t.t12 * w[kDXiEta] + t.t22 * w[kDEtaEta];
  }
  return b0;
}

void FaceSmoothRun::SweepLocal(FaceSmoothResult& r, double& max_move, double& max_rel) {
  for (int32_t s = 0; s < static_cast<int32_t>(p_.free.size()); ++s) {
    const int32_t i = p_.free[s];
    const Mat2 b0 = Blocks(s);
    Vec2 rhs = Vec2::Zero();
    for (int32_t j = p_.st_offset[s]; j < p_.st_offset[s + 1]; ++j) {
      rhs -= blocks_[j - p_.st_offset[s]] * x_[p_.st_nodes[j]];
    }
    const Vec2 target = b0.partialPivLu().solve(rhs);
    const Vec2 d = o_.relaxation * (target - x_[i]);
    if (!d.allFinite() || d.squaredNorm() == 0.0) continue;
    const Vec2 saved_uv = patch_.uv[i];
    double step = 1.0;
    bool accepted = false;
    int halvings = 0;
    for (; halvings <= o_.max_step_halvings; ++halvings, step *= 0.5) {
      patch_.uv[i] = ToUv(x_[i] + step * d);
      if (AdjacentValid(i)) {
        accepted = true;
        break;
      }
    }
    if (!accepted) {
      patch_.uv[i] = saved_uv;
      ++r.rejected_moves;
      continue;
    }
    if (halvings > 0) ++r.shortened_moves;
    const Vec2 new_x = x_[i] + step * d;
    const double move = (patch_.uv[i] - saved_uv).norm();
    x_[i] = new_x;
    max_move = std::max(max_move, move);
    max_rel = std::max(max_rel, move / p_.local_size[i]);
    // Elements that the move untangled are protected from now on.
    for (int32_t j = p_.ne_offset[i]; j < p_.ne_offset[i + 1]; ++j) {
      const int32_t e = p_.ne_elements[j];
      if (!was_valid_[e] && Valid(e)) was_valid_[e] = 1;
    }
  }
}

bool FaceSmoothRun::SolveGlobal(FaceSmoothResult& r, double& max_move, double& max_rel) {
  const int32_t n = static_cast<int32_t>(p_.free.size());
  const bool coupled = !IsUncoupled(o_.weights);
  const int dim = coupled ? 2 * n : n;
  std::vector<Eigen::Triplet<double>> triplets;
  triplets.reserve(static_cast<size_t>(p_.st_nodes.size() + n) * (coupled ? 4 : 1));
  Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(dim, coupled ? 1 : 2);
  Eigen::MatrixXd guess(dim, coupled ? 1 : 2);
  for (int32_t s = 0; s < n; ++s) {
    const int32_t i = p_.free[s];
    const Mat2 b0 = Blocks(s);
    auto add = [&](int32_t col_slot, const Mat2& b) {
      if (coupled) {
        for (int rr = 0; rr < 2; ++rr) {
          for (int cc = 0; cc < 2; ++cc) {
            // Zeros are kept: the pattern must be the same in every Picard iteration.
            triplets.emplace_back(2 * s + rr, 2 * col_slot + cc, b(rr, cc));
          }
        }
      } else {
        triplets.emplace_back(s, col_slot, b(0, 0));  // uncoupled: b = b(0,0)·I
      }
    };
    add(s, b0);
    for (int32_t j = p_.st_offset[s]; j < p_.st_offset[s + 1]; ++j) {
      const int32_t m = p_.st_nodes[j];
      const Mat2& b = blocks_[j - p_.st_offset[s]];
      if (p_.slot[m] >= 0) {
        add(p_.slot[m], b);
      } else if (coupled) {
        rhs.block<2, 1>(2 * s, 0) -= b * x_[m];
      } else {
        rhs.row(s) -= b(0, 0) * x_[m].transpose();
      }
    }
    if (coupled) {
      guess.block<2, 1>(2 * s, 0) = x_[i];
    } else {
      guess.row(s) = x_[i].transpose();
    }
  }
  Eigen::SparseMatrix<double> a(dim, dim);
  a.setFromTriplets(triplets.begin(), triplets.end());
  a.makeCompressed();
  Eigen::MatrixXd sol;
  auto solve_direct = [&]() {
    if (!lu_analysed_) {
      lu_.analyzePattern(a);
      lu_analysed_ = true;
    }
    lu_.factorize(a);
    if (lu_.info() != Eigen::Success) return false;
    sol = lu_.solve(rhs);
    return lu_.info() == Eigen::Success;
  };
  if (a.nonZeros() <= o_.direct_solver_max_nonzeros) {
    if (!solve_direct()) return false;
  } else {
    const IterativeOutcome outcome = SolveIterative(a, rhs, guess, o_.iterative_tolerance,
                                                    o_.iterative_max_iterations, sol);
    if (outcome == IterativeOutcome::kFailed) return false;
    // Not converged: the LU when affordable, else the last iterate (validity backtracking
    // below still keeps every element valid).
    if (outcome == IterativeOutcome::kNotConverged && a.nonZeros() <= kMaxFallbackNonzeros &&
        !solve_direct()) {
      return false;
    }
  }
  if (!sol.allFinite()) return false;

  // Relaxed step, then validity backtracking toward the previous positions.
  std::vector<Vec2> prev_x(n), prev_uv(n), d(n);
  std::vector<double> step(n, 1.0);
  std::vector<int> halvings(n, 0);
  for (int32_t s = 0; s < n; ++s) {
    const int32_t i = p_.free[s];
    const Vec2 target = coupled ? Vec2(sol(2 * s, 0), sol(2 * s + 1, 0))
                                : Vec2(sol(s, 0), sol(s, 1));
    prev_x[s] = x_[i];
    prev_uv[s] = patch_.uv[i];
    d[s] = o_.relaxation * (target - x_[i]);
    if (d[s].squaredNorm() == 0.0) {
      step[s] = 0.0;
      continue;
    }
    x_[i] = prev_x[s] + d[s];
    patch_.uv[i] = ToUv(x_[i]);
  }
  std::vector<int32_t> check = p_.active_elements;
  std::vector<int32_t> bad, changed;
  while (!check.empty()) {
    bad.clear();
    for (int32_t e : check) {
      if (was_valid_[e] && !Valid(e)) bad.push_back(e);
    }
    if (bad.empty()) break;
    ++stamp_value_;
    changed.clear();
    for (int32_t e : bad) {
      const auto& el = patch_.elements[e];
      for (int c = 0; c < (el[3] < 0 ? 3 : 4); ++c) {
        const int32_t s = p_.slot[el[c]];
        if (s < 0 || step[s] == 0.0 || node_stamp_[el[c]] == stamp_value_) continue;
        node_stamp_[el[c]] = stamp_value_;
        changed.push_back(el[c]);
        if (++halvings[s] > o_.max_step_halvings) {
          step[s] = 0.0;
          x_[el[c]] = prev_x[s];
          patch_.uv[el[c]] = prev_uv[s];
        } else {
          step[s] *= 0.5;
          x_[el[c]] = prev_x[s] + step[s] * d[s];
          patch_.uv[el[c]] = ToUv(x_[el[c]]);
        }
      }
    }
    // A bad element whose nodes are all back at their previous positions can only be an
    // inconsistent extra validity callback; stop rather than loop.
    if (changed.empty()) break;
    ++stamp_value_;
    check.clear();
    for (int32_t i : changed) {
      for (int32_t j = p_.ne_offset[i]; j < p_.ne_offset[i + 1]; ++j) {
        const int32_t e = p_.ne_elements[j];
        if (stamp_[e] != stamp_value_) {
          stamp_[e] = stamp_value_;
          check.push_back(e);
        }
      }
    }
  }
  for (int32_t s = 0; s < n; ++s) {
    const int32_t i = p_.free[s];
    if (d[s].squaredNorm() == 0.0) continue;
    if (step[s] == 0.0) {
      ++r.rejected_moves;
    } else if (halvings[s] > 0) {
      ++r.shortened_moves;
    }
    const double move = (patch_.uv[i] - prev_uv[s]).norm();
    max_move = std::max(max_move, move);
    max_rel = std::max(max_rel, move / p_.local_size[i]);
  }
  for (int32_t e : p_.active_elements) {
    if (!was_valid_[e] && Valid(e)) was_valid_[e] = 1;
  }
  return true;
}

}  // namespace

std::string_view FaceSmoothStopName(FaceSmoothStop stop) {
  switch (stop) {
    case FaceSmoothStop::kConverged:
      return "converged";
    case FaceSmoothStop::kMaxIterations:
      return "max_iterations";
    case FaceSmoothStop::kNoFreeNodes:
      return "no_free_nodes";
    case FaceSmoothStop::kCancelled:
      return "cancelled";
    case FaceSmoothStop::kSolverFailed:
      return "solver_failed";
  }
  return "unknown";
}

bool IsElementValidInUv(std::span<const Vec2> uv, const std::array<int32_t, 4>& element) {
  return IsElementValidInUv(uv, element, {});
}

bool IsElementValidInUv(std::span<const Vec2> uv, const std::array<int32_t, 4>& element,
                        std::span<const uint8_t> fixed) {
  const auto all_fixed = [&](int32_t a, int32_t b, int32_t c) {
    return !fixed.empty() && fixed[a] != 0 && fixed[b] != 0 && fixed[c] != 0;
  };
  if (element[3] < 0) {
    return all_fixed(element[0], element[1], element[2]) ||
           Cross(uv[element[1]] - uv[element[0]], uv[element[2]] - uv[element[0]]) > 0.0;
  }
  for (int c = 0; c < 4; ++c) {
    const int32_t o = element[c], next = element[(c + 1) % 4], prev = element[(c + 3) % 4];
    if (all_fixed(prev, o, next)) continue;
    if (!(Cross(uv[next] - uv[o], uv[prev] - uv[o]) > 0.0)) return false;
  }
  return true;
}

absl::StatusOr<FaceSmoothResult> SmoothFace(FacePatch& patch, const FaceSmoothOptions& options,
                                            const ElementValidityFn& extra_validity,
                                            const CancellationToken* cancel) {
  if (absl::Status s = ValidateInput(patch, options); !s.ok()) return s;
  absl::StatusOr<Prepared> prep = Prepare(patch, options);
  if (!prep.ok()) return prep.status();

  FaceSmoothResult result;
  result.free_nodes = static_cast<int>(prep->free.size());
  result.stencil_topologies = prep->topologies;
  if (prep->free.empty()) {
    result.stop = FaceSmoothStop::kNoFreeNodes;
    return result;
  }
  std::vector<Vec2> initial(prep->free.size());
  for (size_t s = 0; s < prep->free.size(); ++s) initial[s] = patch.uv[prep->free[s]];

  FaceSmoothRun run(patch, options, *prep, extra_validity);
  result.stop = FaceSmoothStop::kMaxIterations;
  for (int it = 0; it < options.picard_iterations; ++it) {
    if (IsCancelled(cancel)) {
      result.stop = FaceSmoothStop::kCancelled;
      break;
    }
    double max_move = 0.0, max_rel = 0.0;
    if (options.scheme == FaceSmoothScheme::kLocalGaussSeidel) {
      run.SweepLocal(result, max_move, max_rel);
    } else if (!run.SolveGlobal(result, max_move, max_rel)) {
      result.stop = FaceSmoothStop::kSolverFailed;
      break;
    }
    result.iterations = it + 1;
    result.max_move = max_move;
    result.max_move_rel = max_rel;
    if (max_rel < options.tolerance) {
      result.stop = FaceSmoothStop::kConverged;
      break;
    }
  }
  for (size_t s = 0; s < prep->free.size(); ++s) {
    if (patch.uv[prep->free[s]] != initial[s]) ++result.moved_nodes;
  }
  return result;
}

}  // namespace shellsmooth
