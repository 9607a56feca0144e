#include "core/smooth/edge_smoother.h"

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
#include <cmath>
#include <deque>
#include <limits>
#include <numbers>
#include <string>
#include <utility>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "core/common/status_macros.h"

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

double SecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

bool IsFinite(const Vec3& v) { return v.allFinite(); }

std::string NodeName(int32_t chain, int32_t position, int32_t node) {
  return absl::StrCat("chain ", chain, " position ", position, " (mesh node ", node, ")");
}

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

absl::StatusOr<EdgeSmoother> EdgeSmoother::Create(std::vector<EdgeChain> chains,
                                                  NodeAdjacency adjacency, int32_t num_nodes,
                                                  std::span<const Vec3> initial_xyz,
                                                  std::span<const uint8_t> locked,
                                                  EdgeSmoothOptions options) {
  // Options.
  if (!(options.beta >= 0.0) || !std::isfinite(options.beta)) {
    return absl::InvalidArgumentError(
        absl::StrCat("edge smoothing: beta must be finite and >= 0, got ", options.beta));
  }
  if (!(options.theta_max_deg >= 0.0 && options.theta_max_deg <= 180.0)) {
    return absl::InvalidArgumentError(absl::StrCat(
        "edge smoothing: theta_max_deg must be in [0, 180], got ", options.theta_max_deg));
  }
  if (options.gauss_seidel_sweeps < 1) {
    return absl::InvalidArgumentError(absl::StrCat(
        "edge smoothing: gauss_seidel_sweeps must be >= 1, got ", options.gauss_seidel_sweeps));
  }
  if (!(options.gauss_seidel_rel_tolerance >= 0.0) ||
      !std::isfinite(options.gauss_seidel_rel_tolerance)) {
    return absl::InvalidArgumentError(
        "edge smoothing: gauss_seidel_rel_tolerance must be finite and >= 0");
  }
  if (!(options.min_edge_length >= 0.0) || !std::isfinite(options.min_edge_length)) {
    return absl::InvalidArgumentError(absl::StrCat(
        "edge smoothing: min_edge_length must be finite and >= 0, got ", options.min_edge_length));
  }
  if (!(options.gauss_seidel_relaxation > 0.0 && options.gauss_seidel_relaxation < 2.0)) {
    return absl::InvalidArgumentError(
        absl::StrCat("edge smoothing: gauss_seidel_relaxation must be in (0, 2), got ",
                     options.gauss_seidel_relaxation));
  }
  if (!(options.face_follow >= 0.0 && options.face_follow < 1.0)) {
    return absl::InvalidArgumentError(absl::StrCat(
        "edge smoothing: face_follow must be in [0, 1), got ", options.face_follow));
  }
  if (!(options.capped_length_ratio > 0.0) || !std::isfinite(options.capped_length_ratio)) {
    return absl::InvalidArgumentError(
        absl::StrCat("edge smoothing: capped_length_ratio must be finite and > 0, got ",
                     options.capped_length_ratio));
  }
  if (options.max_step_halvings < 0 || options.max_step_halvings > 60) {
    return absl::InvalidArgumentError(absl::StrCat(
        "edge smoothing: max_step_halvings must be in [0, 60], got ", options.max_step_halvings));
  }
  if (!(options.iterative_tolerance > 0.0) || options.iterative_max_iterations < 1) {
    return absl::InvalidArgumentError(
        "edge smoothing: iterative_tolerance must be > 0 and iterative_max_iterations >= 1");
  }
  if (num_nodes < 0) {
    return absl::InvalidArgumentError("edge smoothing: negative node count");
  }
  const size_t n = static_cast<size_t>(num_nodes);
  if (initial_xyz.size() != n) {
    return absl::InvalidArgumentError(absl::StrCat("edge smoothing: ", initial_xyz.size(),
                                                   " initial positions for ", num_nodes, " nodes"));
  }
  if (!locked.empty() && locked.size() != n) {
    return absl::InvalidArgumentError(
        absl::StrCat("edge smoothing: ", locked.size(), " locked flags for ", num_nodes, " nodes"));
  }

  EdgeSmoother smoother;
  smoother.num_nodes_ = num_nodes;
  smoother.options_ = std::move(options);
  const EdgeSmoothOptions& opt = smoother.options_;

  // Adjacency (CSR).
  const bool have_adjacency = !adjacency.offsets.empty() || !adjacency.indices.empty();
  if (have_adjacency) {
    if (adjacency.offsets.size() != n + 1) {
      return absl::InvalidArgumentError(absl::StrCat("edge smoothing: adjacency has ",
                                                     adjacency.offsets.size(),
                                                     " offsets, expected #nodes+1 = ", n + 1));
    }
    if (adjacency.offsets[0] != 0 ||
        static_cast<size_t>(adjacency.offsets[n]) != adjacency.indices.size()) {
      return absl::InvalidArgumentError(
          "edge smoothing: adjacency offsets must start at 0 and end at #indices");
    }
    for (size_t i = 0; i < n; ++i) {
      if (adjacency.offsets[i + 1] < adjacency.offsets[i]) {
        return absl::InvalidArgumentError(
            absl::StrCat("edge smoothing: adjacency offsets decrease at node ", i));
      }
      for (int32_t k = adjacency.offsets[i]; k < adjacency.offsets[i + 1]; ++k) {
        const int32_t j = adjacency.indices[static_cast<size_t>(k)];
        if (j < 0 || j >= num_nodes || static_cast<size_t>(j) == i) {
          return absl::InvalidArgumentError(absl::StrCat("edge smoothing: adjacency of node ", i,
                                                         " lists invalid neighbour ", j));
        }
      }
    }
    smoother.adj_offset_.assign(adjacency.offsets.begin(), adjacency.offsets.end());
    smoother.adj_index_.assign(adjacency.indices.begin(), adjacency.indices.end());
  } else if (opt.neighbours == EdgeNeighbours::kAllElementEdges) {
    return absl::InvalidArgumentError(
        "edge smoothing: neighbours = kAllElementEdges needs the element-edge adjacency");
  }
  auto adjacent = [&smoother](int32_t a, int32_t b) {
    const auto begin = smoother.adj_index_.begin() + smoother.adj_offset_[static_cast<size_t>(a)];
    const auto end = smoother.adj_index_.begin() + smoother.adj_offset_[static_cast<size_t>(a) + 1];
    return std::find(begin, end, b) != end;
  };

  // Chains and slots.
  std::vector<int32_t> occurrences(n, 0);
  for (size_t c = 0; c < chains.size(); ++c) {
    EdgeChain& chain = chains[c];
    if (chain.closed && chain.nodes.size() >= 2 && chain.nodes.front() == chain.nodes.back()) {
      chain.nodes.pop_back();
    }
    if (chain.nodes.size() < 2) {
      return absl::InvalidArgumentError(
          absl::StrCat("edge smoothing: chain ", c, " has fewer than 2 nodes"));
    }
    for (size_t k = 0; k < chain.nodes.size(); ++k) {
      const int32_t node = chain.nodes[k];
      if (node < 0 || node >= num_nodes) {
        return absl::InvalidArgumentError(absl::StrCat("edge smoothing: chain ", c, " position ", k,
                                                       " refers to node ", node, " (have ",
                                                       num_nodes, " nodes)"));
      }
      ++occurrences[static_cast<size_t>(node)];
    }
  }
  // h_i of kCappedInverseSquare.
  const std::vector<double> chain_spacing = opt.weights == EdgeWeights::kCappedInverseSquare
                                                ? MeanChainEdgeLengths(chains, initial_xyz)
                                                : std::vector<double>(n, 0.0);
  smoother.chain_offset_.push_back(0);
  for (size_t c = 0; c < chains.size(); ++c) {
    const EdgeChain& chain = chains[c];
    const size_t m = chain.nodes.size();
    for (size_t k = 0; k < m; ++k) {
      const int32_t node = chain.nodes[k];
      int32_t prev = -1;
      int32_t next = -1;
      if (k > 0) prev = chain.nodes[k - 1];
      if (k + 1 < m) next = chain.nodes[k + 1];
      if (chain.closed) {
        if (k == 0) prev = chain.nodes[m - 1];
        if (k + 1 == m) next = chain.nodes[0];
      }
      if (opt.neighbours == EdgeNeighbours::kAllElementEdges && next >= 0 && next != node &&
          !adjacent(node, next)) {
        return absl::InvalidArgumentError(absl::StrCat(
            "edge smoothing: ", NodeName(static_cast<int32_t>(c), static_cast<int32_t>(k), node),
            " and the next chain node ", next, " are not joined by an element edge"));
      }
      uint8_t fixed = 0;
      if (prev < 0 || next < 0) fixed = 1;
      if (fixed == 0 && ((!locked.empty() && locked[static_cast<size_t>(node)] != 0) ||
                         occurrences[static_cast<size_t>(node)] > 1)) {
        fixed = 2;
      }
      smoother.slot_node_.push_back(node);
      smoother.slot_prev_.push_back(prev);
      smoother.slot_next_.push_back(next);
      smoother.slot_static_fixed_.push_back(fixed);
      // Laplacian neighbours with α (only for slots that can be free).
      std::vector<int32_t> nbrs;
      if (fixed == 0) {
        if (opt.neighbours == EdgeNeighbours::kChainOnly) {
          nbrs.push_back(prev);
          if (next != prev) nbrs.push_back(next);
        } else {
          nbrs.assign(
              smoother.adj_index_.begin() + smoother.adj_offset_[static_cast<size_t>(node)],
              smoother.adj_index_.begin() + smoother.adj_offset_[static_cast<size_t>(node) + 1]);
        }
      }
      for (int32_t j : nbrs) {
        const Vec3& xi = initial_xyz[static_cast<size_t>(node)];
        const Vec3& xj = initial_xyz[static_cast<size_t>(j)];
        if (!IsFinite(xi) || !IsFinite(xj)) {
          return absl::InvalidArgumentError(
              absl::StrCat("edge smoothing: non-finite initial position at ",
                           NodeName(static_cast<int32_t>(c), static_cast<int32_t>(k), node),
                           " or its neighbour ", j));
        }
        double alpha = 1.0;
        if (opt.weights == EdgeWeights::kInverseInitialLengthSquared) {
          const double l2 = (xj - xi).squaredNorm();
          if (!(l2 > 0.0) || !std::isfinite(1.0 / l2)) {
            return absl::InvalidArgumentError(
                absl::StrCat("edge smoothing: ",
                             NodeName(static_cast<int32_t>(c), static_cast<int32_t>(k), node),
                             " coincides with its neighbour node ", j,
                             " in the initial positions (alpha = 1/length^2 undefined)"));
          }
          alpha = 1.0 / l2;
        }
        if (opt.weights == EdgeWeights::kCappedInverseSquare) {
          // Symmetric for two chain nodes (h_i h_j); a face node j uses h_i.
          const double hi = chain_spacing[static_cast<size_t>(node)];
          const double hj = chain_spacing[static_cast<size_t>(j)] > 0.0
                                ? chain_spacing[static_cast<size_t>(j)]
                                : hi;
          const double reach2 = opt.capped_length_ratio * opt.capped_length_ratio * hi * hj;
          const double l2 = (xj - xi).squaredNorm();
          alpha = l2 > reach2 ? reach2 / l2 : 1.0;
        }
        smoother.nbr_node_.push_back(j);
        smoother.nbr_alpha_.push_back(alpha);
        smoother.nbr_diag_.push_back(occurrences[static_cast<size_t>(j)] > 0
                                         ? alpha
                                         : (1.0 - opt.face_follow) * alpha);
      }
      smoother.nbr_offset_.push_back(static_cast<int32_t>(smoother.nbr_node_.size()));
    }
    smoother.chain_offset_.push_back(static_cast<int32_t>(smoother.slot_node_.size()));
  }
  // nbr_offset_ as CSR: prepend 0.
  smoother.nbr_offset_.insert(smoother.nbr_offset_.begin(), 0);

  // Symmetry of the Laplacian's neighbour relation (decides CG vs BiCGSTAB).
  if (opt.neighbours == EdgeNeighbours::kAllElementEdges) {
    for (size_t i = 0; i < n && smoother.laplacian_symmetric_; ++i) {
      for (int32_t k = smoother.adj_offset_[i]; k < smoother.adj_offset_[i + 1]; ++k) {
        if (!adjacent(smoother.adj_index_[static_cast<size_t>(k)], static_cast<int32_t>(i))) {
          smoother.laplacian_symmetric_ = false;
          break;
        }
      }
    }
  }
  smoother.chains_ = std::move(chains);
  return smoother;
}

absl::StatusOr<EdgeSmoothResult> EdgeSmoother::Smooth(std::span<const Vec3> xyz,
                                                      std::span<const uint8_t> active_chains) {
  const size_t n = static_cast<size_t>(num_nodes_);
  if (xyz.size() != n) {
    return absl::InvalidArgumentError(
        absl::StrCat("edge smoothing: ", xyz.size(), " positions for ", num_nodes_, " nodes"));
  }
  if (!active_chains.empty() && active_chains.size() != chains_.size()) {
    return absl::InvalidArgumentError(absl::StrCat("edge smoothing: ", active_chains.size(),
                                                   " activity flags for ", chains_.size(),
                                                   " chains"));
  }
  const EdgeSmoothOptions& opt = options_;
  const size_t num_slots = slot_node_.size();
  auto phase_start = std::chrono::steady_clock::now();
  EdgeSmoothResult result;
  EdgeSmoothStats& stats = result.stats;

  // Fixed flags and tangents from the current positions (docs/algorithms.md §3.4).
  const double cos_theta_max = std::cos(opt.theta_max_deg * std::numbers::pi / 180.0);
  std::vector<uint8_t> slot_fixed(num_slots, 1);
  std::vector<Vec3> tangent(num_slots, Vec3::Zero());
  std::vector<int32_t> free_slots;
  for (size_t c = 0; c < chains_.size(); ++c) {
    const bool active = active_chains.empty() || active_chains[c] != 0;
    for (int32_t s = chain_offset_[c]; s < chain_offset_[c + 1]; ++s) {
      const size_t si = static_cast<size_t>(s);
      const int32_t node = slot_node_[si];
      const Vec3& x = xyz[static_cast<size_t>(node)];
      if (!IsFinite(x)) {
        return absl::InvalidArgumentError(
            absl::StrCat("edge smoothing: non-finite position of ",
                         NodeName(static_cast<int32_t>(c), s - chain_offset_[c], node)));
      }
      if (slot_static_fixed_[si] == 1) {
        ++stats.fixed_end;
        continue;
      }
      if (slot_static_fixed_[si] == 2 || !active) {
        ++stats.fixed_caller;
        continue;
      }
      for (int32_t k = nbr_offset_[si]; k < nbr_offset_[si + 1]; ++k) {
        const int32_t j = nbr_node_[static_cast<size_t>(k)];
        if (!IsFinite(xyz[static_cast<size_t>(j)])) {
          return absl::InvalidArgumentError(
              absl::StrCat("edge smoothing: non-finite position of node ", j, ", neighbour of ",
                           NodeName(static_cast<int32_t>(c), s - chain_offset_[c], node)));
        }
      }
      const Vec3& p = xyz[static_cast<size_t>(slot_prev_[si])];
      const Vec3& q = xyz[static_cast<size_t>(slot_next_[si])];
      if (!IsFinite(p) || !IsFinite(q)) {
        return absl::InvalidArgumentError(
            absl::StrCat("edge smoothing: non-finite position of a chain neighbour of ",
                         NodeName(static_cast<int32_t>(c), s - chain_offset_[c], node)));
      }
      const Vec3 a = p - x;
      const Vec3 b = q - x;
      const Vec3 chord = q - p;
      const double la = a.norm();
      const double lb = b.norm();
      const double lc = chord.norm();
      if (!(la > 0.0) || !(lb > 0.0) || !(lc > 1e-12 * (la + lb))) {
        ++stats.fixed_tangent;
        continue;
      }
      // θ < θ_max  <=>  cos θ > cos θ_max.
      const double cos_theta = a.dot(b) / (la * lb);
      if (cos_theta > cos_theta_max) {
        ++stats.fixed_angle;
        continue;
      }
      slot_fixed[si] = 0;
      tangent[si] = chord / lc;
      free_slots.push_back(s);
    }
  }
  stats.free_nodes = static_cast<int32_t>(free_slots.size());

  std::vector<Vec3> work(xyz.begin(), xyz.end());
  const bool checks = opt.min_edge_length > 0.0 || static_cast<bool>(opt.validity);

  // Element-edge neighbours used by the checks: the adjacency if given, else the chain.
  auto for_each_check_nbr = [this](size_t slot, auto&& fn) {
    const int32_t node = slot_node_[slot];
    if (!adj_offset_.empty()) {
      for (int32_t k = adj_offset_[static_cast<size_t>(node)];
           k < adj_offset_[static_cast<size_t>(node) + 1]; ++k) {
        fn(adj_index_[static_cast<size_t>(k)]);
      }
    } else {
      fn(slot_prev_[slot]);
      if (slot_next_[slot] != slot_prev_[slot]) fn(slot_next_[slot]);
    }
  };
  // Is `candidate` acceptable for the node of `slot`, with the other nodes at `work`? `ref`
  // gives the state the move starts from (for "does this shorten the edge").
  auto acceptable = [&](size_t slot, const Vec3& candidate, std::span<const Vec3> ref) {
    const int32_t node = slot_node_[slot];
    if (opt.min_edge_length > 0.0) {
      bool ok = true;
      for_each_check_nbr(slot, [&](int32_t j) {
        const double l_new = (work[static_cast<size_t>(j)] - candidate).norm();
        if (l_new < opt.min_edge_length) {
          const double l_old =
              (ref[static_cast<size_t>(j)] - ref[static_cast<size_t>(node)]).norm();
          if (l_new < l_old) ok = false;
        }
      });
      if (!ok) return false;
    }
    if (opt.validity) return opt.validity(node, candidate, std::span<const Vec3>(work));
    return true;
  };

  std::vector<uint8_t> shortened(num_slots, 0);
  std::vector<uint8_t> refused(num_slots, 0);

  if (opt.scheme == EdgeSmoothScheme::kLocalGaussSeidel) {
    stats.t_setup_s = SecondsSince(phase_start);
    phase_start = std::chrono::steady_clock::now();
    std::vector<double> h(num_slots, 0.0);
    if (opt.gauss_seidel_rel_tolerance > 0.0) {
      for (int32_t s : free_slots) {
        const size_t si = static_cast<size_t>(s);
        const Vec3& x0 = xyz[static_cast<size_t>(slot_node_[si])];
        double hmin = std::numeric_limits<double>::infinity();
        for (int32_t k = nbr_offset_[si]; k < nbr_offset_[si + 1]; ++k) {
          hmin = std::min(
              hmin, (xyz[static_cast<size_t>(nbr_node_[static_cast<size_t>(k)])] - x0).norm());
        }
        h[si] = hmin;
      }
    }
    for (int sweep = 0; sweep < opt.gauss_seidel_sweeps; ++sweep) {
      ++stats.gauss_seidel_sweeps;
      double max_rel = 0.0;
      for (int32_t s : free_slots) {
        const size_t si = static_cast<size_t>(s);
        const size_t node = static_cast<size_t>(slot_node_[si]);
        const Vec3& x0 = xyz[node];
        const Vec3& t = tangent[si];
        double sum_alpha = 0.0;
        double sum_diag = 0.0;
        double num = 0.0;
        for (int32_t k = nbr_offset_[si]; k < nbr_offset_[si + 1]; ++k) {
          const double alpha = nbr_alpha_[static_cast<size_t>(k)];
          sum_alpha += alpha;
          sum_diag += nbr_diag_[static_cast<size_t>(k)];
          num += alpha * t.dot(work[static_cast<size_t>(nbr_node_[static_cast<size_t>(k)])] - x0);
        }
        const double step_s = num / (sum_diag + opt.beta * sum_alpha);
        const Vec3 step = opt.gauss_seidel_relaxation * (x0 + step_s * t - work[node]);
        if (step.squaredNorm() == 0.0) continue;
        double factor = 1.0;
        bool accepted = !checks || acceptable(si, work[node] + step, std::span<const Vec3>(work));
        for (int halving = 0; !accepted && halving < opt.max_step_halvings; ++halving) {
          factor *= 0.5;
          accepted = acceptable(si, work[node] + factor * step, std::span<const Vec3>(work));
        }
        if (!accepted) {
          refused[si] = 1;
          continue;
        }
        if (factor < 1.0) shortened[si] = 1;
        work[node] += factor * step;
        if (h[si] > 0.0) max_rel = std::max(max_rel, factor * step.norm() / h[si]);
      }
      if (opt.gauss_seidel_rel_tolerance > 0.0 && max_rel <= opt.gauss_seidel_rel_tolerance) {
        break;
      }
    }
    stats.t_solve_s = SecondsSince(phase_start);
  } else if (!free_slots.empty()) {
    // Global null-space system (docs/algorithms.md §3.3), one unknown per free slot.
    const int32_t rows = static_cast<int32_t>(free_slots.size());
    std::vector<int32_t> unknown_of_node(n, -1);
    for (int32_t r = 0; r < rows; ++r) {
      unknown_of_node[static_cast<size_t>(
          slot_node_[static_cast<size_t>(free_slots[static_cast<size_t>(r)])])] = r;
    }
    SolverCache& cache = *cache_;
    stats.pattern_reused = cache.free_slots == free_slots && cache.matrix.rows() == rows;
    if (!stats.pattern_reused) {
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
    // Values and right-hand side. Off-diagonal slots are accumulated (+=) so a value is right
    // even if two neighbour entries were to share one slot.
    SpMat& matrix = cache.matrix;
    double* values = matrix.valuePtr();
    std::fill(values, values + matrix.nonZeros(), 0.0);
    Eigen::VectorXd rhs(rows);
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
    stats.nonzeros = matrix.nonZeros();
    stats.t_setup_s = SecondsSince(phase_start);
    phase_start = std::chrono::steady_clock::now();
    Eigen::VectorXd sol;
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
    if (!sol.allFinite()) {
      return absl::InternalError("edge smoothing: the global edge system gave non-finite moves");
    }
    stats.t_solve_s = SecondsSince(phase_start);
    phase_start = std::chrono::steady_clock::now();
    const double rhs_norm = rhs.norm();
    stats.solver_residual = rhs_norm > 0.0 ? (rhs - matrix * sol).norm() / rhs_norm : 0.0;

    // Apply, then backtrack failing nodes towards x_i0 (valid in, valid out).
    std::vector<double> applied(sol.data(), sol.data() + rows);
    auto place = [&](int32_t r) {
      const size_t si = static_cast<size_t>(free_slots[static_cast<size_t>(r)]);
      const size_t node = static_cast<size_t>(slot_node_[si]);
      work[node] = xyz[node] + applied[static_cast<size_t>(r)] * tangent[si];
    };
    for (int32_t r = 0; r < rows; ++r) place(r);
    if (checks) {
      std::vector<int32_t> halvings(static_cast<size_t>(rows), 0);
      std::vector<uint8_t> queued(static_cast<size_t>(rows), 1);
      std::vector<uint8_t> unresolved(static_cast<size_t>(rows), 0);
      std::deque<int32_t> queue;
      for (int32_t r = 0; r < rows; ++r) queue.push_back(r);
      auto push = [&](int32_t r) {
        if (!queued[static_cast<size_t>(r)]) {
          queued[static_cast<size_t>(r)] = 1;
          queue.push_back(r);
        }
      };
      // Halve the move of row r (or put it back at x_i0 after max_step_halvings halvings).
      auto reduce = [&](int32_t r) {
        const size_t ri = static_cast<size_t>(r);
        if (halvings[ri] < opt.max_step_halvings) {
          ++halvings[ri];
          applied[ri] *= 0.5;
        } else {
          applied[ri] = 0.0;
        }
        place(r);
        push(r);
      };
      auto for_each_two_ring = [&](size_t slot, auto&& fn) {
        for_each_check_nbr(slot, [&](int32_t j) {
          fn(j);
          const int32_t u = unknown_of_node[static_cast<size_t>(j)];
          if (!adj_offset_.empty()) {
            for (int32_t k = adj_offset_[static_cast<size_t>(j)];
                 k < adj_offset_[static_cast<size_t>(j) + 1]; ++k) {
              fn(adj_index_[static_cast<size_t>(k)]);
            }
          } else if (u >= 0) {
            const size_t sj = static_cast<size_t>(free_slots[static_cast<size_t>(u)]);
            fn(slot_prev_[sj]);
            fn(slot_next_[sj]);
          }
        });
      };
      while (!queue.empty()) {
        const int32_t r = queue.front();
        queue.pop_front();
        const size_t ri = static_cast<size_t>(r);
        queued[ri] = 0;
        const size_t si = static_cast<size_t>(free_slots[ri]);
        const size_t node = static_cast<size_t>(slot_node_[si]);
        if (acceptable(si, work[node], xyz)) {
          unresolved[ri] = 0;
          continue;
        }
        if (applied[ri] != 0.0) {
          reduce(r);
          continue;
        }
        bool changed = false;
        for_each_two_ring(si, [&](int32_t k) {
          const int32_t u = unknown_of_node[static_cast<size_t>(k)];
          if (u >= 0 && u != r && applied[static_cast<size_t>(u)] != 0.0) {
            reduce(u);
            changed = true;
          }
        });
        if (changed) {
          push(r);
        } else {
          unresolved[ri] = 1;
        }
      }
      for (int32_t r = 0; r < rows; ++r) {
        const size_t ri = static_cast<size_t>(r);
        const size_t si = static_cast<size_t>(free_slots[ri]);
        if (unresolved[ri]) ++stats.unresolved_nodes;
        if (applied[ri] == 0.0 && sol[r] != 0.0) {
          refused[si] = 1;
        } else if (halvings[ri] > 0) {
          shortened[si] = 1;
        }
      }
    }
    stats.t_checks_s = SecondsSince(phase_start);
  }

  for (size_t s = 0; s < num_slots; ++s) {
    stats.shortened_moves += shortened[s];
    stats.refused_moves += refused[s];
  }
  result.chains.resize(chains_.size());
  for (size_t c = 0; c < chains_.size(); ++c) {
    EdgeChainResult& out = result.chains[c];
    const size_t begin = static_cast<size_t>(chain_offset_[c]);
    const size_t end = static_cast<size_t>(chain_offset_[c + 1]);
    out.xyz.reserve(end - begin);
    out.fixed.reserve(end - begin);
    for (size_t s = begin; s < end; ++s) {
      const size_t node = static_cast<size_t>(slot_node_[s]);
      // A node listed in several chains is fixed; report its input position everywhere.
      const Vec3& x = slot_fixed[s] ? xyz[node] : work[node];
      out.xyz.push_back(x);
      out.fixed.push_back(slot_fixed[s]);
      const double move = (x - xyz[node]).norm();
      out.max_move = std::max(out.max_move, move);
      if (move > 0.0) {
        double sum = 0.0;
        int count = 0;
        for_each_check_nbr(s, [&](int32_t j) {
          sum += (xyz[static_cast<size_t>(j)] - xyz[node]).norm();
          ++count;
        });
        if (count > 0 && sum > 0.0) {
          out.max_move_rel = std::max(out.max_move_rel, move * count / sum);
        }
      }
    }
  }
  return result;
}

std::vector<double> MeanChainEdgeLengths(std::span<const EdgeChain> chains,
                                         std::span<const Vec3> xyz) {
  std::vector<double> mean(xyz.size(), 0.0);
  std::vector<int32_t> count(xyz.size(), 0);
  for (const EdgeChain& chain : chains) {
    const size_t m = chain.nodes.size();
    for (size_t k = 0; k + (chain.closed ? 0 : 1) < m; ++k) {
      const auto a = static_cast<size_t>(chain.nodes[k]);
      const auto b = static_cast<size_t>(chain.nodes[(k + 1) % m]);
      const double l = (xyz[b] - xyz[a]).norm();
      mean[a] += l;
      mean[b] += l;
      ++count[a];
      ++count[b];
    }
  }
  for (size_t i = 0; i < mean.size(); ++i) {
    if (count[i] > 0) mean[i] /= count[i];
  }
  return mean;
}

absl::StatusOr<EdgeSmoothResult> SmoothEdgeChains(std::span<const EdgeChain> chains,
                                                  NodeAdjacency adjacency,
                                                  std::span<const Vec3> xyz,
                                                  const EdgeSmoothOptions& options) {
  if (xyz.size() > static_cast<size_t>(std::numeric_limits<int32_t>::max())) {
    return absl::InvalidArgumentError("edge smoothing: too many nodes");
  }
  ASSIGN_OR_RETURN(
      EdgeSmoother smoother,
      EdgeSmoother::Create(std::vector<EdgeChain>(chains.begin(), chains.end()), adjacency,
                           static_cast<int32_t>(xyz.size()), xyz, {}, options));
  return smoother.Smooth(xyz);
}

}  // namespace shellsmooth
