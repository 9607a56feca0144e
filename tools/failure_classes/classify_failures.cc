// ClassifyFailures and ClusterUnreachable (tools/failure_classes/failure_classes.h).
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
#include "absl/strings/str_cat.h"
#include "core/optimise/local_smoother.h"
#include "core/optimise/nlopt_minimiser.h"
#include "core/quality/metrics.h"
#include "tools/failure_classes/failure_classes.h"

namespace shellsmooth::diagnostics {

bool ClusterUnreachable(const FailureAnalyser& a, int32_t e, std::vector<bool>& claimed,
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

namespace {

// What the sampled moves of one failing element reach (see the file comment).
struct ElementReach {
  int nc = 0, nv = 0, ncv = 0, nf = 0;  // corners; vertex, curve, face nodes
  double h = 1e300;                     // shortest edge
  double t0 = 0.0;                      // target value now
  int inverted_near = 0;  // inverted elements among the one-rings of e's nodes (e included)
  double best_free = 0.0, best_con = 0.0;
  int least_reason = 4;  // over samples where the element passes alone
  double best_joint = 0.0;
  double best_joint_own = 0.0;       // the same, keeping e's own constraints that held
  double best_joint_inside = 0.0;    // joint-free, curve nodes between their neighbours
  double best_joint_valid = 0.0;     // joint-in-intervals, own constraints, one-rings not inverted
  std::vector<int32_t> group;        // elements moved only by e's free nodes (see FindGroup)
  int group_failing_now = 0;         // of those, failing now
  int best_group_failing = 1 << 30;  // fewest failing in {e} ∪ group over allowed samples
};

// The samples of one free node of the element in the joint grid.
struct Free1 {
  int32_t node;
  std::vector<Vec3> samples;
  std::vector<bool> inside;  // curve sample between the node's arc-length neighbours
  int32_t curve = -1;        // open curve of a curve node, else -1
  double s0 = 0.0;           // its arc position now
  std::vector<double> arc;   // arc position of each sample (curve nodes)
};

// ClassifyFailures in steps: per failing element its census, single-node reach, joint reach,
// class and group claim; then the cluster claims.
class Classifier {
 public:
  Classifier(const ShellMesh& mesh_in, const MeshBinding& binding_in,
             const std::vector<Vec3>& normals_in, std::vector<uint32_t> held_at_start,
             const ClassifyOptions& co_in)
      : mesh(mesh_in),
        binding(binding_in),
        normals(normals_in),
        co(co_in),
        verbose(co_in.verbose),
        a{mesh_in, binding_in, options, thresholds, normals_in, {}, {}, {}},
        x(mesh_in.xyz),
        g(binding_in.geometry()),
        claimed(mesh_in.NumElements(), false) {
    a.Fill(std::move(held_at_start));
    // Arc positions of the nodes on each curve.
    for (int32_t i = 0; i < mesh.NumNodes(); ++i) {
      const NodeLocation& l = binding.locations()[i];
      if (l.dim == EntityDim::kCurve) {
        arcs[l.entity].push_back(g.index.curve(l.entity)->ArcLength(l.segment, l.tau));
      }
    }
    for (auto& [c, v] : arcs) std::sort(v.begin(), v.end());
  }

  FailureClasses Run() {
    for (int32_t e = 0; e < mesh.NumElements(); ++e) {
      if (a.passed[e]) continue;
      ElementReach reach;
      Census(e, reach);
      SingleReach(e, reach);
      JointReach(e, reach);
      std::string cls = Decide(e, reach);
      GroupClaim(e, reach, cls);
      Record(e, reach, cls);
    }
    std::map<std::string, int>& classes = out.classes;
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

 private:
  // Arc-length interval between the curve node's neighbours on its curve (the curve's ends
  // where it has none).
  std::pair<double, double> ArcInterval(const NodeLocation& l) {
    const CurveLocator* cl = g.index.curve(l.entity);
    const double s0 = cl->ArcLength(l.segment, l.tau);
    const std::vector<double>& v = arcs[l.entity];
    auto it = std::lower_bound(v.begin(), v.end(), s0);
    auto jt = std::upper_bound(v.begin(), v.end(), s0);
    return std::pair<double, double>{it != v.begin() ? *(it - 1) : 0.0,
                                     jt != v.end() ? *jt : cl->Length()};
  }
  // Unit tangent frame (e1, e2) at corner k of element e: e1 along the edge to corner k + 1.
  std::pair<Vec3, Vec3> TangentFrame(int32_t e, int k) const {
    const int nc = mesh.NumCorners(e);
    const Vec3& nrm = normals[e];
    Vec3 e1 = mesh.xyz[mesh.element_nodes[e][(k + 1) % nc]] - mesh.xyz[mesh.element_nodes[e][k]];
    e1 = (e1 - e1.dot(nrm) * nrm).normalized();
    return std::pair<Vec3, Vec3>{e1, nrm.cross(e1)};
  }

  // Node dimensions, shortest edge, target value, inverted neighbours.
  void Census(int32_t e, ElementReach& reach) {
    std::map<std::string, int>& dims = out.dims;
    const int nc = reach.nc = mesh.NumCorners(e);
    int& nv = reach.nv;
    int& ncv = reach.ncv;
    int& nf = reach.nf;
    double& h = reach.h;
    for (int k = 0; k < nc; ++k) {
      const int32_t n = mesh.element_nodes[e][k];
      const EntityDim d = binding.locations()[n].dim;
      nv += d == EntityDim::kVertex;
      ncv += d == EntityDim::kCurve;
      nf += d == EntityDim::kFace;
      h = std::min(h, (mesh.xyz[n] - mesh.xyz[mesh.element_nodes[e][(k + 1) % nc]]).norm());
    }
    dims[absl::StrCat("V", nv, "C", ncv, "F", nf)]++;
    reach.t0 = a.Value(options.target.metric, e, x);
    int& inverted_near = reach.inverted_near;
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
  }

  // Single-node moves: the element alone (best_free), and refusing what the smoother refuses
  // (best_con, least_reason).
  void SingleReach(int32_t e, ElementReach& reach) {
    const int nc = reach.nc;
    const double h = reach.h;
    double& best_free = reach.best_free;
    double& best_con = reach.best_con;
    int& least_reason = reach.least_reason;
    best_free = best_con = reach.t0;
    for (int k = 0; k < nc; ++k) {
      const int32_t n = mesh.element_nodes[e][k];
      const NodeLocation& l = binding.locations()[n];
      std::vector<Vec3> samples;
      if (l.dim == EntityDim::kCurve) {
        const CurveLocator* cl = g.index.curve(l.entity);
        const auto [lo, hi] = ArcInterval(l);
        for (int i = 1; i < 400; ++i)
          samples.push_back(cl->AtArcLength(lo + (hi - lo) * i / 400.0).point);
      } else if (l.dim == EntityDim::kFace) {
        const FaceLocator* fl = g.index.face(l.entity);
        const auto [e1, e2] = TangentFrame(e, k);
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
  }

  // Joint reach of the element alone: every free node at once, on a grid (≤ 2e5 points);
  // curve nodes over the whole curve (chain neighbours may be pushed along too, so this is
  // a relaxation), face nodes over ±1.5 h and ±10 h in their tangent plane.
  void JointReach(int32_t e, ElementReach& reach) {
    reach.best_joint = reach.best_free;
    reach.best_joint_own = reach.t0;
    reach.best_joint_inside = reach.best_free;
    reach.best_joint_valid = reach.t0;
    if (reach.ncv + reach.nf == 0) return;
    const std::vector<Free1> fr = FreeSamples(e, reach);
    FindGroup(e, fr, reach);
    GridSearch(e, fr, reach);
  }

  std::vector<Free1> FreeSamples(int32_t e, const ElementReach& reach) {
    const int nc = reach.nc, ncv = reach.ncv, nf = reach.nf;
    const double h = reach.h;
    std::vector<Free1> fr;
    const int free_dims = ncv + 2 * nf;
    const int res = std::max(3, static_cast<int>(std::pow(2e5, 1.0 / free_dims)));
    for (int k = 0; k < nc; ++k) {
      const int32_t n = mesh.element_nodes[e][k];
      const NodeLocation& l = binding.locations()[n];
      Free1 f{n, {}, {}, -1, 0.0, {}};
      if (l.dim == EntityDim::kCurve) {
        const CurveLocator* cl = g.index.curve(l.entity);
        const auto [lo, hi] = ArcInterval(l);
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
        const auto [e1, e2] = TangentFrame(e, k);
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
    return fr;
  }

  // The group of e: the other elements every corner of which is a free node of e or a
  // B-rep vertex node, so that only e's free nodes move them.
  void FindGroup(int32_t e, const std::vector<Free1>& fr, ElementReach& reach) const {
    std::vector<int32_t>& group = reach.group;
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
  }

  void GridSearch(int32_t e, const std::vector<Free1>& fr, ElementReach& reach) const {
    const std::vector<int32_t>& group = reach.group;
    int& group_failing_now = reach.group_failing_now;
    int& best_group_failing = reach.best_group_failing;
    double& best_joint = reach.best_joint;
    double& best_joint_own = reach.best_joint_own;
    double& best_joint_inside = reach.best_joint_inside;
    double& best_joint_valid = reach.best_joint_valid;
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

  // The class from the reach; a per-element claim must survive AllCanPass.
  std::string Decide(int32_t e, const ElementReach& reach) const {
    const int nc = reach.nc, ncv = reach.ncv, nf = reach.nf, least_reason = reach.least_reason;
    const double best_con = reach.best_con, best_free = reach.best_free;
    const double best_joint = reach.best_joint, best_joint_own = reach.best_joint_own;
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
    return cls;
  }

  void GroupClaim(int32_t e, const ElementReach& reach, std::string& cls) {
    const int nc = reach.nc;
    const std::vector<int32_t>& group = reach.group;
    const int group_failing_now = reach.group_failing_now;
    const int best_group_failing = reach.best_group_failing;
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
  }

  void Record(int32_t e, const ElementReach& reach, const std::string& cls) {
    std::map<std::string, int>& classes = out.classes;
    const ElementReach& r = reach;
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
          e, r.nv, r.ncv, r.nf, r.t0, r.best_free, r.best_con, r.best_joint, r.best_joint_own,
          r.best_joint_inside, r.best_joint_valid, r.inverted_near, r.group.size(),
          r.best_group_failing < (1 << 30) ? r.best_group_failing : -1, cls.c_str());
    }
  }

  const ShellMesh& mesh;
  const MeshBinding& binding;
  const std::vector<Vec3>& normals;
  const ClassifyOptions& co;
  const bool verbose;
  const LocalSmoothOptions options;
  const quality::Thresholds thresholds;
  FailureAnalyser a;
  std::vector<Vec3> x;
  const PreparedGeometry& g;
  std::map<int32_t, std::vector<double>> arcs;
  FailureClasses out;
  std::vector<bool> claimed;                // in the element set of a claim
  std::map<int32_t, std::string> class_of;  // failing element -> its class
};

}  // namespace

FailureClasses ClassifyFailures(const ShellMesh& mesh, const MeshBinding& binding,
                                const std::vector<Vec3>& normals,
                                std::vector<uint32_t> held_at_start, const ClassifyOptions& co) {
  return Classifier(mesh, binding, normals, std::move(held_at_start), co).Run();
}

}  // namespace shellsmooth::diagnostics
