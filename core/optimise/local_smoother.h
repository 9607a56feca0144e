// Local optimisation smoothing (paper §5, Algorithms 2–3; docs/algorithms.md §4 and §7): moves
// the nodes of elements failing a target metric, one node at a time, to minimise the target over
// the node's one-ring under constraints, keeping every node on its geometry entity.
//
// Algorithm 2 (outer loop, up to options.iterations): collect the elements failing
// options.target (MetricBound::Holds false; a quad-only target such as taper applies to quads
// only); stop when none; optimise every node of the failing elements — face nodes first, then
// curve nodes; nodes on B-rep vertices never move.
//
// Algorithm 3 (one node):
// * face node: tangent plane from the angle-weighted normal of the one-ring (each element's
//   corner normal at the node, weighted by the corner angle, oriented by the element's reference
//   normal); orthographic projection of the one-ring; search space = the projected one-ring
//   (a fan of triangles around the node, quads split at the node); Powell in (u, v) with the
//   exact feasible λ-interval of each line; a candidate (u, v) → barycentric in its fan triangle
//   → 3D → closest point on the node's face facets (FaceLocator, previous facet as hint).
// * curve node: the straight line prev → next when the three nodes are nearly collinear
//   (|a×b|/(|a||b|) < 1e-3), else the circle through prev / node / next (docs/algorithms.md §4.3);
//   Brent on t ∈ (ε, T − ε); the candidate is put back on the curve polyline
//   (CurveLocator::ClosestNear, the node's segment as hint, jump tolerance = local size) and is
//   refused unless it stays strictly between prev and next along the curve.
//
// Objective. The "badness" of an element is b = v − I for a lower-is-better target and I − v
// for a higher-is-better one, with I the metric's ideal value (taper, warp: 0; aspect ratio,
// distortion, scaled Jacobian: 1; skew: 90; min/max angle: 90 for quads, 60 for triangles);
// min_edge_length (no ideal) uses b = threshold / v. So b ≥ 0 and decreases as the element
// improves. Iterations minimise Σ_ring b² (eq. 16; for taper exactly
// Σ taper²); the last iteration (options.iterations − 1), and every iteration after the
// count phase below stalled (or after Σ b² stalled when count_objective is off), minimise
// max_ring b (eq. 17; for taper the worst taper). The loop stops with "no_progress" when a
// worst-value iteration moves no node.
//
// Count objective and joint moves (beyond the paper, whose goal is the fewest elements failing):
// once an iteration with Σ b² removes fewer than 5 % of the failures, the following iterations
// minimise, per node, the count objective
//   f = 1e4 · (failing one-ring elements) + Σ_failing (b − b_threshold) + 1e-3 · Σ b²
// (a candidate raising the one-ring's failing count is refused; keep_passing does not apply, so
// a failure may move to an element where it can be fixed — the global sum of f decreases with
// every accepted move, so this cannot cycle). In those iterations, and in the eq. 17 ones after
// them, every element still failing then gets joint moves (LocalOptimiserSettings::joint_moves):
// all its free nodes together (when ≥ 3), then every pair (n, m) of a free node n of the element
// with another free node m of n's one-ring; each node in its own search space (face node: uv in
// its projected one-ring, put back on its face; curve node: arc length along its polyline,
// strictly between its chain neighbours, two chain neighbours of the set keeping their order),
// the count objective over the union of the one-rings, NLopt PRAXIS (docs/benchmarks.md
// "Joint-move method"). A joint move refuses
// what a single move does. When the count phase stalls, the schedule goes back to Σ b² and then
// the count objective again, with the repair search widened (LocalOptimiserSettings::restarts,
// restart_repair_samples / _reach); when it stalls again, it moves on to eq. 17; the last
// iteration is eq. 17.
//
// Repair moves ("clear the blocker", LocalOptimiserSettings::repair_moves): for every
// element e still failing after its joint moves, for the set S = each free node of e alone, then
// all its free nodes, then those with the free chain neighbours of its curve nodes:
//   (1) a grid of repair_samples points over the search boxes of S (each parameter within
//       ± repair_reach × the node's local size) finds where e alone passes (not inverted, its
//       held constraints kept); among those, the repair_candidates distinct points of least
//       harm to the one-rings of S under a soft objective — refusals (inversion, a held
//       constraint broken, e failing) cost 1e6 each plus 1e6 × their relative violation,
//       otherwise the count objective — are the starts, in order. No grid point: a PRAXIS
//       descent of e's own badness (repair_own_evaluations). None: no move.
//   (2) at a start, the blockers: one-ring elements of S inverted, breaking a constraint that
//       held, or failing the target they passed. Acceptable as it is: accepted.
//   (3) a joint move of S and the blockers' free nodes (≤ repair_max_nodes) from that start on
//       the soft objective: repair_sweeps node-by-node sweeps (COBYLA per node, only the moved
//       node's one-ring re-evaluated), then PRAXIS (repair_polish_evaluations); the end point is
//       accepted only under the hard rules of a joint move (count objective lower, nothing
//       refused). Refused: the blockers at the end point join (repair_levels times) and (3)
//       runs again from there.
// Chain neighbours a → b both in a joint set share the interval between their outer
// neighbours (joint_chain_intervals), their order kept.
// Work skipped (skip_unchanged, exact): the joint and repair moves around an element whose moves
// were all refused, while no node they read has moved since (the nodes within 2 +
// repair_levels rings of the element's nodes, and the chain neighbours of the ring inside).
//
// What each part of this schedule earns, the variants tried and not kept, and which of the
// failures left are out of reach of any allowed move: docs/benchmarks.md "Local stage".
//
// Constraints (extreme barrier: the objective is 1e30 for a refused candidate): a candidate is
// refused if a one-ring element becomes inverted (quality::IsInverted with its reference normal
// from ComputeReferenceNormals, computed once), a constraint bound that held on a one-ring element
// before the move now fails (constraints never regress; with
// LocalSmoothOptions::constraints_never_worse, also one that failed gets worse), or (outside the
// count phase) a one-ring element that passed the target now fails it, or a one-ring element would
// make the mesh fail a fresh MeshBinding::Bind: a corner not being moved lies farther from its
// entity than the default location tolerance (1 %) of the element's shortest edge (the global
// stage's Hermite lift leaves curve nodes off their polylines by up to 0.5 % of their shortest
// element edge at the time; a move that shortened an edge next to one could make the output
// unreadable by a second run; cost: docs/benchmarks.md "Local stage"), or a one-ring element's
// shortest edge would fall below its floor (LocalSmoothOptions::min_edge_ratio). Angle constraints
// on triangles use the triangle angle limits of `thresholds` (Thresholds::For(metric, 3)) unless
// that angle threshold was overridden; a min_edge_length bound is an ordinary constraint. A move is
// accepted only if the objective decreased (relative 1e-9). Hence (with
// LocalOptimiserSettings::keep_passing, the default, and in the count phase by its refusal rule)
// the number of failing elements never increases from one iteration to the next.
//
// Criteria sets (LocalSmoothOptions::criteria; docs/algorithms.md §7.12): "failing" is failing
// any criterion that applies, b is the element's quality index (core/quality/criteria.h), the
// excess of a failing element is Σ over its failing criteria of weight × (penalty − 1), and every
// criterion an element meets before a move is a bound in force on it (as a held constraint, in
// every phase). Without a set, everything is as written above.
//
// Consistency: every moved node gets its new NodeLocation (curve segment / τ, or facet /
// barycentric λ, distance 0) and mesh.xyz = the located point.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "absl/status/statusor.h"
#include "core/common/cancellation.h"
#include "core/common/progress.h"
#include "core/geometry/mesh_binding.h"
#include "core/mesh/shell_mesh.h"
#include "core/optimise/brent.h"
#include "core/optimise/failure_causes.h"
#include "core/optimise/local_options.h"
#include "core/optimise/nlopt_minimiser.h"
#include "core/optimise/powell.h"
#include "core/quality/quality_report.h"

namespace shellsmooth {

struct LocalSmoothStats {
  int edge_optimisations = 0, face_optimisations = 0;  // node optimisations run
  int edge_moves = 0, face_moves = 0;                  // of those, accepted moves
  int joint_optimisations = 0, joint_moves = 0;        // joint (and repair) optimisations, accepted
  double t_joint_optimisation = 0.0;                   // s
  // Of the joint ones, the repair moves (LocalOptimiserSettings::repair_moves).
  int repair_optimisations = 0, repair_moves = 0;
  double t_repair = 0.0;                                                       // s
  double t_edge_optimisation = 0.0, t_face_optimisation = 0.0, t_total = 0.0;  // s
  long long evaluations = 0;  // objective evaluations over all optimisations
  std::vector<ProgressEvent> iterations;  // stage "local": iteration 0 = before, then one per
                                          // iteration with the failing count after it
  std::string stop_reason;  // "no_failures", "max_iterations", "no_progress"
  int failing_before = 0, failing_after = 0;  // elements failing the target (or any criterion)
  // Why each element still failing fails (failure_causes.h), element index and cause, for the
  // first kMaxDiagnosedFailures of them in index order; `undiagnosed` counts the rest.
  std::vector<std::pair<int32_t, FailureCause>> causes;
  int undiagnosed = 0;
  double t_diagnose = 0.0;  // s, included in t_total
};

// At most this many failing elements are diagnosed (each costs about one repair search).
inline constexpr int kMaxDiagnosedFailures = 5000;

// The optimiser used per node: Powell-Brent (the default, with exact bounded line searches,
// docs/algorithms.md §4.1–4.3), or NLopt's BOBYQA / COBYLA / PRAXIS (§4.4), kept for comparison
// (docs/benchmarks.md "Per-node optimiser"). The joint moves always use
// LocalOptimiserSettings::joint_method.
enum class LocalOptimiser { kPowellBrent, kNloptBobyqa, kNloptCobyla, kNloptPraxis };

struct LocalOptimiserSettings {
  LocalOptimiser optimiser = LocalOptimiser::kPowellBrent;
  // Powell/Brent: λ is in units of the local element size (initial directions = the tangent
  // axes scaled by it; the curve parameter is scaled likewise).
  optimise::PowellOptions powell{4, 1e-4, 120, optimise::BrentOptions{1e-3, 0.0, 30}};
  optimise::BrentOptions brent{1e-3, 0.0, 40};
  optimise::NloptOptions nlopt{1e-3, 1e-4, 120, 0.0};
  // Refuse candidates that make a one-ring element fail the target that passed before (the
  // failing count then never increases; off, counts may go up and down: docs/benchmarks.md
  // "Per-node optimiser").
  bool keep_passing = true;
  // After the Σ b² objective stalls, minimise the count objective
  // 1e4 · (failing one-ring elements) + Σ_failing (b − b_threshold) + 1e-3 · Σ b², refusing a
  // candidate that raises the one-ring's failing count (keep_passing does not apply: an element
  // that passed may fail if another one is fixed, so a failure can move to where it is fixable).
  bool count_objective = true;
  // Times the schedule goes back to Σ b² when the count objective stalls (then the count
  // objective again), the repair search widened to restart_repair_samples grid points over
  // ± restart_repair_reach × the local size: the Σ b² iterations (keep_passing) move the nodes
  // of the elements still failing without failing their neighbours, which the count phase had
  // left at the threshold, and the count phase after them fixes more (≥ 0; docs/benchmarks.md
  // "Local stage").
  int restarts = 1;
  int restart_repair_samples = 2000;  // repair_samples from the first restart on
  double restart_repair_reach = 3.0;  // repair_reach from the first restart on
  // In count-objective iterations, after the single-node passes: joint moves of node pairs
  // around every element still failing (see RunLocalSmoothing), with joint_method.
  bool joint_moves = true;
  optimise::NloptMethod joint_method = optimise::NloptMethod::kPraxis;
  optimise::NloptOptions joint{1e-3, 1e-6, 200, 0.0};
  // Skip the joint (and repair) moves around an element when all of them were refused and no
  // node they depend on has moved since (exact: the moves are deterministic).
  bool skip_unchanged = true;
  // Repair moves (see RunLocalSmoothing) for every element still failing after the joint moves.
  bool repair_moves = true;
  int repair_samples = 400;            // grid points over the search boxes of the set S
  int repair_samples_per_axis = 400;   // at most, per parameter
  // Best distinct grid points tried as starts, in order (points within 1.5 grid steps of a
  // better one are not distinct; ≥ 1; docs/benchmarks.md "Local stage").
  int repair_candidates = 2;
  double repair_reach = 1.5;           // sampled box: ± this × the node's local size
  int repair_own_evaluations = 200;    // no grid point: descent of e's own badness (0: none)
  int repair_max_nodes = 10;           // nodes of one joint repair move
  int repair_levels = 1;               // times the blockers at a refused end point join
  int repair_sweeps = 3;               // joint repair move: node-by-node sweeps first (0: none)
  int repair_block_evaluations = 30;   // per node and sweep (COBYLA)
  int repair_polish_evaluations = 10;  // the joint method after the sweeps (≤ 0: joint)
  bool repair_chain = true;            // a last repair set: e's free nodes + their chain neighbours
  bool joint_chain_intervals = true;   // chain neighbours of a joint set share their interval
};

// Runs Algorithm 2 on `mesh` (bound by `binding`, which must have been made from this mesh).
// Errors: InvalidArgument when the mesh and binding disagree in size or the reference normals
// cannot be computed (named element / face); CANCELLED when `cancel` fires (the mesh is then
// valid, partially optimised).
absl::StatusOr<LocalSmoothStats> RunLocalSmoothing(ShellMesh& mesh, MeshBinding& binding,
                                                   const LocalSmoothOptions& options,
                                                   const quality::Thresholds& thresholds,
                                                   const ProgressSink& progress,
                                                   const CancellationToken* cancel);
absl::StatusOr<LocalSmoothStats> RunLocalSmoothing(ShellMesh& mesh, MeshBinding& binding,
                                                   const LocalSmoothOptions& options,
                                                   const quality::Thresholds& thresholds,
                                                   const ProgressSink& progress,
                                                   const CancellationToken* cancel,
                                                   const LocalOptimiserSettings& settings);

// Value of metric m of one element (the quality/metrics.h functions).
double MetricValue(quality::Metric m, quality::Corners p, const Vec3& n_ref);

// Constraint c as it applies to an element of `corners` corners: on triangles, a min / max angle
// bound is the triangle angle limit of `th` (Thresholds::For(metric, 3)) unless that angle
// threshold was overridden; otherwise c itself.
MetricBound ConstraintBoundFor(const MetricBound& c, int corners, const quality::Thresholds& th);

// Number of elements of `mesh` failing `target` (only elements it applies to).
int CountFailing(const ShellMesh& mesh, const MetricBound& target,
                 const std::vector<Vec3>& reference_normals);

// Indices of the elements of `mesh` failing `target` (only elements it applies to), ascending.
std::vector<int32_t> FailingElements(const ShellMesh& mesh, const MetricBound& target,
                                     const std::vector<Vec3>& reference_normals);

// Worst value of target.metric over the elements it applies to: the largest for a kLess bound,
// the smallest for kGreater; NaN when it applies to none.
double WorstTargetValue(const ShellMesh& mesh, const MetricBound& target,
                        const std::vector<Vec3>& reference_normals);

}  // namespace shellsmooth
