// Classification of the elements failing the target (default taper < 0.5, default constraints)
// of a locally smoothed mesh (a research tool, not used by the product), by what any allowed node
// move could still do for them (which failures are out of reach). The taper of an element depends
// on its own corners only, so per failing element:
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

#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "core/geometry/mesh_binding.h"
#include "core/geometry/prepared_geometry.h"
#include "core/mesh/shell_mesh.h"
#include "core/optimise/local_smoother.h"
#include "core/quality/metrics.h"

namespace shellsmooth::diagnostics {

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

// Per element: which constraint bounds hold (bit i), in force as RunLocalSmoothing applies them.
std::vector<uint32_t> HeldConstraints(const ShellMesh& mesh, const LocalSmoothOptions& options,
                                      const quality::Thresholds& thresholds,
                                      const std::vector<Vec3>& normals);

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
bool AllCanPass(const FailureAnalyser& a, const std::vector<int32_t>& nodes,
                const std::vector<int32_t>& cluster, const ClassifyOptions& co, unsigned seed,
                const std::vector<int32_t>& also_allowed = {},
                std::vector<Vec3>* found_at = nullptr);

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

bool ClusterUnreachable(const FailureAnalyser& a, int32_t e, std::vector<bool>& claimed,
                        const ClassifyOptions& co, std::vector<int32_t>& claim);

// Classifies the elements failing the target (LocalSmoothOptions{} defaults) of `mesh` (see
// the file comment).
FailureClasses ClassifyFailures(const ShellMesh& mesh, const MeshBinding& binding,
                                const std::vector<Vec3>& normals,
                                std::vector<uint32_t> held_at_start,
                                const ClassifyOptions& co = {});

// A stronger local search than the smoother's, to tell whether the failures it leaves are local
// optima. Per pass: for every failing element e (in index order), N = e's free nodes, then (with
// `add_neighbour_node`) N plus one free node of an element sharing a node with e, each in turn
// (at most 6 parameters); AllCanPass searches N's positions where e and every element touching
// N that passes now pass, and every other element touching N is allowed (not inverted, the
// constraints it holds now kept). Found: the nodes move there (on their curves / faces), and no
// node of an element touching N moves again in this pass. The mesh is bound again between
// passes; passes end when one fixes nothing or after `max_passes`. Returns the elements fixed
// per pass. The smoother's own refusal rules (KeepsEdges) are not applied.
absl::StatusOr<std::vector<int>> StrongRepair(ShellMesh& mesh,
                                              std::shared_ptr<const PreparedGeometry> geometry,
                                              const std::vector<Vec3>& normals,
                                              const ClassifyOptions& co, bool add_neighbour_node,
                                              int max_passes = 4);

}  // namespace shellsmooth::diagnostics
