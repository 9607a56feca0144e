// The local stage's schedule, the paper's Algorithm 2 (core/optimise/local_smoother.h): the
// objective per iteration, the single-node passes over the nodes of the failing elements, the
// joint (and repair) moves, and when to stop.
#include "core/optimise/local_smoother.h"

#include <algorithm>
#include <utility>
#include <vector>

#include "absl/strings/str_cat.h"
#include "core/common/status_macros.h"
#include "core/optimise/local_smoother_state.h"
#include "core/quality/reference_normals.h"

namespace shellsmooth {
namespace {

using local_smoothing::Clock;
using local_smoothing::Objective;
using local_smoothing::Smoother;

absl::Status CheckInputs(const ShellMesh& mesh, const MeshBinding& binding,
                         const LocalSmoothOptions& options) {
  if (binding.locations().size() != mesh.xyz.size()) {
    return absl::InvalidArgumentError(
        absl::StrCat("RunLocalSmoothing: the binding has ", binding.locations().size(),
                     " node locations but the mesh has ", mesh.xyz.size(), " nodes"));
  }
  RETURN_IF_ERROR(ValidateLocalSmoothOptions(options));
  if (!options.reference_min_edge.empty() &&
      options.reference_min_edge.size() != static_cast<size_t>(mesh.NumElements())) {
    return absl::InvalidArgumentError(absl::StrCat(
        "RunLocalSmoothing: reference_min_edge has ", options.reference_min_edge.size(),
        " values but the mesh has ", mesh.NumElements(), " elements"));
  }
  if (options.move_limit != nullptr && options.move_limit->NumNodes() != mesh.NumNodes()) {
    return absl::InvalidArgumentError(
        absl::StrCat("RunLocalSmoothing: move limit of ", options.move_limit->NumNodes(),
                     " nodes for a mesh of ", mesh.NumNodes()));
  }
  for (int32_t v : options.fixed_nodes) {
    if (v < 0 || v >= mesh.NumNodes()) {
      return absl::InvalidArgumentError(absl::StrCat("RunLocalSmoothing: fixed node index ", v,
                                                     " outside [0, ", mesh.NumNodes(), ")"));
    }
  }
  return absl::OkStatus();
}

absl::Status Cancelled() { return absl::CancelledError("local smoothing cancelled"); }

// The face nodes and the curve nodes of the elements `failing` that are not fixed, each
// ascending and distinct.
void NodesOf(const ShellMesh& mesh, const MeshBinding& binding, const Smoother& smoother,
             const std::vector<int32_t>& failing, std::vector<int32_t>& face_nodes,
             std::vector<int32_t>& edge_nodes) {
  face_nodes.clear();
  edge_nodes.clear();
  for (int32_t e : failing) {
    const auto& en = mesh.element_nodes[e];
    for (int k = 0; k < local_smoothing::Corners(en); ++k) {
      if (smoother.Fixed(en[k])) continue;
      const EntityDim dim = binding.locations()[en[k]].dim;
      if (dim == EntityDim::kFace) face_nodes.push_back(en[k]);
      if (dim == EntityDim::kCurve) edge_nodes.push_back(en[k]);
    }
  }
  for (auto* v : {&face_nodes, &edge_nodes}) {
    std::sort(v->begin(), v->end());
    v->erase(std::unique(v->begin(), v->end()), v->end());
  }
}

// One single-node pass: `optimise` on every node, counted into optimisations / moves; returns
// the number of nodes moved. CANCELLED when `cancel` fires (checked every 64 nodes).
absl::StatusOr<int> NodePass(Smoother& smoother, bool (Smoother::*optimise)(int32_t),
                             const std::vector<int32_t>& nodes, int& optimisations, int& moves,
                             const CancellationToken* cancel) {
  int moved = 0;
  for (size_t i = 0; i < nodes.size(); ++i) {
    if ((i & 63) == 63 && IsCancelled(cancel)) return Cancelled();
    ++optimisations;
    if ((smoother.*optimise)(nodes[i])) {
      ++moved;
      ++moves;
    }
  }
  return moved;
}

// Joint (and repair) moves around every element failing now; returns the number accepted.
absl::StatusOr<int> JointPass(Smoother& smoother, LocalSmoothStats& stats,
                              const CancellationToken* cancel) {
  int moved = 0;
  for (int32_t e : smoother.FailingElements()) {
    if (IsCancelled(cancel)) return Cancelled();
    const int m = smoother.OptimiseJointAround(e, stats.joint_optimisations);
    moved += m;
    stats.joint_moves += m;
  }
  return moved;
}

// Objective schedule: Σ b² (eq. 16) until an iteration does not reduce the failing count by
// 5 %, then the count objective (when enabled) until it stalls, back to Σ b² with the repair
// search widened (settings.restarts times), then the worst value (eq. 17).
struct Schedule {
  Objective phase = Objective::kSum;
  int restarts = 0;  // times the schedule went back from the count objective to Σ b²

  // After an iteration that took the failing count from `previous` to `now`.
  void Advance(size_t now, size_t previous, const LocalOptimiserSettings& settings,
               LocalOptimiserSettings& active, Smoother& smoother) {
    // The objective has stalled: move on to the next of the schedule (each fixes elements the
    // previous one no longer reaches).
    const bool stalled = phase == Objective::kSum ? now * 20 > previous * 19  // < 5 % fewer
                                                  : now >= previous;
    if (!stalled) return;
    if (phase == Objective::kSum && settings.count_objective) {
      phase = Objective::kCount;
    } else if (phase == Objective::kCount && restarts < settings.restarts) {
      ++restarts;
      phase = Objective::kSum;
      active.repair_samples = settings.restart_repair_samples;
      active.repair_reach = settings.restart_repair_reach;
      smoother.ForgetRefusals();
    } else {
      phase = Objective::kWorst;
    }
  }
};

// One iteration of Algorithm 2 with `objective`: face nodes, then curve nodes, then (outside
// the Σ b² phase) the joint moves. Returns the number of accepted moves.
absl::StatusOr<int> Iterate(Smoother& smoother, const ShellMesh& mesh, const MeshBinding& binding,
                            const std::vector<int32_t>& failing, Objective objective,
                            const LocalOptimiserSettings& settings, LocalSmoothStats& stats,
                            const CancellationToken* cancel) {
  smoother.set_objective(objective);
  std::vector<int32_t> face_nodes, edge_nodes;
  NodesOf(mesh, binding, smoother, failing, face_nodes, edge_nodes);
  int moved = 0;
  Clock::time_point t0 = Clock::now();
  ASSIGN_OR_RETURN(const int face_moved,
                   NodePass(smoother, &Smoother::OptimiseFaceNode, face_nodes,
                            stats.face_optimisations, stats.face_moves, cancel));
  moved += face_moved;
  Clock::time_point t1 = Clock::now();
  stats.t_face_optimisation += SecondsBetween(t0, t1);
  ASSIGN_OR_RETURN(const int edge_moved,
                   NodePass(smoother, &Smoother::OptimiseEdgeNode, edge_nodes,
                            stats.edge_optimisations, stats.edge_moves, cancel));
  moved += edge_moved;
  Clock::time_point t2 = Clock::now();
  stats.t_edge_optimisation += SecondsBetween(t1, t2);
  if (objective != Objective::kSum && settings.joint_moves) {
    ASSIGN_OR_RETURN(const int joint_moved, JointPass(smoother, stats, cancel));
    moved += joint_moved;
    stats.t_joint_optimisation += SecondsBetween(t2, Clock::now());
  }
  return moved;
}

}  // namespace

absl::StatusOr<LocalSmoothStats> RunLocalSmoothing(ShellMesh& mesh, MeshBinding& binding,
                                                   const LocalSmoothOptions& options,
                                                   const quality::Thresholds& thresholds,
                                                   const ProgressSink& progress,
                                                   const CancellationToken* cancel) {
  return RunLocalSmoothing(mesh, binding, options, thresholds, progress, cancel,
                           LocalOptimiserSettings{});
}

absl::StatusOr<LocalSmoothStats> RunLocalSmoothing(ShellMesh& mesh, MeshBinding& binding,
                                                   const LocalSmoothOptions& options,
                                                   const quality::Thresholds& thresholds,
                                                   const ProgressSink& progress,
                                                   const CancellationToken* cancel,
                                                   const LocalOptimiserSettings& settings) {
  const Clock::time_point start = Clock::now();
  RETURN_IF_ERROR(CheckInputs(mesh, binding, options));
  ASSIGN_OR_RETURN(std::vector<Vec3> normals,
                   quality::ComputeReferenceNormals(mesh, binding.geometry().brep));
  LocalOptimiserSettings active = settings;  // the repair search widens at a restart
  Smoother smoother(mesh, binding, options, thresholds, active, std::move(normals));
  LocalSmoothStats stats;
  auto emit = [&](int iteration, int failing) {
    ProgressEvent ev;
    ev.stage = "local";
    ev.iteration = iteration;
    ev.failing = failing;
    smoother.CountCriteria(ev.criteria_failing, ev.quality_index);
    ev.elapsed_s = SecondsBetween(start, Clock::now());
    stats.iterations.push_back(ev);
    if (progress) progress(ev);
  };
  std::vector<int32_t> failing = smoother.FailingElements();
  stats.failing_before = static_cast<int>(failing.size());
  emit(0, stats.failing_before);
  stats.stop_reason = "max_iterations";
  // The last iteration always uses eq. 17.
  Schedule schedule;
  for (int it = 0; it < options.iterations; ++it) {
    if (failing.empty()) {
      stats.stop_reason = "no_failures";
      break;
    }
    if (IsCancelled(cancel)) return Cancelled();
    const Objective objective =
        it == options.iterations - 1 ? Objective::kWorst : schedule.phase;
    ASSIGN_OR_RETURN(const int moved,
                     Iterate(smoother, mesh, binding, failing, objective, settings, stats, cancel));
    const size_t failing_previous = failing.size();
    failing = smoother.FailingElements();
    emit(it + 1, static_cast<int>(failing.size()));
    if (moved == 0 && objective == Objective::kWorst) {
      stats.stop_reason = failing.empty() ? "no_failures" : "no_progress";
      break;
    }
    schedule.Advance(failing.size(), failing_previous, settings, active, smoother);
  }
  if (failing.empty()) stats.stop_reason = "no_failures";
  stats.failing_after = static_cast<int>(failing.size());
  stats.evaluations = smoother.evaluations();
  stats.repair_optimisations = smoother.repair_optimisations();
  stats.repair_moves = smoother.repair_moves();
  stats.t_repair = smoother.t_repair();
  const Clock::time_point diagnose = Clock::now();
  const size_t diagnosed = std::min(failing.size(), static_cast<size_t>(kMaxDiagnosedFailures));
  for (size_t i = 0; i < diagnosed; ++i) {
    if (IsCancelled(cancel)) return Cancelled();
    stats.causes.emplace_back(failing[i], smoother.Diagnose(failing[i]));
  }
  stats.undiagnosed = static_cast<int>(failing.size() - diagnosed);
  stats.t_diagnose = SecondsBetween(diagnose, Clock::now());
  stats.t_total = SecondsBetween(start, Clock::now());
  return stats;
}

}  // namespace shellsmooth
