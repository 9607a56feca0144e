// Classification of the elements failing the target (default taper < 0.5, default constraints)
// of a locally smoothed mesh, by what any allowed node move could still do for them (which
// failures are out of reach). The taper of an element depends on its own
// corners only, so per failing element:
//   * its nodes by dimension (V vertex / C curve / F face), the free ones being C and F;
//   * "single-free": the smallest taper of the element alone over dense samples of every
//     single-node move (curve node: 399 points along its curve between its arc-length
//     neighbours on that curve; face node: 41×41 grids over ±1.5 and ±10 × shortest element edge in
//     its tangent plane, put back on the face), the element itself not inverted;
//   * "single-constrained": the same, refusing samples that break, on an element of the moved
//     node's one-ring, a constraint that held, the target where it passed, or validity;
//   * "joint-free": every free node of the element at once on a grid of ≤ 2·10^5 points, curve
//     nodes over their whole curve (a relaxation: chain neighbours may be pushed along too),
//     face nodes over ±1.5 and ±10 × shortest edge, two curve nodes of e on one open curve in
//     their order (no allowed move reorders a chain); "joint-own": the same keeping the element's
//     own constraints that held; "joint-in-intervals" (printed only): joint-free with every curve
//     node strictly between the arc positions of its neighbouring curve nodes (vertex nodes
//     are not in those lists, so a curve node next to a vertex may reach the curve's end);
//     "joint-valid" (printed only): joint-in-intervals keeping e's own held constraints and no
//     element of the free nodes' one-rings inverted (the other nodes unmoved).
// Classes: fixed (no free node); joint_unreachable (no sampled joint position makes the element
// pass — with curve nodes only, a proof up to the sampling that no allowed move fixes it);
// joint_unreachable_own_constraints (only positions breaking its own constraints do);
// single_unreachable_joint_reachable; blocked_by_target / _constraint / _inversion (a single-
// node move makes it pass alone, and the least severe refusal among those moves is that);
// missed (a refusal-free single-node move exists: the optimiser missed it); group_unreachable
// (replaces any of the reachable classes: the group of e — the other elements all of whose
// corners are free nodes of e or vertex nodes, so that nothing but e's free nodes moves them —
// passes now, and every sampled joint position that inverts none of {e} ∪ group and breaks
// none of their held constraints leaves one of them failing the target; e.g. a quad sharing its
// curve and face node with a quad whose other corners are two vertices: at most one of the two
// can pass. Claims share no element, so each is one more failure that stays);
// cluster_unreachable (replaces any reachable class that is left: see ClusterUnreachable).
// fixed, joint_unreachable, joint_unreachable_own_constraints, group_unreachable and
// cluster_unreachable are counted as out of reach; FailureClasses::claims lists the element set
// of each claim, so that another search can try to refute them.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <map>
#include <random>
#include <span>
#include <string>
#include <vector>

#include "Eigen/Geometry"
#include "core/optimise/local_smoother.h"
#include "core/optimise/nlopt_minimiser.h"
#include "core/quality/metrics.h"
#include "tests/optimise/case_check.h"

namespace shellsmooth::testing {

// Face-node sampling radii of the first-pass grids, in units of the element's shortest edge: a
// fine grid near the node and a coarse one far out. That reach is too short next to a tiny
// edge, so every claim must also survive AllCanPass, whose face samples reach ± 10 × the mean
// edge of the node's elements.
inline constexpr double kFaceReach[] = {1.5, 10.0};

struct FailureClasses {
  std::map<std::string, int> classes;  // class name -> elements
  std::map<std::string, int> dims;     // "V1C2F1" -> elements
  int failing = 0;                     // elements failing the target
  int out_of_reach = 0;                // fixed + joint_unreachable(+_own_constraints) + group
  std::vector<int32_t> out_of_reach_elements;  // their indices, ascending
  // The element set of each claim, disjoint: every allowed state of the mesh has a failing
  // element in each ({e} for the per-element classes, {e} ∪ group, a cluster).
  std::vector<std::vector<int32_t>> claims;
};

struct ClassifyOptions {
  bool verbose = false;  // a line per failing element and per cluster tried
  // ClusterUnreachable with face nodes too (2 parameters each, sampled within ± 10 mean edges
  // of the node's elements). Off by default: such claims depend more on the sampling
  // (casting_ribs_large after global smoothing, 97 failing: 19 cluster claims at 1× the samples
  // per node, with or without whole-face samples; 17 at 2× with them), while the curve-only ones
  // were the same at 1× and 2×.
  bool face_node_clusters = false;
  double cluster_sampling = 1.0;  // × the samples per node of ClusterUnreachable's search
  // AllCanPass: a face node's depth-first samples also cover its whole face, at up to this many
  // facet centroids and corners (0: only the ± 10 mean edge grids around where it is).
  int whole_face_samples = 0;
  std::vector<int32_t> cluster_only;  // non-empty: cluster claims for these elements only
};

struct FailureAnalyser {
  const ShellMesh& mesh;
  const MeshBinding& binding;
  const LocalSmoothOptions& options;
  const quality::Thresholds& thresholds;
  const std::vector<Vec3>& normals;
  std::vector<std::vector<int32_t>> ring;  // node -> elements
  std::vector<uint32_t> held;
  std::vector<bool> passed;

  double Value(quality::Metric m, int32_t e, const std::vector<Vec3>& x) const {
    const int nc = mesh.NumCorners(e);
    std::array<Vec3, 4> c;
    for (int k = 0; k < nc; ++k) c[k] = x[mesh.element_nodes[e][k]];
    return MetricValue(m, quality::Corners(c.data(), nc), normals[e]);
  }
  bool Inverted(int32_t e, const std::vector<Vec3>& x) const {
    const int nc = mesh.NumCorners(e);
    std::array<Vec3, 4> c;
    for (int k = 0; k < nc; ++k) c[k] = x[mesh.element_nodes[e][k]];
    return quality::IsInverted(quality::Corners(c.data(), nc), normals[e]);
  }
  // Constraint ci as it applies to an element of nc corners (triangles: the triangle angle
  // limits of `thresholds` unless overridden, as RunLocalSmoothing applies them).
  MetricBound BoundOn(size_t ci, int nc) const {
    return ConstraintBoundFor(options.constraints[ci], nc, thresholds);
  }
  bool OwnConstraintsHold(int32_t e, const std::vector<Vec3>& x) const {
    return HeldViolation(e, x) == 0.0;
  }
  // Sum of the relative violations of e's held constraints at x (0 exactly when they all hold).
  double HeldViolation(int32_t e, const std::vector<Vec3>& x) const {
    const int nc = mesh.NumCorners(e);
    double total = 0.0;
    for (size_t ci = 0; ci < options.constraints.size(); ++ci) {
      if ((held[e] & (1u << ci)) == 0) continue;
      const MetricBound b = BoundOn(ci, nc);
      const double v = Value(b.metric, e, x);
      if (!b.Holds(v)) {
        total += std::max(std::abs(v - b.value) / std::max(std::abs(b.value), 1e-12), 1e-300);
      }
    }
    return total;
  }
  // Sets `ring`, `held` (= held_constraints) and `passed` (triangles pass: the target is taper).
  void Fill(std::vector<uint32_t> held_constraints) {
    ring.assign(mesh.NumNodes(), {});
    for (int32_t e = 0; e < mesh.NumElements(); ++e) {
      for (int k = 0; k < mesh.NumCorners(e); ++k) ring[mesh.element_nodes[e][k]].push_back(e);
    }
    held = std::move(held_constraints);
    passed.resize(mesh.NumElements());
    for (int32_t e = 0; e < mesh.NumElements(); ++e) {
      passed[e] = mesh.NumCorners(e) == 3 ||
                  options.target.Holds(Value(options.target.metric, e, mesh.xyz));
    }
  }
  // 0: allowed; 1: a one-ring element that passed the target fails; 2: a constraint that held
  // fails; 3: a one-ring element is inverted.
  int RingCheck(int32_t node, const std::vector<Vec3>& x) const {
    int worst = 0;
    for (int32_t e : ring[node]) {
      if (Inverted(e, x)) return 3;
      const int nc = mesh.NumCorners(e);
      if (!OwnConstraintsHold(e, x)) worst = std::max(worst, 2);
      if (passed[e] && (nc == 4 || quality::AppliesToTriangles(options.target.metric)) &&
          !options.target.Holds(Value(options.target.metric, e, x))) {
        worst = std::max(worst, 1);
      }
    }
    return worst;
  }
};

// `held_at_start`: HeldConstraints of the local stage's input (the mesh the count of failures
// fixed is measured from). Every allowed move sequence from there keeps those; an element may
// end in any state of the constraints it failed there, so a claim made with them bounds what any
// optimiser obeying the rules could reach from the start, not only from `mesh`.
inline constexpr int kClusterDims = 5;  // parameters of N: 1 per curve node, 2 per face node

// Whether an allowed position of the free nodes `nodes` makes every element of `cluster` (whose
// corners are all in `nodes` or on B-rep vertices) pass: each node anywhere on its curve (two
// nodes of one open curve in their order) or within ± 10 mean edges of its elements of where it
// is on its face; allowed = no element of the cluster inverted or breaking a constraint held on the
// stage's input. Searched (1) depth first over samples per node (at most kClusterDims
// parameters), a branch cut as soon as an element it decides fails or is not allowed; (2) by
// COBYLA from the 16 allowed samples of a coarser grid with the least total excess over the
// target's threshold; (3) by COBYLA on a soft form (the excess plus, per element not allowed,
// 1 + its relative violation) from 64 random starts (`seed`). False: none found.
// `also_allowed`: elements that need not pass but must be allowed there too (corners outside
// `nodes` stay where they are). `found_at`: when given and a position was found, the nodes' points
// there (empty when true is returned without one: a node's entity has no locator, or nothing
// allowed was sampled).
inline bool AllCanPass(const FailureAnalyser& a, const std::vector<int32_t>& nodes,
                       const std::vector<int32_t>& cluster, const ClassifyOptions& co,
                       unsigned seed, const std::vector<int32_t>& also_allowed = {},
                       std::vector<Vec3>* found_at = nullptr) {
  const ShellMesh& mesh = a.mesh;
  const MeshBinding& binding = a.binding;
  const MetricBound& target = a.options.target;
  const PreparedGeometry& g = binding.geometry();
  auto is_curve = [&](int32_t n) { return binding.locations()[n].dim == EntityDim::kCurve; };
  auto excess = [&](int32_t f, const std::vector<Vec3>& z) {
    if (mesh.NumCorners(f) == 3 && !quality::AppliesToTriangles(target.metric)) return 0.0;
    const double v = a.Value(target.metric, f, z);
    if (target.Holds(v)) return 0.0;
    return std::max(std::abs(v - target.value), 1e-12);
  };
  for (int32_t n : nodes) {  // an entity without a locator cannot be searched: assume it can
    const NodeLocation& l = binding.locations()[n];
    if (l.dim == EntityDim::kCurve ? g.index.curve(l.entity) == nullptr
                                   : g.index.face(l.entity) == nullptr) {
      return true;
    }
  }
  std::vector<Vec3> x = mesh.xyz;
  auto allowed = [&](int32_t f) { return !a.Inverted(f, x) && a.OwnConstraintsHold(f, x); };
  // Per node: its parameters (curve node: arc length; face node: (u, v) in its tangent plane
  // at the node, put back on the face) and samples of them.
  struct NodeSamples {
    const CurveLocator* curve = nullptr;
    const FaceLocator* face = nullptr;
    int32_t facet = -1;
    Vec3 x0, e1, e2;      // face node: where it is and its tangent axes
    int32_t order_curve;  // the open curve whose order a curve node keeps, else -1
    double s0 = 0.0;      // curve node: arc position now
    double reach = 0.0;   // face node: the largest |u|, |v| sampled
    std::vector<std::array<double, 2>> param;
    std::vector<Vec3> point;
    int dims() const { return curve != nullptr ? 1 : 2; }
    Vec3 Place(const double* q) const {
      if (curve != nullptr) return curve->AtArcLength(q[0]).point;
      return face->Closest(x0 + q[0] * e1 + q[1] * e2, facet).point;
    }
  };
  // `per_scale` samples per scale for a curve node, `side` × `side` for a face node.
  auto samples = [&](int per_scale, int side, bool whole_face = false) {
    std::vector<NodeSamples> ns;
    for (int32_t n : nodes) {
      const NodeLocation& l = binding.locations()[n];
      NodeSamples q;
      q.order_curve = -1;
      // Sizes around the node: the shortest and the mean edge of its elements (a node next to
      // a tiny edge may still move by about its elements' ordinary size).
      double h = 1e300, mean = 0.0;
      int edges = 0;
      Vec3 normal = Vec3::Zero();
      for (int32_t f : a.ring[n]) {
        const int nc = mesh.NumCorners(f);
        normal += a.normals[f];
        for (int k = 0; k < nc; ++k) {
          const double len =
              (mesh.xyz[mesh.element_nodes[f][k]] - mesh.xyz[mesh.element_nodes[f][(k + 1) % nc]])
                  .norm();
          h = std::min(h, len);
          mean += len;
          ++edges;
        }
      }
      mean /= std::max(edges, 1);
      const double scales[] = {1.5 * h, kFaceReach[0] * mean, kFaceReach[1] * mean};
      if (l.dim == EntityDim::kCurve) {
        const CurveLocator* cl = g.index.curve(l.entity);
        if (cl == nullptr) continue;  // excluded above
        q.curve = cl;
        q.order_curve = cl->closed() ? -1 : l.entity;
        q.s0 = cl->ArcLength(l.segment, l.tau);
        for (int i = 0; i < per_scale; ++i)
          q.param.push_back({cl->Length() * (i + 0.5) / per_scale, 0.0});
        for (const double w : {3.0 * h, 3.0 * mean}) {
          for (int i = 0; i < per_scale; ++i) {
            const double si = q.s0 + w * (2.0 * i / (per_scale - 1) - 1.0);
            if (si > 0.0 && si < cl->Length()) q.param.push_back({si, 0.0});
          }
        }
      } else {
        q.face = g.index.face(l.entity);
        q.facet = l.facet;
        q.x0 = mesh.xyz[n];
        const Vec3 nrm = normal.normalized();
        q.e1 = nrm.unitOrthogonal();
        q.e2 = nrm.cross(q.e1);
        q.reach = scales[2];
        for (const double r : scales) {
          for (int i = 0; i < side; ++i) {
            for (int j = 0; j < side; ++j) {
              q.param.push_back(
                  {r * (2.0 * i / (side - 1) - 1.0), r * (2.0 * j / (side - 1) - 1.0)});
            }
          }
        }
      }
      for (const auto& pr : q.param) q.point.push_back(q.Place(pr.data()));
      if (q.face != nullptr && whole_face && co.whole_face_samples > 0) {
        // The whole face, coarsely: facet centroids and corners, evenly strided (parameters: the
        // point's tangent-plane coordinates, a start for the continuous searches only).
        const int32_t nf = q.face->NumFacets();
        const int32_t stride = std::max<int32_t>(1, 4 * nf / co.whole_face_samples);
        for (int32_t f = 0; f < nf; f += stride) {
          const auto& c = q.face->Corners(f);
          for (const Vec3& p : {Vec3((c[0] + c[1] + c[2]) / 3.0), c[0], c[1], c[2]}) {
            const Vec3 d = p - q.x0;
            q.param.push_back({d.dot(q.e1), d.dot(q.e2)});
            q.point.push_back(p);
          }
        }
      }
      ns.push_back(std::move(q));
    }
    return ns;
  };
  // Curve node k keeps its order with the nodes before it (parameters s, one per node).
  auto ordered = [&](const std::vector<NodeSamples>& ns, const std::vector<double>& s, size_t k) {
    for (size_t p = 0; p < k; ++p) {
      if (ns[k].order_curve >= 0 && ns[p].order_curve == ns[k].order_curve &&
          (s[p] - s[k]) * (ns[p].s0 - ns[k].s0) <= 0.0) {
        return false;
      }
    }
    return true;
  };
  int dims = 0;
  for (int32_t n : nodes) dims += is_curve(n) ? 1 : 2;
  // The elements of `cluster` / `also_allowed` decided once nodes 0..k are placed (not before).
  auto by_last_node = [&](const std::vector<int32_t>& elements) {
    std::vector<std::vector<int32_t>> decided(nodes.size());
    for (int32_t f : elements) {
      size_t last = 0;
      for (int c = 0; c < mesh.NumCorners(f); ++c) {
        const auto it = std::find(nodes.begin(), nodes.end(), mesh.element_nodes[f][c]);
        if (it != nodes.end()) last = std::max(last, static_cast<size_t>(it - nodes.begin()));
      }
      decided[last].push_back(f);
    }
    return decided;
  };
  const std::vector<std::vector<int32_t>> decided = by_last_node(cluster);
  const std::vector<std::vector<int32_t>> decided_allowed = by_last_node(also_allowed);
  auto record = [&]() {
    if (found_at != nullptr) {
      found_at->clear();
      for (int32_t n : nodes) found_at->push_back(x[n]);
    }
  };
  bool pass = false;
  if (dims <= kClusterDims) {  // (1) depth first over the samples
    const double xs = co.cluster_sampling;
    const std::vector<NodeSamples> ns = dims <= 2   ? samples(1000 * xs, 41 * xs, true)
                                        : dims <= 4 ? samples(120 * xs, 15 * xs, true)
                                                    : samples(60 * xs, 11 * xs, true);
    std::vector<double> s(nodes.size());
    auto search = [&](auto&& self, size_t k) -> bool {
      bool found = false;
      for (size_t i = 0; i < ns[k].param.size() && !found; ++i) {
        s[k] = ns[k].param[i][0];
        if (!ordered(ns, s, k)) continue;
        x[nodes[k]] = ns[k].point[i];
        bool ok = true;
        for (int32_t f : decided[k]) ok = ok && allowed(f) && excess(f, x) == 0.0;
        for (int32_t f : decided_allowed[k]) ok = ok && allowed(f);
        found = ok && (k + 1 == nodes.size() || self(self, k + 1));
        if (found && k + 1 == nodes.size()) record();
      }
      x[nodes[k]] = mesh.xyz[nodes[k]];
      return found;
    };
    pass = search(search, 0);
  }
  if (!pass) {  // (2) COBYLA from the best samples of a coarser grid
    const std::vector<NodeSamples> ns = dims <= 2   ? samples(300, 15)
                                        : dims == 3 ? samples(40, 7)
                                        : dims == 4 ? samples(15, 5)
                                        : dims <= 6 ? samples(7, 3)
                                                    : samples(4, 2);
    std::vector<double> first(nodes.size());  // first parameter of each node
    // Total excess of the cluster at parameters q (concatenated), or -1 when not allowed.
    auto evaluate = [&](std::span<const double> q, const std::vector<size_t>* at) {
      double total = 0.0;
      for (size_t k = 0, o = 0; k < nodes.size(); o += ns[k].dims(), ++k) {
        first[k] = q[o];
        if (!ordered(ns, first, k)) total = -1.0;
        x[nodes[k]] = at != nullptr ? ns[k].point[(*at)[k]] : ns[k].Place(q.data() + o);
      }
      for (size_t i = 0; i < cluster.size() && total >= 0.0; ++i) {
        total = allowed(cluster[i]) ? total + excess(cluster[i], x) : -1.0;
      }
      for (size_t i = 0; i < also_allowed.size() && total >= 0.0; ++i) {
        if (!allowed(also_allowed[i])) total = -1.0;
      }
      if (total == 0.0) record();
      for (int32_t n : nodes) x[n] = mesh.xyz[n];
      return total;
    };
    std::vector<size_t> idx(nodes.size(), 0);
    std::vector<double> q(dims);
    std::vector<std::pair<double, std::vector<double>>> best;  // the 16 lowest, ascending
    while (true) {
      for (size_t k = 0, o = 0; k < nodes.size(); o += ns[k].dims(), ++k) {
        for (int d = 0; d < ns[k].dims(); ++d) q[o + d] = ns[k].param[idx[k]][d];
      }
      const double t = evaluate(q, &idx);
      if (t >= 0.0 && (best.size() < 16 || t < best.back().first)) {
        if (best.size() == 16) best.pop_back();
        best.insert(std::upper_bound(best.begin(), best.end(), t,
                                     [](double v, const auto& b) { return v < b.first; }),
                    {t, q});
      }
      size_t k = 0;
      while (k < nodes.size() && ++idx[k] == ns[k].param.size()) idx[k++] = 0;
      if (k == nodes.size()) break;
    }
    std::vector<double> lo(dims), hi(dims);
    for (size_t k = 0, o = 0; k < nodes.size(); o += ns[k].dims(), ++k) {
      if (ns[k].curve != nullptr) {
        lo[o] = 0.0;
        hi[o] = ns[k].curve->Length();
      } else {
        lo[o] = lo[o + 1] = -ns[k].reach;
        hi[o] = hi[o + 1] = ns[k].reach;
      }
    }
    pass = best.empty();  // nothing allowed was sampled: no claim
    for (size_t b = 0; b < best.size() && !pass; ++b) {
      optimise::NloptOptions no;
      no.max_evaluations = 400;
      no.xtol_abs = 1e-9;
      no.ftol_rel = 0.0;
      auto f = [&](std::span<const double> y) {
        const double v = evaluate(y, nullptr);
        return v < 0.0 ? 1e30 : v;
      };
      auto res =
          optimise::MinimiseNlopt(optimise::NloptMethod::kCobyla, f, best[b].second, lo, hi, no);
      pass = res.ok() && res->fx == 0.0;
    }
    // (3) COBYLA on a soft form from random starts (over the whole box, and near where the
    // nodes are): the excess plus, per element not allowed, 1 + the relative violation of
    // its held constraints, so that the search may cross positions that are not allowed.
    auto soft = [&](std::span<const double> y) {
      double total = 0.0;
      for (size_t k = 0, o = 0; k < nodes.size(); o += ns[k].dims(), ++k) {
        first[k] = y[o];
        if (!ordered(ns, first, k)) total += 1.0;
        x[nodes[k]] = ns[k].Place(y.data() + o);
      }
      for (int32_t f : cluster) {
        total += excess(f, x);
        if (!allowed(f)) total += 1.0 + a.HeldViolation(f, x);
      }
      for (int32_t f : also_allowed) {
        if (!allowed(f)) total += 1.0 + a.HeldViolation(f, x);
      }
      for (int32_t n : nodes) x[n] = mesh.xyz[n];
      return total;
    };
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    for (int start = 0; start < 64 && !pass; ++start) {
      std::vector<double> y(dims);
      for (size_t k = 0, o = 0; k < nodes.size(); o += ns[k].dims(), ++k) {
        for (int d = 0; d < ns[k].dims(); ++d) {
          double l = lo[o + d], u = hi[o + d];
          if (start % 2 == 1) {  // near where the node is
            const double c = ns[k].curve != nullptr ? ns[k].s0 : 0.0;
            const double w = 0.2 * (u - l);
            l = std::max(l, c - w);
            u = std::min(u, c + w);
          }
          y[o + d] = l + (u - l) * unit(rng);
        }
      }
      optimise::NloptOptions no;
      no.max_evaluations = 300;
      no.xtol_abs = 1e-9;
      no.ftol_rel = 0.0;
      auto res = optimise::MinimiseNlopt(optimise::NloptMethod::kCobyla, soft, y, lo, hi, no);
      pass = res.ok() && evaluate(res->x, nullptr) == 0.0;
    }
  }
  return pass;
}

// Cluster claim for the failing element e whose free nodes are all curve nodes. A partner of e
// is an element sharing a free node with e whose free nodes are curve nodes too. For one
// partner, then for two, N = the free nodes of e and the partners (at most kClusterNodes) and
// C = the elements every corner of which is in N or on a B-rep vertex, so that N's positions
// alone decide C's elements. When C shares no element with an earlier claim and no allowed
// position of N — each node anywhere on its curve, two nodes of one open curve in their order,
// no element of C inverted or breaking a constraint that held on the stage's input — makes
// every element of C pass, then one element of C fails in every allowed state: a failure that
// stays, counted on e, and C is marked claimed. (E.g. a quad V V C C sharing a curve node with
// a quad V V C C at taper 0.4999: neither passes without the other failing.) The positions
// are searched (1) on samples per node, over the whole curve and densely within ± 3 shortest
// edges of where it is, depth first, a branch cut as soon as an element it decides fails or
// is not allowed; (2) then by COBYLA from the 16 allowed samples of a coarser grid with the
// least total excess over the target's threshold. Only when neither finds a position where all
// pass is the claim made: a proof up to that search (casting_ribs_large after global
// smoothing, curve nodes only: the same 7 claims at 1× and 2× the samples; at 0.5× one more,
// which 1× refutes).

inline bool ClusterUnreachable(const FailureAnalyser& a, int32_t e, std::vector<bool>& claimed,
                               const ClassifyOptions& co, std::vector<int32_t>& claim) {
  const bool verbose = co.verbose;
  const ShellMesh& mesh = a.mesh;
  const MeshBinding& binding = a.binding;
  const PreparedGeometry& g = binding.geometry();
  auto is_curve = [&](int32_t n) { return binding.locations()[n].dim == EntityDim::kCurve; };
  auto free_of = [&](int32_t f) {
    std::vector<int32_t> out;
    for (int k = 0; k < mesh.NumCorners(f); ++k) {
      const int32_t n = mesh.element_nodes[f][k];
      if (binding.locations()[n].dim != EntityDim::kVertex) out.push_back(n);
    }
    return out;
  };
  const std::vector<int32_t> fe = free_of(e);
  if (fe.empty()) return false;
  auto searchable = [&](int32_t f) {
    for (int32_t n : free_of(f)) {
      if (!co.face_node_clusters && !is_curve(n)) return false;
    }
    return true;
  };
  if (!searchable(e)) return false;
  std::vector<int32_t> partners;
  for (int32_t n : fe) {
    for (int32_t r : a.ring[n]) {
      if (r != e && searchable(r)) partners.push_back(r);
    }
  }
  std::sort(partners.begin(), partners.end());
  partners.erase(std::unique(partners.begin(), partners.end()), partners.end());
  // Whether every element of the cluster of `nodes` can pass (see above); false with the
  // cluster in `cluster` when no searched position makes them all pass.
  auto all_can_pass = [&](const std::vector<int32_t>& nodes, std::vector<int32_t>& cluster) {
    cluster.clear();
    for (int32_t n : nodes) {
      for (int32_t f : a.ring[n]) {
        bool inside = true;
        for (int k = 0; k < mesh.NumCorners(f) && inside; ++k) {
          const int32_t m = mesh.element_nodes[f][k];
          inside = binding.locations()[m].dim == EntityDim::kVertex ||
                   std::find(nodes.begin(), nodes.end(), m) != nodes.end();
        }
        if (inside) cluster.push_back(f);
      }
    }
    std::sort(cluster.begin(), cluster.end());
    cluster.erase(std::unique(cluster.begin(), cluster.end()), cluster.end());
    for (int32_t f : cluster) {
      if (claimed[f]) return true;  // not disjoint from an earlier claim: no claim
    }
    for (int32_t n : nodes) {  // an entity without a locator cannot be searched: no claim
      const NodeLocation& l = binding.locations()[n];
      if (l.dim == EntityDim::kCurve ? g.index.curve(l.entity) == nullptr
                                     : g.index.face(l.entity) == nullptr) {
        return true;
      }
    }
    return AllCanPass(a, nodes, cluster, co, static_cast<unsigned>(e));
  };
  std::vector<int32_t> cluster;
  auto try_nodes = [&](std::vector<int32_t> nodes, int32_t r1, int32_t r2) {
    for (int32_t r : {r1, r2}) {
      if (r < 0) continue;
      for (int32_t n : free_of(r)) {
        if (std::find(nodes.begin(), nodes.end(), n) == nodes.end()) nodes.push_back(n);
      }
    }
    int dims = 0;
    for (int32_t n : nodes) dims += is_curve(n) ? 1 : 2;
    if (dims > kClusterDims) return false;
    const bool pass = all_can_pass(nodes, cluster);
    if (verbose) {
      std::printf("    cluster of e%d with e%d%s: %zu nodes, %zu elements, %s\n", e, r1,
                  r2 >= 0 ? (" and e" + std::to_string(r2)).c_str() : "", nodes.size(),
                  cluster.size(), pass ? "all can pass" : "one always fails");
    }
    if (pass) return false;
    for (int32_t f : cluster) claimed[f] = true;
    claim = cluster;
    return true;
  };
  for (int32_t r : partners) {
    if (try_nodes(fe, r, -1)) return true;
  }
  for (size_t i = 0; i < partners.size(); ++i) {
    for (size_t j = i + 1; j < partners.size(); ++j) {
      if (try_nodes(fe, partners[i], partners[j])) return true;
    }
  }
  return false;
}

inline FailureClasses ClassifyFailures(const ShellMesh& mesh, const MeshBinding& binding,
                                       const std::vector<Vec3>& normals,
                                       std::vector<uint32_t> held_at_start,
                                       const ClassifyOptions& co = {}) {
  const bool verbose = co.verbose;
  const LocalSmoothOptions options;
  const quality::Thresholds thresholds;
  FailureAnalyser a{mesh, binding, options, thresholds, normals, {}, {}, {}};
  a.Fill(std::move(held_at_start));
  std::vector<Vec3> x = mesh.xyz;
  // Arc positions of the nodes on each curve.
  const PreparedGeometry& g = binding.geometry();
  std::map<int32_t, std::vector<double>> arcs;
  for (int32_t i = 0; i < mesh.NumNodes(); ++i) {
    const NodeLocation& l = binding.locations()[i];
    if (l.dim == EntityDim::kCurve) {
      arcs[l.entity].push_back(g.index.curve(l.entity)->ArcLength(l.segment, l.tau));
    }
  }
  for (auto& [c, v] : arcs) std::sort(v.begin(), v.end());
  // Arc-length interval between the curve node's neighbours on its curve (the curve's ends
  // where it has none).
  auto arc_interval = [&](const NodeLocation& l) {
    const CurveLocator* cl = g.index.curve(l.entity);
    const double s0 = cl->ArcLength(l.segment, l.tau);
    const std::vector<double>& v = arcs[l.entity];
    auto it = std::lower_bound(v.begin(), v.end(), s0);
    auto jt = std::upper_bound(v.begin(), v.end(), s0);
    return std::pair<double, double>{it != v.begin() ? *(it - 1) : 0.0,
                                     jt != v.end() ? *jt : cl->Length()};
  };
  // Unit tangent frame (e1, e2) at corner k of element e: e1 along the edge to corner k + 1.
  auto tangent_frame = [&](int32_t e, int k) {
    const int nc = mesh.NumCorners(e);
    const Vec3& nrm = normals[e];
    Vec3 e1 = mesh.xyz[mesh.element_nodes[e][(k + 1) % nc]] - mesh.xyz[mesh.element_nodes[e][k]];
    e1 = (e1 - e1.dot(nrm) * nrm).normalized();
    return std::pair<Vec3, Vec3>{e1, nrm.cross(e1)};
  };
  FailureClasses out;
  std::vector<bool> claimed(mesh.NumElements(), false);  // in the element set of a claim
  std::map<int32_t, std::string> class_of;               // failing element -> its class
  std::map<std::string, int>& classes = out.classes;
  std::map<std::string, int>& dims = out.dims;
  for (int32_t e = 0; e < mesh.NumElements(); ++e) {
    if (a.passed[e]) continue;
    const int nc = mesh.NumCorners(e);
    int nv = 0, ncv = 0, nf = 0;
    double h = 1e300;
    for (int k = 0; k < nc; ++k) {
      const int32_t n = mesh.element_nodes[e][k];
      const EntityDim d = binding.locations()[n].dim;
      nv += d == EntityDim::kVertex;
      ncv += d == EntityDim::kCurve;
      nf += d == EntityDim::kFace;
      h = std::min(h, (mesh.xyz[n] - mesh.xyz[mesh.element_nodes[e][(k + 1) % nc]]).norm());
    }
    dims["V" + std::to_string(nv) + "C" + std::to_string(ncv) + "F" + std::to_string(nf)]++;
    const double t0 = a.Value(options.target.metric, e, x);
    int inverted_near = 0;  // inverted elements among the one-rings of e's nodes (e included)
    {
      std::vector<int32_t> near;
      for (int k = 0; k < nc; ++k) {
        for (int32_t f : a.ring[mesh.element_nodes[e][k]]) near.push_back(f);
      }
      std::sort(near.begin(), near.end());
      near.erase(std::unique(near.begin(), near.end()), near.end());
      for (int32_t f : near) inverted_near += a.Inverted(f, x);
    }
    if (inverted_near > 0) dims["with_inverted_neighbourhood"]++;
    double best_free = t0, best_con = t0;
    int least_reason = 4;  // over samples where the element passes alone
    for (int k = 0; k < nc; ++k) {
      const int32_t n = mesh.element_nodes[e][k];
      const NodeLocation& l = binding.locations()[n];
      std::vector<Vec3> samples;
      if (l.dim == EntityDim::kCurve) {
        const CurveLocator* cl = g.index.curve(l.entity);
        const auto [lo, hi] = arc_interval(l);
        for (int i = 1; i < 400; ++i) samples.push_back(cl->AtArcLength(lo + (hi - lo) * i / 400.0).point);
      } else if (l.dim == EntityDim::kFace) {
        const FaceLocator* fl = g.index.face(l.entity);
        const auto [e1, e2] = tangent_frame(e, k);
        for (const double r : kFaceReach) {
          for (int i = -20; i <= 20; ++i) {
            for (int j = -20; j <= 20; ++j) {
              samples.push_back(
                  fl->Closest(mesh.xyz[n] + r * h * (i / 20.0) * e1 + r * h * (j / 20.0) * e2,
                              l.facet)
                      .point);
            }
          }
        }
      }
      const Vec3 saved = x[n];
      for (const Vec3& s : samples) {
        x[n] = s;
        if (a.Inverted(e, x)) continue;
        const double t = a.Value(options.target.metric, e, x);
        best_free = std::min(best_free, t);
        if (!options.target.Holds(t) && t >= best_con) continue;
        const int reason = a.RingCheck(n, x);
        if (options.target.Holds(t)) least_reason = std::min(least_reason, reason);
        if (t < best_con && reason == 0) best_con = t;
      }
      x[n] = saved;
    }
    // Joint reach of the element alone: every free node at once, on a grid (≤ 2e5 points);
    // curve nodes over the whole curve (chain neighbours may be pushed along too, so this is
    // a relaxation), face nodes over ±1.5 h and ±10 h in their tangent plane.
    double best_joint = best_free;
    double best_joint_own = t0;  // the same, keeping e's own constraints that held
    double best_joint_inside = best_free;  // joint-free, curve nodes between their neighbours
    double best_joint_valid = t0;  // joint-in-intervals, own constraints, one-rings not inverted
    std::vector<int32_t> group;    // elements moved only by e's free nodes (see below)
    int group_failing_now = 0;     // of those, failing now
    int best_group_failing = 1 << 30;  // fewest failing in {e} ∪ group over allowed samples
    if (ncv + nf > 0) {
      struct Free1 {
        int32_t node;
        std::vector<Vec3> samples;
        std::vector<bool> inside;  // curve sample between the node's arc-length neighbours
        int32_t curve = -1;        // open curve of a curve node, else -1
        double s0 = 0.0;           // its arc position now
        std::vector<double> arc;   // arc position of each sample (curve nodes)
      };
      std::vector<Free1> fr;
      const int free_dims = ncv + 2 * nf;
      const int res = std::max(3, static_cast<int>(std::pow(2e5, 1.0 / free_dims)));
      for (int k = 0; k < nc; ++k) {
        const int32_t n = mesh.element_nodes[e][k];
        const NodeLocation& l = binding.locations()[n];
        Free1 f{n, {}, {}, -1, 0.0, {}};
        if (l.dim == EntityDim::kCurve) {
          const CurveLocator* cl = g.index.curve(l.entity);
          const auto [lo, hi] = arc_interval(l);
          if (!cl->closed()) f.curve = l.entity;
          f.s0 = cl->ArcLength(l.segment, l.tau);
          for (int i = 0; i < res; ++i) {
            const double si = cl->Length() * (i + 0.5) / res;
            f.samples.push_back(cl->AtArcLength(si).point);
            f.inside.push_back(si > lo && si < hi);
            f.arc.push_back(si);
          }
        } else if (l.dim == EntityDim::kFace) {
          const FaceLocator* fl = g.index.face(l.entity);
          const auto [e1, e2] = tangent_frame(e, k);
          const int side = std::max(2, res);
          for (const double r : kFaceReach) {
            for (int i = 0; i < side; ++i) {
              for (int j = 0; j < side; ++j) {
                const double u = r * h * (2.0 * i / (side - 1) - 1.0);
                const double v = r * h * (2.0 * j / (side - 1) - 1.0);
                f.samples.push_back(fl->Closest(mesh.xyz[n] + u * e1 + v * e2, l.facet).point);
              }
            }
          }
        } else {
          continue;
        }
        fr.push_back(std::move(f));
      }
      // No allowed move changes the order of the nodes along an open curve, so two free nodes
      // of e on one open curve keep their order (a necessary condition; closed curves are not
      // checked, which only widens the relaxation).
      auto keeps_order = [&](const std::vector<size_t>& at) {
        for (size_t p = 0; p < fr.size(); ++p) {
          for (size_t q = p + 1; q < fr.size(); ++q) {
            if (fr[p].curve < 0 || fr[p].curve != fr[q].curve) continue;
            if ((fr[p].arc[at[p]] - fr[q].arc[at[q]]) * (fr[p].s0 - fr[q].s0) <= 0.0) return false;
          }
        }
        return true;
      };
      // The group of e: the other elements every corner of which is a free node of e or a
      // B-rep vertex node, so that only e's free nodes move them.
      for (const Free1& f : fr) {
        for (int32_t r : a.ring[f.node]) {
          if (r == e) continue;
          bool only = true;
          for (int k = 0; k < mesh.NumCorners(r) && only; ++k) {
            const int32_t m = mesh.element_nodes[r][k];
            bool of_e = binding.locations()[m].dim == EntityDim::kVertex;
            for (const Free1& g2 : fr) of_e = of_e || g2.node == m;
            only = of_e;
          }
          if (only) group.push_back(r);
        }
      }
      std::sort(group.begin(), group.end());
      group.erase(std::unique(group.begin(), group.end()), group.end());
      auto fails_target = [&](int32_t r, const std::vector<Vec3>& z) {
        return (mesh.NumCorners(r) == 4 || quality::AppliesToTriangles(options.target.metric)) &&
               !options.target.Holds(a.Value(options.target.metric, r, z));
      };
      for (int32_t r : group) group_failing_now += !a.passed[r];
      std::vector<size_t> idx(fr.size(), 0);
      std::vector<Vec3> y = x;
      while (true) {
        for (size_t i = 0; i < fr.size(); ++i) y[fr[i].node] = fr[i].samples[idx[i]];
        if (keeps_order(idx) && !a.Inverted(e, y)) {
          const double t = a.Value(options.target.metric, e, y);
          best_joint = std::min(best_joint, t);
          bool inside = true;
          for (size_t q = 0; q < fr.size(); ++q) {
            if (!fr[q].inside.empty() && !fr[q].inside[idx[q]]) inside = false;
          }
          if (inside) best_joint_inside = std::min(best_joint_inside, t);
          if (t < best_joint_own && a.OwnConstraintsHold(e, y)) best_joint_own = t;
          if (!group.empty() && best_group_failing > 0 && a.OwnConstraintsHold(e, y)) {
            bool allowed = true;  // no group element inverted or breaking a held constraint
            int count = !options.target.Holds(t);
            for (int32_t r : group) {
              if (a.Inverted(r, y) || !a.OwnConstraintsHold(r, y)) {
                allowed = false;
                break;
              }
              count += fails_target(r, y);
            }
            if (allowed) best_group_failing = std::min(best_group_failing, count);
          }
          if (t < best_joint_valid && inside && a.OwnConstraintsHold(e, y)) {
            bool valid = true;  // no element of the free nodes' one-rings inverted
            for (const Free1& f : fr) {
              for (int32_t r : a.ring[f.node]) valid = valid && !a.Inverted(r, y);
            }
            if (valid) best_joint_valid = t;
          }
        }
        size_t i = 0;
        while (i < fr.size() && ++idx[i] == fr[i].samples.size()) idx[i++] = 0;
        if (i == fr.size()) break;
      }
    }
    std::string cls;
    if (ncv + nf == 0) {
      cls = "fixed";
    } else if (options.target.Holds(best_con)) {
      cls = "missed";
    } else if (options.target.Holds(best_free) && !options.target.Holds(best_joint_own)) {
      cls = "joint_unreachable_own_constraints";
    } else if (options.target.Holds(best_free)) {
      cls = least_reason == 1   ? "blocked_by_target"
            : least_reason == 2 ? "blocked_by_constraint"
                                : "blocked_by_inversion";
    } else {
      cls = !options.target.Holds(best_joint)       ? "joint_unreachable"
            : !options.target.Holds(best_joint_own) ? "joint_unreachable_own_constraints"
                                                    : "single_unreachable_joint_reachable";
    }
    // A per-element claim must survive the search of AllCanPass too (the joint grid above has
    // as few as 11 points per parameter with two face nodes; measured on casting_ribs_large, a
    // V1C1F2 quad claimed here passed after a further optimiser run).
    if (cls == "joint_unreachable" || cls == "joint_unreachable_own_constraints") {
      std::vector<int32_t> free_nodes;
      for (int k = 0; k < nc; ++k) {
        const int32_t n = mesh.element_nodes[e][k];
        if (binding.locations()[n].dim != EntityDim::kVertex) free_nodes.push_back(n);
      }
      if (AllCanPass(a, free_nodes, {e}, co, static_cast<unsigned>(e))) {
        cls = "single_unreachable_joint_reachable";
      }
    }
    // Group-unreachable: e could pass, but not together with its group: every allowed sampled
    // position of e's free nodes leaves an element of {e} ∪ group failing. Counted only when no
    // other element of the group fails now and the group shares no element with an earlier
    // claim, so that each claim is one more failure no allowed move sequence removes.
    if (cls != "fixed" && cls != "joint_unreachable" &&
        cls != "joint_unreachable_own_constraints" && !group.empty() && group_failing_now == 0 &&
        best_group_failing >= 1 && best_group_failing < (1 << 30)) {
      bool disjoint = !claimed[e];
      for (int32_t r : group) disjoint = disjoint && !claimed[r];
      std::vector<int32_t> free_nodes, members = group;
      members.push_back(e);
      std::sort(members.begin(), members.end());
      for (int k = 0; k < nc; ++k) {
        const int32_t n = mesh.element_nodes[e][k];
        if (binding.locations()[n].dim != EntityDim::kVertex) free_nodes.push_back(n);
      }
      if (disjoint && !AllCanPass(a, free_nodes, members, co, static_cast<unsigned>(e))) {
        cls = "group_unreachable";
        claimed[e] = true;
        for (int32_t r : group) claimed[r] = true;
        out.claims.push_back(members);
      }
    }
    classes[cls]++;
    class_of[e] = cls;
    if (cls == "fixed" || cls == "joint_unreachable" ||
        cls == "joint_unreachable_own_constraints" || cls == "group_unreachable") {
      ++out.out_of_reach;
      out.out_of_reach_elements.push_back(e);
      if (cls != "group_unreachable") {
        claimed[e] = true;
        out.claims.push_back({e});
      }
    }
    ++out.failing;
    if (verbose) {
      std::printf(
          "  e%d V%dC%dF%d taper %.3f single-free %.3f single-constrained %.3f "
          "joint-free %.3f joint-own-constraints %.3f joint-in-intervals %.3f "
          "joint-valid %.3f inverted-near %d group %zu fewest-failing-in-group %d %s\n",
          e, nv, ncv, nf, t0, best_free, best_con, best_joint, best_joint_own, best_joint_inside,
          best_joint_valid, inverted_near, group.size(),
          best_group_failing < (1 << 30) ? best_group_failing : -1, cls.c_str());
    }
  }
  // Cluster claims (see ClusterUnreachable) for the elements still counted as reachable.
  for (auto& [e, cls] : class_of) {
    if (claimed[e]) continue;
    if (!co.cluster_only.empty() &&
        std::find(co.cluster_only.begin(), co.cluster_only.end(), e) == co.cluster_only.end()) {
      continue;
    }
    std::vector<int32_t> claim;
    if (!ClusterUnreachable(a, e, claimed, co, claim)) continue;
    out.claims.push_back(std::move(claim));
    classes[cls]--;
    if (classes[cls] == 0) classes.erase(cls);
    classes["cluster_unreachable"]++;
    ++out.out_of_reach;
    out.out_of_reach_elements.push_back(e);
  }
  std::sort(out.out_of_reach_elements.begin(), out.out_of_reach_elements.end());
  return out;
}

// A stronger local search than the smoother's, to tell whether the failures it leaves are local
// optima. Per pass: for every failing element e (in index order), N = e's free nodes, then (with
// `add_neighbour_node`) N plus one free node of an element sharing a node with e, each in turn
// (at most 6 parameters); AllCanPass searches N's positions where e and every element touching
// N that passes now pass, and every other element touching N is allowed (not inverted, the
// constraints it holds now kept). Found: the nodes move there (on their curves / faces), and no
// node of an element touching N moves again in this pass. The mesh is bound again between
// passes; passes end when one fixes nothing or after `max_passes`. Returns the elements fixed
// per pass. The smoother's own refusal rules (KeepsEdges) are not applied.
inline absl::StatusOr<std::vector<int>> StrongRepair(
    ShellMesh& mesh, std::shared_ptr<const PreparedGeometry> geometry,
    const std::vector<Vec3>& normals, const ClassifyOptions& co, bool add_neighbour_node,
    int max_passes = 4) {
  const LocalSmoothOptions options;
  const quality::Thresholds thresholds;
  std::vector<int> fixed_per_pass;
  for (int pass = 0; pass < max_passes; ++pass) {
    absl::StatusOr<MeshBinding> binding = MeshBinding::Bind(mesh, geometry);
    if (!binding.ok()) return binding.status();
    FailureAnalyser a{mesh, *binding, options, thresholds, normals, {}, {}, {}};
    a.Fill(HeldConstraints(mesh, options, thresholds, normals));
    auto is_free = [&](int32_t n) { return binding->locations()[n].dim != EntityDim::kVertex; };
    std::vector<bool> touched(mesh.NumNodes(), false);
    std::vector<Vec3> next = mesh.xyz;
    int fixed = 0;
    for (int32_t e = 0; e < mesh.NumElements(); ++e) {
      if (a.passed[e]) continue;
      std::vector<int32_t> own;
      for (int k = 0; k < mesh.NumCorners(e); ++k) {
        if (is_free(mesh.element_nodes[e][k])) own.push_back(mesh.element_nodes[e][k]);
      }
      if (own.empty()) continue;
      std::vector<std::vector<int32_t>> node_sets{own};
      if (add_neighbour_node) {
        std::vector<int32_t> seen = own;
        for (int32_t n : own) {
          for (int32_t f : a.ring[n]) {
            for (int k = 0; k < mesh.NumCorners(f); ++k) {
              const int32_t m = mesh.element_nodes[f][k];
              if (!is_free(m) || std::find(seen.begin(), seen.end(), m) != seen.end()) continue;
              seen.push_back(m);
              node_sets.push_back(own);
              node_sets.back().push_back(m);
            }
          }
        }
      }
      for (const std::vector<int32_t>& nodes : node_sets) {
        int dims = 0;
        bool clear = true;
        for (int32_t n : nodes) {
          dims += binding->locations()[n].dim == EntityDim::kCurve ? 1 : 2;
          clear = clear && !touched[n];
        }
        if (!clear || dims > 6) continue;
        std::vector<int32_t> must_pass{e}, must_be_allowed;
        for (int32_t n : nodes) {
          for (int32_t f : a.ring[n]) {
            if (std::find(must_pass.begin(), must_pass.end(), f) != must_pass.end() ||
                std::find(must_be_allowed.begin(), must_be_allowed.end(), f) !=
                    must_be_allowed.end()) {
              continue;
            }
            (a.passed[f] ? must_pass : must_be_allowed).push_back(f);
          }
        }
        std::vector<Vec3> at;
        if (!AllCanPass(a, nodes, must_pass, co, static_cast<unsigned>(e), must_be_allowed, &at) ||
            at.size() != nodes.size()) {
          continue;
        }
        for (size_t i = 0; i < nodes.size(); ++i) next[nodes[i]] = at[i];
        for (int32_t n : nodes) {
          for (int32_t f : a.ring[n]) {
            for (int k = 0; k < mesh.NumCorners(f); ++k) touched[mesh.element_nodes[f][k]] = true;
          }
        }
        ++fixed;
        if (co.verbose) std::printf("  strong repair: e%d with %zu nodes\n", e, nodes.size());
        break;
      }
    }
    mesh.xyz = std::move(next);
    fixed_per_pass.push_back(fixed);
    if (fixed == 0) break;
  }
  return fixed_per_pass;
}

}  // namespace shellsmooth::testing
