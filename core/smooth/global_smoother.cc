// The global stage's driver, the paper's Algorithm 1 (core/smooth/global_smoother.h): the
// setup of one run (topology, floors, chains, the edge smoother), the outer iterations with
// their activity sets, and the measure reported per iteration.
#include "core/smooth/global_smoother.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <utility>

#include "absl/strings/str_cat.h"
#include "core/common/status_macros.h"
#include "core/quality/metrics.h"
#include "core/smooth/global_driver.h"
#include "tbb/parallel_for.h"

namespace shellsmooth {
namespace global_smoothing {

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
      shortest =
          std::min(shortest, (mesh.xyz[mesh.element_nodes[e][(c + 1) % k]] - mesh.xyz[a]).norm());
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

absl::Status Driver::Setup() {
  RETURN_IF_ERROR(CheckOptions());
  const int32_t n = mesh_.NumNodes();
  topo_ = BuildTopology(mesh_, binding_);
  BuildFloors();
  BuildHeldAndLocked();
  std::vector<EdgeChain> chains = BuildChains();
  // A curve node's local element size is its spacing along the curve, the length its edge
  // stage moves it by. The mean of all its element edges is inflated where long fan or sliver
  // edges end on the curve, so the curve counted as converged while its nodes still moved by
  // several percent of their spacing and its faces kept following (docs/benchmarks.md
  // "Curve-node local size").
  const std::vector<double> spacing = MeanChainEdgeLengths(chains, mesh_.xyz);
  for (int32_t i = 0; i < n; ++i) {
    if (binding_.locations()[i].dim == EntityDim::kCurve && spacing[i] > 0.0) {
      topo_.h[i] = spacing[i];
    }
  }
  BuildPairIndex();
  if (options_.size_field == SizeField::kInput) BuildFaceInputUv();
  const EdgeSmoothOptions eo = EdgeOptions();
  if (!chains.empty()) {
    NodeAdjacency adjacency{topo_.adj_off, topo_.adj_idx};
    auto smoother = EdgeSmoother::Create(std::move(chains), adjacency, n, mesh_.xyz, locked_, eo);
    if (!smoother.ok()) return smoother.status();
    edge_.emplace(std::move(*smoother));
  }
  return absl::OkStatus();
}

// face_input_uv_: every face patch's uv at the stage input.
void Driver::BuildFaceInputUv() {
  const auto& patches = binding_.patches();
  face_input_uv_.assign(patches.size(), {});
  tbb::parallel_for(0, static_cast<int>(patches.size()), [&](int f) {
    const FaceMeshPatch& P = patches[f];
    if (P.elements.empty() || P.interior_nodes == 0) return;
    std::vector<Vec2>& uv = face_input_uv_[f];
    uv.resize(P.nodes.size());
    for (size_t v = 0; v < uv.size(); ++v) {
      uv[v] = binding_.UvOnFace(P.nodes[v].node, f).uv[P.nodes[v].side];
    }
  });
}

absl::Status Driver::CheckOptions() const {
  const int32_t ne = mesh_.NumElements();
  if (static_cast<int32_t>(normals_.size()) != ne) {
    return absl::InvalidArgumentError(absl::StrCat("global smoothing: ", normals_.size(),
                                                   " reference normals for ", ne, " elements"));
  }
  for (int32_t v : options_.fixed_nodes) {
    if (v < 0 || v >= mesh_.NumNodes()) {
      return absl::InvalidArgumentError(absl::StrCat("global smoothing: fixed node index ", v,
                                                     " outside [0, ", mesh_.NumNodes(), ")"));
    }
  }
  if (options_.move_limit != nullptr && options_.move_limit->NumNodes() != mesh_.NumNodes()) {
    return absl::InvalidArgumentError(
        absl::StrCat("global smoothing: move limit of ", options_.move_limit->NumNodes(),
                     " nodes for a mesh of ", mesh_.NumNodes()));
  }
  return ValidateGlobalSmoothOptions(options_);
}

// protected_, floor_ (distortion), extreme_floors_ and edge_floor_ (shortest edge) of every
// element.
void Driver::BuildFloors() {
  const int32_t ne = mesh_.NumElements();
  protected_.assign(static_cast<size_t>(ne), 0);
  floor_.assign(static_cast<size_t>(ne), 0.0);
  double global_min = std::numeric_limits<double>::infinity();
  for (int32_t e = 0; e < ne; ++e) {
    protected_[e] = Valid3d(mesh_, e, mesh_.xyz, normals_) && ValidUv(binding_, topo_, e);
    std::array<Vec3, 4> p;
    const int nc = GatherCorners(mesh_, e, mesh_.xyz, -1, Vec3::Zero(), p);
    floor_[e] =
        quality::Distortion(quality::Corners(p.data(), static_cast<size_t>(nc)), normals_[e]);
    if (protected_[e]) global_min = std::min(global_min, floor_[e]);
  }
  // Elements invalid on input are not protected against inversion, but their distortion may
  // not drop below its input value either.
  for (int32_t e = 0; e < ne; ++e) {
    if (protected_[e]) floor_[e] = std::min(floor_[e], global_min);
  }
  extreme_floors_.clear();
  if (options_.keep_extremes) {
    const quality::QualityFloors floors = quality::ComputeQualityFloors(mesh_, normals_);
    extreme_floors_.resize(static_cast<size_t>(ne));
    for (int32_t e = 0; e < ne; ++e) {
      std::array<Vec3, 4> p;
      const int nc = GatherCorners(mesh_, e, mesh_.xyz, -1, Vec3::Zero(), p);
      extreme_floors_[e] = quality::FloorsOf(
          floors,
          quality::EvaluateExtremes(quality::Corners(p.data(), static_cast<size_t>(nc)),
                                    normals_[e]));
      extreme_floors_[e].distortion = std::max(extreme_floors_[e].distortion, floor_[e]);
    }
  }
  edge_floor_.assign(static_cast<size_t>(ne), 0.0);
  for (int32_t e = 0; e < ne; ++e) {
    const double input = topo_.elem_min_edge[e];
    edge_floor_[e] =
        std::max(options_.min_edge_ratio * input, std::min(options_.min_edge_length, input));
  }
}

// held_ (face nodes above max_face_node_valence, and the fixed nodes) and locked_ (every node not
// on a curve, and the fixed nodes).
void Driver::BuildHeldAndLocked() {
  const int32_t n = mesh_.NumNodes();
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
  for (int32_t v : options_.fixed_nodes) {
    held_[v] = 1;
    locked_[v] = 1;
  }
}

// The edge chains and their order pairs (pairs_, chain_curve_).
std::vector<EdgeChain> Driver::BuildChains() {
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
  return chains;
}

// pair_delta0_ and the node → pairs index (np_off_, np_idx_).
void Driver::BuildPairIndex() {
  const int32_t n = mesh_.NumNodes();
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
}

EdgeSmoothOptions Driver::EdgeOptions() const {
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
  return eo;
}

ProgressEvent Driver::Measure(int iteration, int active_curves, int active_faces, double max_move) {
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
  ev.elapsed_s = SecondsSince(start_);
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
    ProgressEvent ev =
        Measure(it, ac, static_cast<int>(std::count(active_faces.begin(), active_faces.end(), 1)),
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

}  // namespace global_smoothing

absl::StatusOr<GlobalSmoothStats> RunGlobalSmoothing(ShellMesh& mesh, MeshBinding& binding,
                                                     const GlobalSmoothOptions& options,
                                                     const quality::Thresholds& thresholds,
                                                     std::span<const Vec3> reference_normals,
                                                     const ProgressSink& progress,
                                                     const CancellationToken* cancel,
                                                     std::chrono::steady_clock::time_point start) {
  global_smoothing::Driver driver(mesh, binding, options, thresholds, reference_normals, progress,
                                  cancel, start);
  return driver.Run();
}

}  // namespace shellsmooth
