// The edge stage's setup and its per-call driver (core/smooth/edge_smoother.h): the slots of
// the chains with their Laplacian neighbours and α (Create), the fixed flags and tangents of a
// call, the dispatch to the local or global scheme, and the chain results.
#include "core/smooth/edge_smoother.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>
#include <utility>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "core/common/status_macros.h"
#include "core/smooth/edge_smoother_pass.h"

namespace shellsmooth {
namespace {

bool IsFinite(const Vec3& v) { return v.allFinite(); }

std::string NodeName(int32_t chain, int32_t position, int32_t node) {
  return absl::StrCat("chain ", chain, " position ", position, " (mesh node ", node, ")");
}

absl::Status CheckOptions(const EdgeSmoothOptions& options) {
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
    return absl::InvalidArgumentError(
        absl::StrCat("edge smoothing: face_follow must be in [0, 1), got ", options.face_follow));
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
  return absl::OkStatus();
}

// The element-edge adjacency in CSR over n nodes: offsets start at 0, end at #indices, never
// decrease; every neighbour is another node in range.
absl::Status CheckAdjacency(const NodeAdjacency& adjacency, size_t n, int32_t num_nodes) {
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
        return absl::InvalidArgumentError(
            absl::StrCat("edge smoothing: adjacency of node ", i, " lists invalid neighbour ", j));
      }
    }
  }
  return absl::OkStatus();
}

// Drops the repeated end node of closed chains; every chain has ≥ 2 nodes, all in range;
// occurrences[i] += the number of chain slots of node i.
absl::Status CheckChains(std::vector<EdgeChain>& chains, int32_t num_nodes,
                         std::vector<int32_t>& occurrences) {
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
  return absl::OkStatus();
}

}  // namespace

absl::StatusOr<EdgeSmoother> EdgeSmoother::Create(std::vector<EdgeChain> chains,
                                                  NodeAdjacency adjacency, int32_t num_nodes,
                                                  std::span<const Vec3> initial_xyz,
                                                  std::span<const uint8_t> locked,
                                                  EdgeSmoothOptions options) {
  RETURN_IF_ERROR(CheckOptions(options));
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
    RETURN_IF_ERROR(CheckAdjacency(adjacency, n, num_nodes));
    smoother.adj_offset_.assign(adjacency.offsets.begin(), adjacency.offsets.end());
    smoother.adj_index_.assign(adjacency.indices.begin(), adjacency.indices.end());
  } else if (opt.neighbours == EdgeNeighbours::kAllElementEdges) {
    return absl::InvalidArgumentError(
        "edge smoothing: neighbours = kAllElementEdges needs the element-edge adjacency");
  }

  // Chains and slots.
  std::vector<int32_t> occurrences(n, 0);
  RETURN_IF_ERROR(CheckChains(chains, num_nodes, occurrences));
  // h_i of kCappedInverseSquare.
  const std::vector<double> chain_spacing = opt.weights == EdgeWeights::kCappedInverseSquare
                                                ? MeanChainEdgeLengths(chains, initial_xyz)
                                                : std::vector<double>(n, 0.0);
  smoother.chains_ = std::move(chains);
  smoother.chain_offset_.push_back(0);
  smoother.nbr_offset_.push_back(0);  // CSR over slots; AddChainSlots appends each slot's end
  for (size_t c = 0; c < smoother.chains_.size(); ++c) {
    RETURN_IF_ERROR(smoother.AddChainSlots(c, initial_xyz, locked, occurrences, chain_spacing));
    smoother.chain_offset_.push_back(static_cast<int32_t>(smoother.slot_node_.size()));
  }

  // Symmetry of the Laplacian's neighbour relation (decides CG vs BiCGSTAB).
  if (opt.neighbours == EdgeNeighbours::kAllElementEdges) {
    for (size_t i = 0; i < n && smoother.laplacian_symmetric_; ++i) {
      for (int32_t k = smoother.adj_offset_[i]; k < smoother.adj_offset_[i + 1]; ++k) {
        if (!smoother.Adjacent(smoother.adj_index_[static_cast<size_t>(k)],
                               static_cast<int32_t>(i))) {
          smoother.laplacian_symmetric_ = false;
          break;
        }
      }
    }
  }
  return smoother;
}

bool EdgeSmoother::Adjacent(int32_t a, int32_t b) const {
  const auto begin = adj_index_.begin() + adj_offset_[static_cast<size_t>(a)];
  const auto end = adj_index_.begin() + adj_offset_[static_cast<size_t>(a) + 1];
  return std::find(begin, end, b) != end;
}

namespace {

// α of the neighbour pair (node, j) from their initial positions (docs/algorithms.md §3.1).
// Errors name slot k of chain c.
absl::StatusOr<double> AlphaOf(const EdgeSmoothOptions& opt, size_t c, size_t k, int32_t node,
                               int32_t j, std::span<const Vec3> initial_xyz,
                               const std::vector<double>& chain_spacing) {
  const Vec3& xi = initial_xyz[static_cast<size_t>(node)];
  const Vec3& xj = initial_xyz[static_cast<size_t>(j)];
  if (!IsFinite(xi) || !IsFinite(xj)) {
    return absl::InvalidArgumentError(absl::StrCat(
        "edge smoothing: non-finite initial position at ",
        NodeName(static_cast<int32_t>(c), static_cast<int32_t>(k), node), " or its neighbour ", j));
  }
  double alpha = 1.0;
  if (opt.weights == EdgeWeights::kInverseInitialLengthSquared) {
    const double l2 = (xj - xi).squaredNorm();
    if (!(l2 > 0.0) || !std::isfinite(1.0 / l2)) {
      return absl::InvalidArgumentError(absl::StrCat(
          "edge smoothing: ", NodeName(static_cast<int32_t>(c), static_cast<int32_t>(k), node),
          " coincides with its neighbour node ", j,
          " in the initial positions (alpha = 1/length^2 undefined)"));
    }
    alpha = 1.0 / l2;
  }
  if (opt.weights == EdgeWeights::kCappedInverseSquare) {
    // Symmetric for two chain nodes (h_i h_j); a face node j uses h_i.
    const double hi = chain_spacing[static_cast<size_t>(node)];
    const double hj =
        chain_spacing[static_cast<size_t>(j)] > 0.0 ? chain_spacing[static_cast<size_t>(j)] : hi;
    const double reach2 = opt.capped_length_ratio * opt.capped_length_ratio * hi * hj;
    const double l2 = (xj - xi).squaredNorm();
    alpha = l2 > reach2 ? reach2 / l2 : 1.0;
  }
  return alpha;
}

}  // namespace

absl::Status EdgeSmoother::AddChainSlots(size_t c, std::span<const Vec3> initial_xyz,
                                         std::span<const uint8_t> locked,
                                         const std::vector<int32_t>& occurrences,
                                         const std::vector<double>& chain_spacing) {
  const EdgeSmoothOptions& opt = options_;
  const EdgeChain& chain = chains_[c];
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
        !Adjacent(node, next)) {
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
    slot_node_.push_back(node);
    slot_prev_.push_back(prev);
    slot_next_.push_back(next);
    slot_static_fixed_.push_back(fixed);
    // Laplacian neighbours with α (only for slots that can be free).
    std::vector<int32_t> nbrs;
    if (fixed == 0) {
      if (opt.neighbours == EdgeNeighbours::kChainOnly) {
        nbrs.push_back(prev);
        if (next != prev) nbrs.push_back(next);
      } else {
        nbrs.assign(adj_index_.begin() + adj_offset_[static_cast<size_t>(node)],
                    adj_index_.begin() + adj_offset_[static_cast<size_t>(node) + 1]);
      }
    }
    for (int32_t j : nbrs) {
      ASSIGN_OR_RETURN(const double alpha, AlphaOf(opt, c, k, node, j, initial_xyz, chain_spacing));
      nbr_node_.push_back(j);
      nbr_alpha_.push_back(alpha);
      nbr_diag_.push_back(
          occurrences[static_cast<size_t>(j)] > 0 ? alpha : (1.0 - opt.face_follow) * alpha);
    }
    nbr_offset_.push_back(static_cast<int32_t>(nbr_node_.size()));
  }
  return absl::OkStatus();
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
  EdgeSmoothResult result;
  Pass pass;
  pass.xyz = xyz;
  pass.stats = &result.stats;
  pass.phase_start = std::chrono::steady_clock::now();
  RETURN_IF_ERROR(PrepareSlots(pass, active_chains));
  result.stats.free_nodes = static_cast<int32_t>(pass.free_slots.size());
  pass.work.assign(xyz.begin(), xyz.end());
  pass.checks = opt.min_edge_length > 0.0 || static_cast<bool>(opt.validity);
  pass.shortened.assign(num_slots, 0);
  pass.refused.assign(num_slots, 0);
  if (opt.scheme == EdgeSmoothScheme::kLocalGaussSeidel) {
    result.stats.t_setup_s = SecondsSince(pass.phase_start);
    pass.phase_start = std::chrono::steady_clock::now();
    GaussSeidel(pass);
    result.stats.t_solve_s = SecondsSince(pass.phase_start);
  } else if (!pass.free_slots.empty()) {
    // Global null-space system (docs/algorithms.md §3.3), one unknown per free slot.
    RETURN_IF_ERROR(SolveGlobal(pass));
  }
  CollectResult(pass, result);
  return result;
}

// Fixed flags and tangents from the current positions (docs/algorithms.md §3.4).
absl::Status EdgeSmoother::PrepareSlots(Pass& pass, std::span<const uint8_t> active_chains) const {
  const std::span<const Vec3> xyz = pass.xyz;
  EdgeSmoothStats& stats = *pass.stats;
  const size_t num_slots = slot_node_.size();
  const double cos_theta_max = std::cos(options_.theta_max_deg * std::numbers::pi / 180.0);
  pass.slot_fixed.assign(num_slots, 1);
  pass.tangent.assign(num_slots, Vec3::Zero());
  pass.free_slots.clear();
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
      pass.slot_fixed[si] = 0;
      pass.tangent[si] = chord / lc;
      pass.free_slots.push_back(s);
    }
  }
  return absl::OkStatus();
}

void EdgeSmoother::CollectResult(const Pass& pass, EdgeSmoothResult& result) const {
  const std::span<const Vec3> xyz = pass.xyz;
  EdgeSmoothStats& stats = result.stats;
  for (size_t s = 0; s < slot_node_.size(); ++s) {
    stats.shortened_moves += pass.shortened[s];
    stats.refused_moves += pass.refused[s];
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
      const Vec3& x = pass.slot_fixed[s] ? xyz[node] : pass.work[node];
      out.xyz.push_back(x);
      out.fixed.push_back(pass.slot_fixed[s]);
      const double move = (x - xyz[node]).norm();
      out.max_move = std::max(out.max_move, move);
      if (move > 0.0) {
        double sum = 0.0;
        int count = 0;
        ForEachCheckNeighbour(s, [&](int32_t j) {
          sum += (xyz[static_cast<size_t>(j)] - xyz[node]).norm();
          ++count;
        });
        if (count > 0 && sum > 0.0) {
          out.max_move_rel = std::max(out.max_move_rel, move * count / sum);
        }
      }
    }
  }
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
