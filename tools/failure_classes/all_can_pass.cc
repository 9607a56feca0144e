// AllCanPass (tools/failure_classes/failure_classes.h).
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
#include "tools/failure_classes/failure_classes.h"

namespace shellsmooth::diagnostics {

bool AllCanPass(const FailureAnalyser& a, const std::vector<int32_t>& nodes,
                const std::vector<int32_t>& cluster, const ClassifyOptions& co, unsigned seed,
                const std::vector<int32_t>& also_allowed, std::vector<Vec3>* found_at) {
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

}  // namespace shellsmooth::diagnostics
