#include "core/smooth/global_smoother.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <mutex>
#include <optional>
#include <utility>

#include "absl/strings/str_cat.h"
#include "core/quality/metrics.h"
#include "core/smooth/edge_smoother.h"
#include "core/smooth/face_smoother.h"
#include "core/smooth/hermite_lift.h"
#include "tbb/parallel_for.h"

namespace shellsmooth {
namespace {

using Clock = std::chrono::steady_clock;

// Largest Hermite lift of an edge node, relative to its shortest element edge.
constexpr double kMaxLiftRel = 0.005;

double Since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

// Static mesh topology used by all stages.
struct MeshTopo {
  std::vector<int32_t> adj_off, adj_idx;  // node → element-edge neighbours (CSR)
  std::vector<int32_t> ne_off, ne_idx;    // node → incident elements (CSR)
  // node → local element size (input): the mean length of its element edges; for a free curve
  // node the mean of its two chain edges instead (Driver::Setup)
  std::vector<double> h;
  std::vector<std::pair<int32_t, int32_t>> elem_patch;  // element → (face, index in patch)
  std::vector<double> elem_min_edge;      // element → shortest edge of the input
};

MeshTopo BuildTopology(const ShellMesh& mesh, const MeshBinding& binding) {
  MeshTopo t;
  const int32_t n = mesh.NumNodes();
  const int32_t ne = mesh.NumElements();
  std::vector<std::vector<int32_t>> adj(static_cast<size_t>(n));
  std::vector<int32_t> count(static_cast<size_t>(n) + 1, 0);
  for (int32_t e = 0; e < ne; ++e) {
    const int k = mesh.NumCorners(e);
    for (int c = 0; c < k; ++c) {
      const int32_t a = mesh.element_nodes[e][c];
      const int32_t b = mesh.element_nodes[e][(c + 1) % k];
      adj[a].push_back(b);
      adj[b].push_back(a);
      ++count[a + 1];
    }
  }
  t.adj_off.assign(static_cast<size_t>(n) + 1, 0);
  t.h.assign(static_cast<size_t>(n), 0.0);
  for (int32_t i = 0; i < n; ++i) {
    auto& v = adj[i];
    double sum = 0.0;
    for (int32_t j : v) sum += (mesh.xyz[j] - mesh.xyz[i]).norm();
    if (!v.empty()) t.h[i] = sum / static_cast<double>(v.size());
    std::sort(v.begin(), v.end());
    v.erase(std::unique(v.begin(), v.end()), v.end());
    t.adj_off[i + 1] = t.adj_off[i] + static_cast<int32_t>(v.size());
  }
  t.adj_idx.reserve(static_cast<size_t>(t.adj_off[n]));
  for (int32_t i = 0; i < n; ++i) t.adj_idx.insert(t.adj_idx.end(), adj[i].begin(), adj[i].end());

  for (int32_t i = 0; i < n; ++i) count[i + 1] += count[i];
  t.ne_off = count;
  t.ne_idx.assign(static_cast<size_t>(count[n]), 0);
  std::vector<int32_t> fill(count.begin(), count.end() - 1);
  t.elem_min_edge.assign(static_cast<size_t>(ne), 0.0);
  for (int32_t e = 0; e < ne; ++e) {
    const int k = mesh.NumCorners(e);
    double shortest = std::numeric_limits<double>::infinity();
    for (int c = 0; c < k; ++c) {
      const int32_t a = mesh.element_nodes[e][c];
      t.ne_idx[fill[a]++] = e;
      shortest = std::min(shortest, (mesh.xyz[mesh.element_nodes[e][(c + 1) % k]] - mesh.xyz[a]).norm());
    }
    t.elem_min_edge[e] = shortest;
  }
  t.elem_patch.assign(static_cast<size_t>(ne), {-1, -1});
  const auto& patches = binding.patches();
  for (size_t f = 0; f < patches.size(); ++f) {
    for (size_t k = 0; k < patches[f].elements.size(); ++k) {
      t.elem_patch[patches[f].elements[k]] = {static_cast<int32_t>(f), static_cast<int32_t>(k)};
    }
  }
  return t;
}

// Corners of element e in mesh order from `xyz`, with `node` (if ≥ 0) at `at`.
int GatherCorners(const ShellMesh& mesh, int32_t e, std::span<const Vec3> xyz, int32_t node,
                  const Vec3& at, std::array<Vec3, 4>& out) {
  const int k = mesh.NumCorners(e);
  for (int c = 0; c < k; ++c) {
    const int32_t v = mesh.element_nodes[e][c];
    out[c] = v == node ? at : xyz[v];
  }
  return k;
}

// Not inverted in 3D against its reference normal.
bool Valid3d(const ShellMesh& mesh, int32_t e, std::span<const Vec3> xyz,
             std::span<const Vec3> normals) {
  std::array<Vec3, 4> p;
  const int k = GatherCorners(mesh, e, xyz, -1, Vec3::Zero(), p);
  return !quality::IsInverted(quality::Corners(p.data(), static_cast<size_t>(k)), normals[e]);
}

// Shortest edge of the element with corners p[0..k).
double ShortestEdge(const std::array<Vec3, 4>& p, int k) {
  double shortest = std::numeric_limits<double>::infinity();
  for (int c = 0; c < k; ++c) shortest = std::min(shortest, (p[(c + 1) % k] - p[c]).squaredNorm());
  return std::sqrt(shortest);
}

// Positive signed area in the face's uv of every corner triangle (prev, corner, next) of
// element e (a triangle: the element itself) that has at least one free (face) node. A corner
// triangle made only of boundary nodes (on curves / vertices) is skipped: its uv shape is set
// by the boundary polygon, not by the smoother, and is often degenerate — three nodes on a
// curve that is straight in uv (a 180° quad corner) or a boundary-only triangle, whose area is
// 0 up to rounding, so its sign flips when a node is re-located. Only the 3D check (Valid3d)
// is meaningful for those corners.
bool ValidUv(const MeshBinding& binding, const MeshTopo& topo, int32_t e) {
  const auto [f, k] = topo.elem_patch[e];
  if (f < 0) return true;
  const FaceMeshPatch& patch = binding.patches()[f];
  const auto& corners = patch.corners[k];
  std::array<Vec2, 4> uv;
  std::array<uint8_t, 4> fixed{};
  const int nc = corners[3] >= 0 ? 4 : 3;
  for (int c = 0; c < nc; ++c) {
    const PatchNode& pn = patch.nodes[corners[c]];
    uv[c] = binding.UvOnFace(pn.node, f).uv[pn.side];
    fixed[c] = patch.fixed[corners[c]];
  }
  // Corners of three fixed nodes are not tested (IsElementValidInUv).
  return IsElementValidInUv(uv, {0, 1, 2, nc == 4 ? 3 : -1}, fixed);
}

// A pair of consecutive chain nodes whose order along the curve must be kept.
struct OrderPair {
  int32_t a = -1, b = -1;   // nodes
  int32_t curve = -1;       // curve index
  const CurveLocator* locator = nullptr;  // never null
  double length = 0.0;                    // locator->Length()
  int32_t pos_a = 0, pos_b = 0;  // positions in the chain (vertex ends need them)
  bool chain_closed = false;
  int32_t chain_size = 0;
};

class Driver {
 public:
  Driver(ShellMesh& mesh, MeshBinding& binding, const GlobalSmoothOptions& options,
         const quality::Thresholds& thresholds, std::span<const Vec3> normals,
         const ProgressSink& progress, const CancellationToken* cancel, Clock::time_point start)
      : mesh_(mesh),
        binding_(binding),
        geometry_(binding.geometry()),
        options_(options),
        thresholds_(thresholds),
        normals_(normals),
        progress_(progress),
        cancel_(cancel),
        start_(start) {}

  absl::StatusOr<GlobalSmoothStats> Run();

 private:
  absl::Status Setup();
  absl::Status EdgeStage(const std::vector<uint8_t>& active_chains, std::vector<double>& move);
  void FaceStage(const std::vector<uint8_t>& active_faces, std::vector<double>& move);
  // Signed arc-length step of curve node v from the snapshot to now (model units).
  double ArcStep(int32_t v) const;
  // Aitken extrapolation of the active chains' edge-stage steps (GlobalSmoothOptions::
  // edge_extrapolation); repairs undo only the extrapolated part.
  void Extrapolate(const std::vector<uint8_t>& active_chains);
  std::vector<double> last_step_;  // per node: its previous edge stage's arc step (model units)
  void Snapshot() {
    prev_xyz_ = mesh_.xyz;
    prev_loc_ = binding_.locations();
  }
  // Restores nodes to the snapshot until no protected element is invalid and no order pair is
  // flipped among the elements / pairs touching `moved`. Returns the number of restored nodes.
  int Repair(std::vector<int32_t> moved);
  void Restore(int32_t v) {
    mesh_.xyz[v] = prev_xyz_[v];
    binding_.mutable_locations()[v] = prev_loc_[v];
  }
  double ArcOf(const OrderPair& p, bool first) const;
  double PairDelta(const OrderPair& p) const;
  void HermiteLift();
  ProgressEvent Measure(int iteration, int active_curves, int active_faces, double max_move);

  ShellMesh& mesh_;
  MeshBinding& binding_;
  const PreparedGeometry& geometry_;
  const GlobalSmoothOptions& options_;
  const quality::Thresholds& thresholds_;
  std::span<const Vec3> normals_;
  const ProgressSink& progress_;
  const CancellationToken* cancel_;
  Clock::time_point start_;

  MeshTopo topo_;
  std::vector<uint8_t> protected_;  // element valid on input (3D and uv)
  // Per element: its distortion may not drop below min(input distortion, input minimum over
  // the protected elements), so the mesh's minimum distortion never decreases.
  std::vector<double> floor_;
  // Per element: its shortest edge may not drop below this (GlobalSmoothOptions::min_edge_ratio
  // × its input shortest edge, or min_edge_length where that is larger and the input allowed it).
  std::vector<double> edge_floor_;
  // The 3D rule every stage applies to element e with corners p[0..k) in mesh order (edge and
  // face trial moves, the stage repairs): a protected element not inverted, the distortion not
  // below floor_[e], the shortest edge not below edge_floor_[e]. (The repairs add ValidUv.)
  bool Accepts3d(int32_t e, const std::array<Vec3, 4>& p, int k) const {
    if (ShortestEdge(p, k) < edge_floor_[e]) return false;
    const quality::InversionAndDistortion q = quality::InvertedAndDistortion(
        quality::Corners(p.data(), static_cast<size_t>(k)), normals_[e]);
    return !(protected_[e] && q.inverted) && q.distortion >= floor_[e];
  }
  std::vector<uint8_t> locked_;     // node never moved by the edge stage
  std::vector<uint8_t> held_;       // face node never moved by the face stage (fan apex)
  std::vector<int32_t> chain_curve_;  // chain → curve index
  std::optional<EdgeSmoother> edge_;
  std::vector<OrderPair> pairs_;
  std::vector<double> pair_delta0_;  // sign reference of every pair (input state)
  std::vector<int32_t> np_off_, np_idx_;  // node → pairs (CSR)
  std::vector<Vec3> prev_xyz_;
  std::vector<NodeLocation> prev_loc_;
  GlobalSmoothStats stats_;
};

absl::Status Driver::Setup() {
  const int32_t n = mesh_.NumNodes();
  const int32_t ne = mesh_.NumElements();
  if (static_cast<int32_t>(normals_.size()) != ne) {
    return absl::InvalidArgumentError(absl::StrCat("global smoothing: ", normals_.size(),
                                                   " reference normals for ", ne, " elements"));
  }
  if (absl::Status valid = ValidateGlobalSmoothOptions(options_); !valid.ok()) return valid;
  topo_ = BuildTopology(mesh_, binding_);
  protected_.assign(static_cast<size_t>(ne), 0);
  floor_.assign(static_cast<size_t>(ne), 0.0);
  double global_min = std::numeric_limits<double>::infinity();
  for (int32_t e = 0; e < ne; ++e) {
    protected_[e] = Valid3d(mesh_, e, mesh_.xyz, normals_) && ValidUv(binding_, topo_, e);
    std::array<Vec3, 4> p;
    const int nc = GatherCorners(mesh_, e, mesh_.xyz, -1, Vec3::Zero(), p);
    floor_[e] = quality::Distortion(quality::Corners(p.data(), static_cast<size_t>(nc)), normals_[e]);
    if (protected_[e]) global_min = std::min(global_min, floor_[e]);
  }
  // Elements invalid on input are not protected against inversion, but their distortion may
  // not drop below its input value either.
  for (int32_t e = 0; e < ne; ++e) {
    if (protected_[e]) floor_[e] = std::min(floor_[e], global_min);
  }
  edge_floor_.assign(static_cast<size_t>(ne), 0.0);
  for (int32_t e = 0; e < ne; ++e) {
    const double input = topo_.elem_min_edge[e];
    edge_floor_[e] = std::max(options_.min_edge_ratio * input,
                              std::min(options_.min_edge_length, input));
  }
  const auto& locs = binding_.locations();
  held_.assign(static_cast<size_t>(n), 0);
  if (options_.max_face_node_valence > 0) {
    for (int32_t i = 0; i < n; ++i) {
      if (locs[i].dim == EntityDim::kFace &&
          topo_.ne_off[i + 1] - topo_.ne_off[i] > options_.max_face_node_valence) {
        held_[i] = 1;
        ++stats_.held_face_nodes;
      }
    }
  }
  locked_.assign(static_cast<size_t>(n), 1);
  for (int32_t i = 0; i < n; ++i) {
    if (locs[i].dim == EntityDim::kCurve) locked_[i] = 0;
  }

  // Chains: curves with shell elements on them (consecutive nodes joined by element edges).
  std::vector<EdgeChain> chains;
  auto joined = [&](int32_t a, int32_t b) {
    return std::binary_search(topo_.adj_idx.begin() + topo_.adj_off[a],
                              topo_.adj_idx.begin() + topo_.adj_off[a + 1], b);
  };
  for (const CurveNodeChain& c : mesh_.curve_chains) {
    const int ci = geometry_.brep.CurveIndex(c.curve_tag);
    if (ci < 0 || geometry_.index.curve(ci) == nullptr || c.nodes.size() < 2) continue;
    bool ok = true;
    for (size_t k = 0; k + 1 < c.nodes.size() && ok; ++k) ok = joined(c.nodes[k], c.nodes[k + 1]);
    if (!ok) continue;
    EdgeChain chain;
    chain.nodes = c.nodes;
    chain.closed = c.closed;
    if (chain.closed && chain.nodes.size() > 1 && chain.nodes.front() == chain.nodes.back()) {
      chain.nodes.pop_back();
    }
    if (chain.nodes.size() < 2 || (chain.closed && chain.nodes.size() < 3)) continue;
    // Order pairs.
    const int32_t m = static_cast<int32_t>(chain.nodes.size());
    const int32_t last = chain.closed ? m : m - 1;
    for (int32_t k = 0; k < last; ++k) {
      OrderPair p;
      p.a = chain.nodes[k];
      p.b = chain.nodes[(k + 1) % m];
      p.curve = ci;
      p.locator = geometry_.index.curve(ci);
      // (ArcLength rather than the inline Length(): same value, out of line.)
      p.length = p.locator->ArcLength(p.locator->NumSegments() - 1, 1.0);
      p.pos_a = k;
      p.pos_b = (k + 1) % m;
      p.chain_closed = chain.closed;
      p.chain_size = m;
      pairs_.push_back(p);
    }
    chains.push_back(std::move(chain));
    chain_curve_.push_back(ci);
  }
  // A curve node's local element size is its spacing along the curve, the length its edge
  // stage moves it by. The mean of all its element edges is inflated where long fan or sliver
  // edges end on the curve, so the curve counted as converged while its nodes still moved by
  // several percent of their spacing and its faces kept following (docs/benchmarks.md
  // "Curve-node local size").
  const std::vector<double> spacing = MeanChainEdgeLengths(chains, mesh_.xyz);
  for (int32_t i = 0; i < n; ++i) {
    if (!locked_[i] && spacing[i] > 0.0) topo_.h[i] = spacing[i];
  }
  pair_delta0_.resize(pairs_.size());
  std::vector<int32_t> cnt(static_cast<size_t>(n) + 1, 0);
  for (size_t k = 0; k < pairs_.size(); ++k) {
    pair_delta0_[k] = PairDelta(pairs_[k]);
    ++cnt[pairs_[k].a + 1];
    ++cnt[pairs_[k].b + 1];
  }
  for (int32_t i = 0; i < n; ++i) cnt[i + 1] += cnt[i];
  np_off_ = cnt;
  np_idx_.assign(static_cast<size_t>(cnt[n]), 0);
  {
    std::vector<int32_t> fill(cnt.begin(), cnt.end() - 1);
    for (size_t k = 0; k < pairs_.size(); ++k) {
      np_idx_[fill[pairs_[k].a]++] = static_cast<int32_t>(k);
      np_idx_[fill[pairs_[k].b]++] = static_cast<int32_t>(k);
    }
  }

  EdgeSmoothOptions eo;
  eo.scheme = options_.scheme == SmoothScheme::kGlobal ? EdgeSmoothScheme::kGlobalSystem
                                                       : EdgeSmoothScheme::kLocalGaussSeidel;
  eo.beta = options_.beta;
  eo.theta_max_deg = options_.theta_max_deg;
  eo.neighbours = EdgeNeighbours::kAllElementEdges;
  eo.weights = options_.edge_weights;
  eo.face_follow = options_.edge_face_follow;
  // Gauss–Seidel: sweep towards the fixed point of the call, like the global solve. 20 sweeps
  // to a relative tolerance of 1e-3 give the same results as more and tighter sweeps in less
  // time, the validity checks dominating (docs/benchmarks.md "Edge-stage sweeps").
  eo.gauss_seidel_sweeps = 20;
  eo.gauss_seidel_rel_tolerance = 1e-3;
  // SOR: ω = 1.5 needs fewer sweeps per call for the same results; much larger ω oscillates
  // (docs/benchmarks.md "Edge-stage sweeps").
  eo.gauss_seidel_relaxation = 1.5;
  eo.min_edge_length = options_.min_edge_length;
  eo.direct_solver = EdgeDirectSolver::kSimplicialLdlt;
  eo.validity = [this](int32_t node, const Vec3& candidate, std::span<const Vec3> xyz) {
    for (int32_t k = topo_.ne_off[node]; k < topo_.ne_off[node + 1]; ++k) {
      const int32_t e = topo_.ne_idx[k];
      std::array<Vec3, 4> p;
      const int nc = GatherCorners(mesh_, e, xyz, node, candidate, p);
      if (!Accepts3d(e, p, nc)) return false;
    }
    return true;
  };
  if (!chains.empty()) {
    NodeAdjacency adjacency{topo_.adj_off, topo_.adj_idx};
    auto smoother = EdgeSmoother::Create(std::move(chains), adjacency, n, mesh_.xyz, locked_, eo);
    if (!smoother.ok()) return smoother.status();
    edge_.emplace(std::move(*smoother));
  }
  return absl::OkStatus();
}

double Driver::ArcOf(const OrderPair& p, bool first) const {
  const int32_t v = first ? p.a : p.b;
  const int32_t pos = first ? p.pos_a : p.pos_b;
  const NodeLocation& loc = binding_.locations()[v];
  if (loc.dim == EntityDim::kCurve && loc.entity == p.curve) {
    return p.locator->ArcLength(loc.segment, loc.tau);
  }
  // A vertex (or foreign) node: the chain's start is arc 0, an open chain's end the length.
  if (!p.chain_closed && pos == p.chain_size - 1) return p.length;
  return 0.0;
}

// Arc-length step from a to b; on a closed curve taken modulo the length into [0, L).
double Driver::PairDelta(const OrderPair& p) const {
  double d = ArcOf(p, false) - ArcOf(p, true);
  if (p.chain_closed) {
    d = std::fmod(d, p.length);
    if (d < 0) d += p.length;
  }
  return d;
}

int Driver::Repair(std::vector<int32_t> moved) {
  int restored = 0;
  std::vector<uint8_t> flag(static_cast<size_t>(mesh_.NumNodes()), 0);
  // Element de-duplication per pass: an element with several moved nodes is checked once.
  std::vector<int32_t> checked_in(static_cast<size_t>(mesh_.NumElements()), -1);
  for (int pass = 0; pass < 1000 && !moved.empty(); ++pass) {
    std::vector<int32_t> bad;
    auto flag_moved = [&](int32_t v) {
      if (flag[v] == 1) {  // moved and not yet flagged
        flag[v] = 2;
        bad.push_back(v);
      }
    };
    for (int32_t v : moved) flag[v] = 1;
    for (int32_t v : moved) {
      for (int32_t k = topo_.ne_off[v]; k < topo_.ne_off[v + 1]; ++k) {
        const int32_t e = topo_.ne_idx[k];
        if (checked_in[e] == pass) continue;
        checked_in[e] = pass;
        std::array<Vec3, 4> p;
        const int nc = GatherCorners(mesh_, e, mesh_.xyz, -1, Vec3::Zero(), p);
        if (Accepts3d(e, p, nc) && (!protected_[e] || ValidUv(binding_, topo_, e))) continue;
        for (int c = 0; c < nc; ++c) flag_moved(mesh_.element_nodes[e][c]);
      }
      for (int32_t k = np_off_[v]; k < np_off_[v + 1]; ++k) {
        const int32_t q = np_idx_[k];
        const OrderPair& p = pairs_[q];
        if (!(pair_delta0_[q] > 0.0)) continue;
        const double d = PairDelta(p);
        bool flipped = !(d > 0.0);
        if (p.chain_closed) {
          flipped = flipped || d > 0.5 * p.length;
        }
        if (flipped) {
          flag_moved(p.a);
          flag_moved(p.b);
        }
      }
    }
    for (int32_t v : moved) flag[v] = 0;
    if (bad.empty()) break;
    for (int32_t v : bad) {
      Restore(v);
      flag[v] = 3;  // restored: no longer moved
    }
    restored += static_cast<int>(bad.size());
    std::vector<int32_t> still;
    for (int32_t v : moved) {
      if (flag[v] != 3) still.push_back(v);
    }
    for (int32_t v : bad) flag[v] = 0;
    // Restored nodes' elements contain other moved nodes that now need a re-check: they are
    // in `still` already when moved; elements with only restored nodes are back to the
    // snapshot state.
    moved = std::move(still);
  }
  return restored;
}

absl::Status Driver::EdgeStage(const std::vector<uint8_t>& active_chains,
                               std::vector<double>& move) {
  if (!edge_) return absl::OkStatus();
  Snapshot();
  const Clock::time_point t0 = Clock::now();
  auto result = edge_->Smooth(mesh_.xyz, active_chains);
  if (!result.ok()) return result.status();
  stats_.t_edge += Since(t0);
  if (stats_.n_edge == 0) stats_.n_edge = result->stats.free_nodes;

  const Clock::time_point t1 = Clock::now();
  auto& locs = binding_.mutable_locations();
  std::vector<int32_t> moved;
  const auto& chains = edge_->chains();
  for (size_t c = 0; c < chains.size(); ++c) {
    const EdgeChainResult& r = result->chains[c];
    for (size_t k = 0; k < chains[c].nodes.size(); ++k) {
      const int32_t v = chains[c].nodes[k];
      if (r.fixed[k] || locked_[v] || r.xyz[k] == prev_xyz_[v]) continue;
      NodeLocation& loc = locs[v];
      const CurveLocator* curve = geometry_.index.curve(loc.entity);
      if (curve == nullptr) continue;
      const CurvePoint q = curve->ClosestNear(r.xyz[k], loc.segment, topo_.h[v]);
      loc.segment = q.segment;
      loc.tau = q.tau;
      loc.distance = 0.0;
      mesh_.xyz[v] = q.point;
      moved.push_back(v);
    }
  }
  std::sort(moved.begin(), moved.end());
  moved.erase(std::unique(moved.begin(), moved.end()), moved.end());
  stats_.restored_nodes += Repair(moved);
  // Moves are measured from the stage's start (Extrapolate takes a new snapshot).
  std::vector<Vec3> stage_start;
  if (options_.edge_extrapolation > 0.0) {
    stage_start = std::move(prev_xyz_);  // Extrapolate() takes a new snapshot first
    Extrapolate(active_chains);
  }
  const std::vector<Vec3>& start = stage_start.empty() ? prev_xyz_ : stage_start;
  for (size_t c = 0; c < chains.size(); ++c) {
    double m = 0.0;
    for (int32_t v : chains[c].nodes) {
      if (topo_.h[v] > 0) m = std::max(m, (mesh_.xyz[v] - start[v]).norm() / topo_.h[v]);
    }
    move[c] = m;
  }
  stats_.t_proj += Since(t1);
  return absl::OkStatus();
}

// Signed arc-length step of curve node v from the snapshot to now (closed curves: the shorter
// way round); 0 when v is not on a curve or changed curves.
double Driver::ArcStep(int32_t v) const {
  const NodeLocation& now = binding_.locations()[v];
  const NodeLocation& then = prev_loc_[v];
  if (now.dim != EntityDim::kCurve || then.dim != EntityDim::kCurve || now.entity != then.entity) {
    return 0.0;
  }
  const CurveLocator* curve = geometry_.index.curve(now.entity);
  if (curve == nullptr) return 0.0;
  double d = curve->ArcLength(now.segment, now.tau) - curve->ArcLength(then.segment, then.tau);
  if (curve->closed()) {
    const double len = curve->Length();
    d = std::remainder(d, len);
  }
  return d;
}

// The coupled edge/face iteration is a block Gauss–Seidel: each edge stage moves a curve's nodes
// only part of the way, because the face nodes next to them are held where they are, and the face
// stage then follows. On long curves that contraction is slow (docs/benchmarks.md "Edge
// extrapolation") and the steps of consecutive iterations point the same way. Where a chain's step
// s_k is nearly parallel to its previous step s_{k-1} (cosine > 0.9) with ratio r = s_k·s_{k-1} /
// |s_{k-1}|² in (0, 1), the geometric tail r/(1−r)·s_k is added at once (factor capped by
// GlobalSmoothOptions::edge_extrapolation), along the curve's arc length. A fixed point (no step)
// is never changed, and a repair after the extrapolation restores the stage's own positions, not
// the previous iteration's.
void Driver::Extrapolate(const std::vector<uint8_t>& active_chains) {
  const auto& chains = edge_->chains();
  auto& locs = binding_.mutable_locations();
  if (last_step_.size() != mesh_.xyz.size()) last_step_.assign(mesh_.xyz.size(), 0.0);
  // This stage's arc steps, measured against the stage's snapshot before it is replaced.
  std::vector<std::vector<double>> steps(chains.size());
  for (size_t c = 0; c < chains.size(); ++c) {
    for (int32_t v : chains[c].nodes) {
      steps[c].push_back(active_chains[c] && !locked_[v] ? ArcStep(v) : 0.0);
    }
  }
  Snapshot();
  std::vector<int32_t> moved;
  for (size_t c = 0; c < chains.size(); ++c) {
    const std::vector<int32_t>& nodes = chains[c].nodes;
    double dot = 0.0, prev2 = 0.0, now2 = 0.0, largest_rel = 0.0;
    for (size_t k = 0; k < nodes.size(); ++k) {
      const double prev = last_step_[nodes[k]];
      dot += steps[c][k] * prev;
      prev2 += prev * prev;
      now2 += steps[c][k] * steps[c][k];
      last_step_[nodes[k]] = steps[c][k];
      const double h = topo_.h[nodes[k]];
      if (h > 0) largest_rel = std::max(largest_rel, std::abs(steps[c][k]) / h);
    }
    if (!(prev2 > 0.0) || !(now2 > 0.0)) continue;
    // A chain whose step is already below the convergence threshold is left alone: its
    // extrapolated tail could only push it (and its faces) back above it.
    if (largest_rel < options_.convergence) continue;
    const double r = dot / prev2;
    if (!(dot > 0.9 * std::sqrt(prev2 * now2)) || !(r < 1.0)) continue;
    const double factor = std::min(r / (1.0 - r), options_.edge_extrapolation);
    for (size_t k = 0; k < nodes.size(); ++k) {
      const int32_t v = nodes[k];
      if (steps[c][k] == 0.0) continue;
      NodeLocation& loc = locs[v];
      const CurveLocator* curve = geometry_.index.curve(loc.entity);
      if (curve == nullptr) continue;
      const double length = curve->Length();
      double arc = curve->ArcLength(loc.segment, loc.tau) + factor * steps[c][k];
      arc =
          curve->closed() ? arc - length * std::floor(arc / length) : std::clamp(arc, 0.0, length);
      const CurvePoint q = curve->AtArcLength(arc);
      loc.segment = q.segment;
      loc.tau = q.tau;
      mesh_.xyz[v] = q.point;
      moved.push_back(v);
    }
  }
  stats_.restored_nodes += Repair(std::move(moved));
}

void Driver::FaceStage(const std::vector<uint8_t>& active_faces, std::vector<double>& move) {
  Snapshot();
  const Clock::time_point t0 = Clock::now();
  const auto& patches = binding_.patches();
  const int nf = static_cast<int>(patches.size());
  std::vector<int> free_nodes(static_cast<size_t>(nf), 0);
  std::vector<std::vector<int32_t>> moved_per_face(static_cast<size_t>(nf));
  std::mutex error_mutex;
  FaceSmoothOptions fo;
  fo.weights = options_.principle;
  fo.scheme = options_.scheme == SmoothScheme::kGlobal ? FaceSmoothScheme::kGlobalSystem
                                                       : FaceSmoothScheme::kLocalGaussSeidel;
  fo.picard_iterations = options_.face_picard_iterations;
  fo.tolerance = options_.convergence * 0.25;
  // Over-relaxed Gauss–Seidel (SOR): the plain sweeps diffuse too slowly on large faces. Each
  // call stops once a sweep moves < fo.tolerance; how close to the face's fixed point that is
  // depends on ω, and what is left over the outer iteration sees as face moves. ω = 1.45 lies in
  // the window where the fewest outer iterations are needed (docs/benchmarks.md "SOR factor of
  // the local face stage").
  if (fo.scheme == FaceSmoothScheme::kLocalGaussSeidel) fo.relaxation = 1.45;
  fo.free_layers = options_.layers > 0 ? options_.layers : -1;
  fo.free_distance = options_.distance > 0 ? options_.distance : 0.0;
  tbb::parallel_for(0, nf, [&](int f) {
    move[f] = 0.0;
    const FaceMeshPatch& P = patches[f];
    if (!active_faces[f] || P.elements.empty() || P.interior_nodes == 0 || IsCancelled(cancel_) ||
        !geometry_.uv_locators[f]) {
      return;
    }
    const UvLocator& locator = *geometry_.uv_locators[f];
    const BrepFace& face = geometry_.brep.faces[f];
    const size_t nv = P.nodes.size();
    FacePatch fp;
    fp.uv.resize(nv);
    for (size_t v = 0; v < nv; ++v) fp.uv[v] = binding_.UvOnFace(P.nodes[v].node, f).uv[P.nodes[v].side];
    fp.elements = P.corners;
    fp.fixed = P.fixed;
    for (size_t v = 0; v < nv; ++v) fp.fixed[v] = fp.fixed[v] || held_[P.nodes[v].node];
    const std::vector<Vec2> uv0 = fp.uv;
    auto map_to_3d = [&](size_t v, const Vec2& uv, UvPoint* where) {
      const int32_t node = P.nodes[v].node;
      const UvPoint q = locator.Locate(uv, binding_.locations()[node].facet);
      const auto& t = face.facets[q.facet];
      if (where != nullptr) *where = q;
      return Vec3(q.bary[0] * geometry_.brep.points[t[0]] + q.bary[1] * geometry_.brep.points[t[1]] +
                  q.bary[2] * geometry_.brep.points[t[2]]);
    };
    // 3D point of every patch node at the uv it had when last mapped (a trial move re-maps only
    // the moved node; its neighbours come from here).
    std::vector<Vec2> mapped_uv = uv0;
    std::vector<Vec3> mapped_xyz(nv);
    std::vector<UvPoint> mapped_where(nv);
    for (size_t v = 0; v < nv; ++v) mapped_xyz[v] = mesh_.xyz[P.nodes[v].node];
    auto point_of = [&](size_t v) -> const Vec3& {
      if (!P.fixed[v] && fp.uv[v] != mapped_uv[v]) {
        mapped_xyz[v] = map_to_3d(v, fp.uv[v], &mapped_where[v]);
        mapped_uv[v] = fp.uv[v];
      }
      return mapped_xyz[v];
    };
    ElementValidityFn validity = [&](int32_t k) {
      const int32_t e = P.elements[k];
      const auto& c = P.corners[k];
      const int nc = c[3] >= 0 ? 4 : 3;
      std::array<Vec3, 4> p;
      for (int j = 0; j < nc; ++j) p[j] = point_of(static_cast<size_t>(c[j]));
      if (P.reversed[k]) std::swap(p[1], p[nc == 4 ? 3 : 2]);  // back to mesh order
      return Accepts3d(e, p, nc);
    };
    auto r = SmoothFace(fp, fo, validity, cancel_);
    if (!r.ok()) {
      std::lock_guard<std::mutex> lock(error_mutex);
      ++stats_.face_errors;
      if (stats_.first_face_error.empty()) {
        stats_.first_face_error =
            absl::StrCat("face ", face.tag, ": ", std::string(r.status().message()));
      }
      return;
    }
    free_nodes[f] = r->free_nodes;
    auto& locs = binding_.mutable_locations();
    double m = 0.0;
    for (size_t v = 0; v < nv; ++v) {
      if (P.fixed[v] || fp.uv[v] == uv0[v]) continue;
      const int32_t node = P.nodes[v].node;
      const Vec3 x = point_of(v);
      const UvPoint& q = mapped_where[v];  // point_of mapped fp.uv[v] != uv0[v] at least once
      NodeLocation& loc = locs[node];
      loc.facet = q.facet;
      loc.bary = q.bary;
      loc.distance = 0.0;
      if (topo_.h[node] > 0) m = std::max(m, (x - mesh_.xyz[node]).norm() / topo_.h[node]);
      mesh_.xyz[node] = x;
      moved_per_face[f].push_back(node);
    }
    move[f] = m;
  });
  if (stats_.n_face == 0) {
    for (int v : free_nodes) stats_.n_face += v;
  }
  stats_.t_face += Since(t0);
  const Clock::time_point t1 = Clock::now();
  std::vector<int32_t> moved;
  for (const auto& v : moved_per_face) moved.insert(moved.end(), v.begin(), v.end());
  const int restored = Repair(moved);
  stats_.restored_nodes += restored;
  if (restored > 0) {
    for (int f = 0; f < nf; ++f) {
      double m = 0.0;
      for (int32_t v : moved_per_face[f]) {
        if (topo_.h[v] > 0) m = std::max(m, (mesh_.xyz[v] - prev_xyz_[v]).norm() / topo_.h[v]);
      }
      move[f] = m;
    }
  }
  stats_.t_proj += Since(t1);
}

void Driver::HermiteLift() {
  if (!edge_) return;
  Snapshot();
  const auto& locs = binding_.locations();
  std::vector<std::optional<HermiteCurve>> curves(geometry_.brep.curves.size());
  std::vector<uint8_t> tried(geometry_.brep.curves.size(), 0);
  std::vector<int32_t> lifted;
  for (const EdgeChain& chain : edge_->chains()) {
    for (int32_t v : chain.nodes) {
      const NodeLocation& loc = locs[v];
      if (locked_[v] || loc.dim != EntityDim::kCurve) continue;
      const int32_t ci = loc.entity;
      if (!tried[ci]) {
        tried[ci] = 1;
        const CurveLocator* locator = geometry_.index.curve(ci);
        if (locator != nullptr) {
          auto h = HermiteCurve::Create(locator->points(), locator->closed());
          if (h.ok()) curves[ci].emplace(std::move(*h));
        }
      }
      if (!curves[ci] || loc.segment < 0 || loc.segment >= curves[ci]->num_segments()) continue;
      Vec3 x = curves[ci]->Evaluate(loc.segment, std::clamp(loc.tau, 0.0, 1.0));
      // Cap the lift at kMaxLiftRel × the shortest edge of the node's elements, so that the output
      // stays within MeshBinding's location tolerance (1 % of that edge) and can be bound and
      // smoothed again.
      double shortest = std::numeric_limits<double>::infinity();
      for (int32_t k = topo_.ne_off[v]; k < topo_.ne_off[v + 1]; ++k) {
        std::array<Vec3, 4> p;
        const int32_t e = topo_.ne_idx[k];
        const int nc = GatherCorners(mesh_, e, mesh_.xyz, -1, Vec3::Zero(), p);
        shortest = std::min(
            shortest, quality::MinEdgeLength(quality::Corners(p.data(), static_cast<size_t>(nc))));
      }
      const Vec3 offset = x - mesh_.xyz[v];
      const double cap = kMaxLiftRel * shortest;
      if (offset.norm() > cap) x = mesh_.xyz[v] + offset * (cap / offset.norm());
      if (x == mesh_.xyz[v]) continue;
      mesh_.xyz[v] = x;
      lifted.push_back(v);
    }
  }
  std::sort(lifted.begin(), lifted.end());
  lifted.erase(std::unique(lifted.begin(), lifted.end()), lifted.end());
  stats_.lift_undone = Repair(lifted);
  double dev = 0.0;
  for (int32_t v : lifted) dev = std::max(dev, (mesh_.xyz[v] - prev_xyz_[v]).norm());
  stats_.max_lift_deviation = dev;
}

ProgressEvent Driver::Measure(int iteration, int active_curves, int active_faces,
                              double max_move) {
  const int32_t ne = mesh_.NumElements();
  std::vector<double> d(static_cast<size_t>(ne));
  tbb::parallel_for(0, ne, [&](int32_t e) {
    std::array<Vec3, 4> p;
    const int nc = GatherCorners(mesh_, e, mesh_.xyz, -1, Vec3::Zero(), p);
    d[e] = quality::Distortion(quality::Corners(p.data(), static_cast<size_t>(nc)), normals_[e]);
  });
  ProgressEvent ev;
  ev.stage = "global";
  ev.iteration = iteration;
  ev.active_curves = active_curves;
  ev.active_faces = active_faces;
  ev.max_move_rel = max_move;
  const double threshold = thresholds_.Get(quality::Metric::kDistortion);
  double sum = 0.0;
  ev.min_distortion = ne > 0 ? d[0] : 0.0;
  for (double v : d) {
    sum += v;
    ev.min_distortion = std::min(ev.min_distortion, v);
    if (v < threshold) ++ev.failing;
  }
  ev.mean_distortion = ne > 0 ? sum / ne : 0.0;
  ev.elapsed_s = Since(start_);
  return ev;
}

absl::StatusOr<GlobalSmoothStats> Driver::Run() {
  absl::Status s = Setup();
  if (!s.ok()) return s;
  const size_t nchains = chain_curve_.size();
  const size_t nf = binding_.patches().size();
  std::vector<uint8_t> active_chains(nchains, 1), active_faces(nf, 1);
  std::vector<double> chain_move(nchains, 0.0), face_move(nf, 0.0);
  // Faces bounding each chain's curve.
  const double conv = options_.convergence;
  stats_.stop_reason = "max_iterations";
  for (int it = 1; it <= options_.iterations; ++it) {
    if (IsCancelled(cancel_)) return absl::CancelledError("global smoothing cancelled");
    const int ac = static_cast<int>(std::count(active_chains.begin(), active_chains.end(), 1));
    std::fill(chain_move.begin(), chain_move.end(), 0.0);
    if (ac > 0) {
      s = EdgeStage(active_chains, chain_move);
      if (!s.ok()) return s;
    }
    if (IsCancelled(cancel_)) return absl::CancelledError("global smoothing cancelled");
    // A face whose boundary moved is active in this iteration's face stage too.
    for (size_t c = 0; c < nchains; ++c) {
      if (chain_move[c] < conv) continue;
      for (int32_t f : geometry_.brep.curves[chain_curve_[c]].faces) active_faces[f] = 1;
    }
    FaceStage(active_faces, face_move);
    if (IsCancelled(cancel_)) return absl::CancelledError("global smoothing cancelled");
    double max_move = 0.0;
    for (double m : chain_move) max_move = std::max(max_move, m);
    for (double m : face_move) max_move = std::max(max_move, m);
    ProgressEvent ev = Measure(it, ac, static_cast<int>(std::count(active_faces.begin(),
                                                                   active_faces.end(), 1)),
                               max_move);
    stats_.iterations = it;
    stats_.events.push_back(ev);
    if (progress_) progress_(ev);
    // Activity for the next iteration.
    for (size_t f = 0; f < nf; ++f) active_faces[f] = face_move[f] >= conv;
    for (size_t c = 0; c < nchains; ++c) {
      bool active = chain_move[c] >= conv;
      for (int32_t f : geometry_.brep.curves[chain_curve_[c]].faces) {
        active = active || face_move[f] >= conv;
      }
      active_chains[c] = active;
    }
    if (std::count(active_chains.begin(), active_chains.end(), 1) == 0 &&
        std::count(active_faces.begin(), active_faces.end(), 1) == 0) {
      stats_.stop_reason = "converged";
      break;
    }
  }
  if (options_.hermite_lift) HermiteLift();
  return std::move(stats_);
}

}  // namespace

absl::StatusOr<GlobalSmoothStats> RunGlobalSmoothing(
    ShellMesh& mesh, MeshBinding& binding, const GlobalSmoothOptions& options,
    const quality::Thresholds& thresholds, std::span<const Vec3> reference_normals,
    const ProgressSink& progress, const CancellationToken* cancel, Clock::time_point start) {
  Driver driver(mesh, binding, options, thresholds, reference_normals, progress, cancel, start);
  return driver.Run();
}

std::vector<int32_t> InvalidElements(const ShellMesh& mesh, const MeshBinding& binding,
                                     std::span<const Vec3> reference_normals) {
  std::vector<std::pair<int32_t, int32_t>> elem_patch(static_cast<size_t>(mesh.NumElements()),
                                                      {-1, -1});
  const auto& patches = binding.patches();
  for (size_t f = 0; f < patches.size(); ++f) {
    for (size_t k = 0; k < patches[f].elements.size(); ++k) {
      elem_patch[patches[f].elements[k]] = {static_cast<int32_t>(f), static_cast<int32_t>(k)};
    }
  }
  MeshTopo topo;
  topo.elem_patch = std::move(elem_patch);
  std::vector<int32_t> bad;
  for (int32_t e = 0; e < mesh.NumElements(); ++e) {
    if (!Valid3d(mesh, e, mesh.xyz, reference_normals) || !ValidUv(binding, topo, e)) {
      bad.push_back(e);
    }
  }
  return bad;
}

}  // namespace shellsmooth
